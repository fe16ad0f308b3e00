#include "plan/range_prediction.h"

#include <cmath>
#include <stdexcept>

#include "eval/distance_experiment.h"
#include "eval/predicted_error.h"
#include "measure/measurement_unit.h"
#include "measure/spot_views.h"
#include "measure/triangulation.h"
#include "model/parallel.h"

namespace omma {
namespace {

// Finite-difference steps of the 15 parameters: 1e-3 of a typical
// calibration sigma (docs/calibration.md), as Triangulator's own
// propagation uses 1e-3 sigma: small enough to stay linear at 20 m,
// large against the triangulation's convergence.
constexpr double kSteps[kPlannedEyeParameters] = {
    1e-3, 1e-3, 1e-3, 1e-3,  // fx fy cx cy (px)
    1e-6, 1e-5, 1e-7, 1e-7,  // k1 k2 p1 p2
    1e-4,                    // k3
    1e-7, 1e-7, 1e-7,        // rotation (rad)
    1e-5, 1e-5, 1e-5};       // centre (mm)

Calibration NominalCalibration(const CameraUnit& nominal) {
  Calibration calibration;
  calibration.method = "nominal";
  calibration.unit = nominal;
  calibration.extrinsics = ExtrinsicsKind::kRig;
  for (const Eye& eye : nominal.eyes()) {
    EyeCalibration e;
    e.id = eye.id;
    e.calibrated = true;
    calibration.eyes.push_back(e);
  }
  return calibration;
}

RangeSensitivity Sensitivity(const Triangulator& triangulator, int id,
                             double distance_mm, const RangeSpot& spot) {
  const CameraUnit& unit = triangulator.calibration().unit;
  RangeSensitivity out;
  out.eye = id;
  out.distance_mm = distance_mm;
  try {
    const Eigen::Vector3d point =
        ExperimentSpotPoint(unit, id, distance_mm, spot.offset_deg);
    const std::vector<SubImageSpot> spots =
        SimulatedSpots(unit, point, spot.spot_sigma_px);
    if (spots[id - 1].status != SpotStatus::kFound) return out;
    const AddressedUnit address =
        AddressMeasurementUnitInEye(unit, id, spots[id - 1].raw_px);
    const std::vector<PointView> views =
        ViewsForMethod(spots, address, TriangulationMethod::kNView);
    const Point3D p =
        triangulator.Triangulate(TriangulationMethod::kNView, views);
    const Eigen::Vector3d centre =
        unit.eye(id).eye_from_rig.InverseTranslation();
    const Eigen::Vector3d u = (p.in_rig - centre).normalized();
    out.pixel_variance_mm2 = u.dot(p.covariance_pixels * u);
    const auto derivatives =
        triangulator.PointDerivatives(TriangulationMethod::kNView, views,
                                      [](int, int k) { return kSteps[k]; });
    for (const auto& [eye, d] : derivatives) {
      const Eigen::Matrix<double, 1, kPlannedEyeParameters> g =
          u.transpose() * d;
      for (int k = 0; k < kPlannedEyeParameters; ++k) {
        out.columns.push_back(kPlannedEyeParameters * (eye - 1) + k);
        out.gradient.push_back(g[k]);
      }
    }
    out.measurable = true;
  } catch (const std::exception&) {
    // Not measurable at this distance (too few partners see the spot).
  }
  return out;
}

}  // namespace

Eigen::VectorXd RangeSensitivity::Dense(const ParameterLayout& layout) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(layout.Size());
  for (size_t k = 0; k < columns.size(); ++k) g[columns[k]] = gradient[k];
  return g;
}

std::vector<std::vector<RangeSensitivity>> ComputeRangeSensitivities(
    const CameraUnit& nominal, const std::vector<int>& eyes,
    const std::vector<double>& distances_mm, const RangeSpot& spot,
    int threads) {
  const Triangulator triangulator(NominalCalibration(nominal));
  std::vector<std::vector<RangeSensitivity>> out(
      distances_mm.size(), std::vector<RangeSensitivity>(eyes.size()));
  ParallelFor(distances_mm.size() * eyes.size(), threads, [&](size_t k) {
    const size_t d = k / eyes.size();
    const size_t e = k % eyes.size();
    out[d][e] = Sensitivity(triangulator, eyes[e], distances_mm[d], spot);
  });
  return out;
}

}  // namespace omma
