#include "plan/range_prediction.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "measure/spot_points.h"
#include "measure/pair_disparity.h"
#include "measure/predicted_error.h"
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

// The pair's factor F (range_prediction.h); points = 0 when no grid point
// of a lands in b's disc.
PairSensitivity PairFactor(const CameraUnit& nominal, int a, int b,
                           double distance_mm, double grid_step_px) {
  constexpr double kRankTolerance = 1e-6;
  constexpr int kPair = 2 * kPlannedEyeParameters;
  PairSensitivity out;
  out.first = a;
  out.second = b;
  const Eye& eye_a = nominal.eye(a);
  const Eye& eye_b = nominal.eye(b);
  Eigen::Matrix<double, kPair, kPair> normal =
      Eigen::Matrix<double, kPair, kPair>::Zero();
  for (const Eigen::Vector2d& pixel : DiscGrid(eye_a, grid_step_px)) {
    const std::optional<Eigen::Matrix2Xd> j =
        MappedPixelJacobian(eye_a, eye_b, pixel, distance_mm,
                            {kPlannedEyeParameters, kPlannedEyeParameters},
                            [](int, int k) { return kSteps[k]; });
    if (!j) continue;
    normal += j->transpose() * *j;
    ++out.points;
  }
  if (out.points == 0) return out;
  normal /= 2.0 * out.points;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, kPair, kPair>>
      eigen(normal);
  const double largest = eigen.eigenvalues().maxCoeff();
  std::vector<int> kept;
  for (int k = 0; k < kPair; ++k) {
    if (eigen.eigenvalues()[k] > kRankTolerance * largest) kept.push_back(k);
  }
  out.factor.resize(kPair, static_cast<int>(kept.size()));
  for (size_t r = 0; r < kept.size(); ++r) {
    out.factor.col(r) = eigen.eigenvectors().col(kept[r]) *
                        std::sqrt(eigen.eigenvalues()[kept[r]]);
  }
  for (int side = 0; side < 2; ++side) {
    const int id = side == 0 ? a : b;
    for (int k = 0; k < kPlannedEyeParameters; ++k) {
      out.columns.push_back(kPlannedEyeParameters * (id - 1) + k);
    }
  }
  return out;
}

}  // namespace

Eigen::MatrixXd PairSensitivity::Dense(const ParameterLayout& layout) const {
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(layout.Size(), factor.cols());
  for (size_t k = 0; k < columns.size(); ++k) {
    f.row(columns[k]) = factor.row(k);
  }
  return f;
}

std::vector<PairSensitivity> ComputePairSensitivities(const CameraUnit& nominal,
                                                      double distance_mm,
                                                      double grid_step_px,
                                                      int threads) {
  const auto& pairs = nominal.Layout().AdjacentPairs();
  std::vector<PairSensitivity> all(pairs.size());
  ParallelFor(pairs.size(), threads, [&](size_t k) {
    all[k] = PairFactor(nominal, pairs[k].first, pairs[k].second, distance_mm,
                        grid_step_px);
  });
  std::vector<PairSensitivity> out;
  for (PairSensitivity& p : all) {
    if (p.points > 0) out.push_back(std::move(p));
  }
  return out;
}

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
