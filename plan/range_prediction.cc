#include "plan/range_prediction.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "measure/measurement_unit.h"
#include "measure/pair_disparity.h"
#include "measure/predicted_error.h"
#include "measure/spot_points.h"
#include "measure/spot_views.h"
#include "measure/triangulation.h"
#include "model/parallel.h"

namespace omma {
namespace {

// DerivativeStep's values. The intrinsics: the core (px), then the
// distortion terms in the order of their family (OpenCvCounterpart):
// OpenCV's pinhole coefficients k1 k2 p1 p2 k3 | k4 k5 k6 (the rational
// denominator's r^2, r^4, r^6, as k1 k2 k3) | s1 s2 s3 s4 (thin prism, r^2
// as p1 p2 and r^4), and the Kannala-Brandt k1 .. k4 (theta^3 .. theta^9,
// as OpenCV's radial terms, one decade per order).
constexpr double kCoreStep = 1e-3;
constexpr double kPinholeDistortionSteps[12] = {
    1e-6, 1e-5, 1e-7, 1e-7, 1e-4,  // k1 k2 p1 p2 k3
    1e-6, 1e-5, 1e-4,              // k4 k5 k6
    1e-7, 1e-6, 1e-7, 1e-6};       // s1 s2 s3 s4
constexpr double kFisheyeDistortionSteps[4] = {1e-6, 1e-5, 1e-4, 1e-3};
constexpr double kRotationStep = 1e-7;  // rad
constexpr double kCentreStep = 1e-5;    // mm

// DerivativeStep of each of the eye's parameters.
std::vector<double> DerivativeSteps(const Eye& eye) {
  const LensModelId model = eye.intrinsics.model();
  std::vector<double> steps;
  for (int k = 0; k < EyeParameterLayout(model).dimension(); ++k) {
    steps.push_back(DerivativeStep(model, k));
  }
  return steps;
}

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

RangeSensitivity Sensitivity(const Triangulator& triangulator,
                             const ParameterLayout& layout,
                             const std::vector<std::vector<double>>& steps,
                             int id, double distance_mm,
                             const RangeSpot& spot) {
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
    const auto derivatives = triangulator.PointDerivatives(
        TriangulationMethod::kNView, views,
        [&](int eye, int k) { return steps[eye - 1][k]; });
    for (const auto& [eye, d] : derivatives) {
      const Eigen::RowVectorXd g = u.transpose() * d;
      for (int k = 0; k < g.size(); ++k) {
        out.columns.push_back(layout.EyeColumn(eye) + k);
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
PairSensitivity PairFactor(const CameraUnit& nominal,
                           const ParameterLayout& layout,
                           const std::vector<std::vector<double>>& steps, int a,
                           int b, double distance_mm, double grid_step_px) {
  constexpr double kRankTolerance = 1e-6;
  const int dimension_a = layout.EyeDimension(a);
  const int dimension_b = layout.EyeDimension(b);
  const int pair = dimension_a + dimension_b;
  PairSensitivity out;
  out.first = a;
  out.second = b;
  const Eye& eye_a = nominal.eye(a);
  const Eye& eye_b = nominal.eye(b);
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(pair, pair);
  for (const Eigen::Vector2d& pixel : DiscGrid(eye_a, grid_step_px)) {
    const std::optional<Eigen::Matrix2Xd> j = MappedPixelJacobian(
        eye_a, eye_b, pixel, distance_mm, {dimension_a, dimension_b},
        [&](int side, int k) { return steps[(side == 0 ? a : b) - 1][k]; });
    if (!j) continue;
    normal += j->transpose() * *j;
    ++out.points;
  }
  if (out.points == 0) return out;
  normal /= 2.0 * out.points;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(normal);
  const double largest = eigen.eigenvalues().maxCoeff();
  std::vector<int> kept;
  for (int k = 0; k < pair; ++k) {
    if (eigen.eigenvalues()[k] > kRankTolerance * largest) kept.push_back(k);
  }
  out.factor.resize(pair, static_cast<int>(kept.size()));
  for (size_t r = 0; r < kept.size(); ++r) {
    out.factor.col(r) = eigen.eigenvectors().col(kept[r]) *
                        std::sqrt(eigen.eigenvalues()[kept[r]]);
  }
  for (const int id : {a, b}) {
    for (int k = 0; k < layout.EyeDimension(id); ++k) {
      out.columns.push_back(layout.EyeColumn(id) + k);
    }
  }
  return out;
}

// DerivativeSteps of every eye of `unit`, [id - 1].
std::vector<std::vector<double>> UnitDerivativeSteps(const CameraUnit& unit) {
  std::vector<std::vector<double>> steps;
  for (const Eye& eye : unit.eyes()) steps.push_back(DerivativeSteps(eye));
  return steps;
}

}  // namespace

double DerivativeStep(LensModelId model, int k) {
  const EyeParameterLayout layout(model);
  if (k < 0 || k >= layout.dimension()) {
    throw std::out_of_range("eye parameter " + std::to_string(k) + " of " +
                            std::to_string(layout.dimension()));
  }
  if (k >= layout.position()) return kCentreStep;
  if (k >= layout.rotation()) return kRotationStep;
  if (k < kCoreParameterCount) return kCoreStep;
  const int term = k - kCoreParameterCount;
  const OpenCvCounterpart counterpart = model.opencv();
  if (counterpart.family == OpenCvCounterpart::kPinhole && term < 12) {
    return kPinholeDistortionSteps[term];
  }
  if (counterpart.family == OpenCvCounterpart::kFisheye && term < 4) {
    return kFisheyeDistortionSteps[term];
  }
  throw std::invalid_argument(std::string("no derivative step for ") +
                              model.parameter_name(k) + " of lens model " +
                              model.name());
}

Eigen::MatrixXd PairSensitivity::Dense(const ParameterLayout& layout) const {
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(layout.Size(), factor.cols());
  for (size_t k = 0; k < columns.size(); ++k) {
    f.row(columns[k]) = factor.row(k);
  }
  return f;
}

std::vector<PairSensitivity> ComputePairSensitivities(
    const CameraUnit& nominal, const ParameterLayout& layout,
    double distance_mm, double grid_step_px, int threads) {
  const auto& pairs = nominal.Layout().AdjacentPairs();
  const std::vector<std::vector<double>> steps = UnitDerivativeSteps(nominal);
  std::vector<PairSensitivity> all(pairs.size());
  ParallelFor(pairs.size(), threads, [&](size_t k) {
    all[k] = PairFactor(nominal, layout, steps, pairs[k].first, pairs[k].second,
                        distance_mm, grid_step_px);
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
    const CameraUnit& nominal, const ParameterLayout& layout,
    const std::vector<int>& eyes, const std::vector<double>& distances_mm,
    const RangeSpot& spot, int threads) {
  const Triangulator triangulator(NominalCalibration(nominal));
  const std::vector<std::vector<double>> steps = UnitDerivativeSteps(nominal);
  std::vector<std::vector<RangeSensitivity>> out(
      distances_mm.size(), std::vector<RangeSensitivity>(eyes.size()));
  ParallelFor(distances_mm.size() * eyes.size(), threads, [&](size_t k) {
    const size_t d = k / eyes.size();
    const size_t e = k % eyes.size();
    out[d][e] = Sensitivity(triangulator, layout, steps, eyes[e],
                            distances_mm[d], spot);
  });
  return out;
}

}  // namespace omma
