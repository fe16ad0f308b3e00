// The predicted n-view error of the laser experiment (measure/
// spot_points.h's geometry) as a linear function of the calibration
// error, at the nominal unit: for eye i's spot at distance d, the error of
// the distance along the line of sight is
//   delta_d = g_i^T delta_theta + pixel noise,
// with g_i = d(distance)/d(theta) over the EyeUncertainty parameters of
// every eye that sees the spot (Triangulator::PointDerivatives; each eye's
// ParameterLayout columns, 15 for opencv5), so that a
// calibration with covariance C predicts
//   sigma_d^2 = g_i^T C g_i + sigma_pixels^2,
// the same propagation `omma inspect` does with a calibration's
// covariances (docs/inspect.md), here with the plan's predicted covariance.
//
// The pair disparity (measure/pair_disparity.h), what a depth map's epipolar
// search relies on, the same way: for an adjacent pair (a, b) at distance
// d, the mapped pixels u_b of the n points of eye a's disc grid that land
// in b's disc are, to first order, J (2n x (d_a + d_b), 2n x 30 for opencv5)
// times the pair's parameters
// [theta_a, theta_b] (MappedPixelJacobian with the steps above), so that a
// covariance C of them predicts the mean per-coordinate variance
//   v = trace(J C J^T) / 2n = trace(F^T C F),   F F^T = J^T J / 2n,
// F the eigenvectors of J^T J / 2n scaled by the square roots of their
// eigenvalues, those above 1e-6 of the largest (7 of the 30 on
// paper-default: the parameter directions the mapped pixels see at all).
//
// Both by central differences with the steps of DerivativeStep.
#ifndef OMMA_PLAN_RANGE_PREDICTION_H_
#define OMMA_PLAN_RANGE_PREDICTION_H_

#include <Eigen/Core>
#include <vector>

#include "model/camera_unit.h"
#include "model/lens_models.h"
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

struct PairSensitivity {
  int first = 0;
  int second = 0;
  int points = 0;            // grid points of a that land in b's disc
  std::vector<int> columns;  // the pair's parameter columns, a's then b's
  Eigen::MatrixXd factor;    // F: columns x rank, px per unit of each column
  // F as rows of the layout's size (layout.Size() x rank).
  Eigen::MatrixXd Dense(const ParameterLayout& layout) const;
};

// The finite-difference step of parameter k of an eye in `model` (its
// EyeParameterLayout): 1e-3 of a typical calibration sigma
// (docs/calibration.md), as Triangulator's own propagation uses 1e-3
// sigma: small enough to stay linear at 20 m, large against the
// triangulation's convergence. Per term of the distortion by its order;
// throws std::invalid_argument for a model without steps here.
double DerivativeStep(LensModelId model, int k);

// The pair disparity's factors of every adjacent pair of `nominal` with at
// least one grid point (step grid_step_px) landing in the partner's disc
// at distance_mm, on `threads` threads; columns of `layout` (nominal's).
std::vector<PairSensitivity> ComputePairSensitivities(
    const CameraUnit& nominal, const ParameterLayout& layout,
    double distance_mm, double grid_step_px, int threads);

// Sensitivities of every eye in `eyes` at every distance (outer index:
// distance), on `threads` threads; columns of `layout` (nominal's).
std::vector<std::vector<RangeSensitivity>> ComputeRangeSensitivities(
    const CameraUnit& nominal, const ParameterLayout& layout,
    const std::vector<int>& eyes, const std::vector<double>& distances_mm,
    const RangeSpot& spot, int threads);

}  // namespace omma

#endif  // OMMA_PLAN_RANGE_PREDICTION_H_
