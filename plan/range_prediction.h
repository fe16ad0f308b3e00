// The predicted n-view error of the laser experiment (eval/
// distance_experiment.h's geometry) as a linear function of the calibration
// error, at the nominal unit: for eye i's spot at distance d, the error of
// the distance along the line of sight is
//   delta_d = g_i^T delta_theta + pixel noise,
// with g_i = d(distance)/d(theta) over the 15 EyeUncertainty parameters of
// every eye that sees the spot (Triangulator::PointDerivatives), so that a
// calibration with covariance C predicts
//   sigma_d^2 = g_i^T C g_i + sigma_pixels^2,
// the same propagation `omma inspect` does with a calibration's
// covariances (docs/inspect.md), here with the plan's predicted covariance.
#ifndef OMMA_PLAN_RANGE_PREDICTION_H_
#define OMMA_PLAN_RANGE_PREDICTION_H_

#include <Eigen/Core>
#include <vector>

#include "model/camera_unit.h"
#include "plan/information.h"

namespace omma {

struct RangeSensitivity {
  int eye = 0;
  double distance_mm = 0.0;
  bool measurable = false;       // the spot is seen by the eye and a partner
  std::vector<int> columns;      // parameter columns (ParameterLayout)
  std::vector<double> gradient;  // mm per unit of each column
  double pixel_variance_mm2 = 0.0;
  // g as a dense column of the layout's size.
  Eigen::VectorXd Dense(const ParameterLayout& layout) const;
};

struct RangeSpot {
  double offset_deg = 2.5;       // the experiment's spot offset
  double spot_sigma_px = 0.003;  // centroid sigma (the spot detector's)
};

// Sensitivities of every eye in `eyes` at every distance (outer index:
// distance), on `threads` threads.
std::vector<std::vector<RangeSensitivity>> ComputeRangeSensitivities(
    const CameraUnit& nominal, const std::vector<int>& eyes,
    const std::vector<double>& distances_mm, const RangeSpot& spot,
    int threads);

}  // namespace omma

#endif  // OMMA_PLAN_RANGE_PREDICTION_H_
