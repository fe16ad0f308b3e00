#include "eval/calibration_errors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "measure/pair_disparity.h"
#include "model/shell_layout.h"
#include "model/statistics.h"

namespace omma {
namespace {

// The pixels of a square grid of pitch `step` centred on the disc (centre,
// radius): centre + (i, j) step with |(i, j) step| <= radius.
std::vector<Eigen::Vector2d> DiscGrid(const Eigen::Vector2d& centre,
                                      double radius, double step) {
  const int half = static_cast<int>(std::floor(radius / step));
  std::vector<Eigen::Vector2d> pixels;
  for (int j = -half; j <= half; ++j) {
    for (int i = -half; i <= half; ++i) {
      const Eigen::Vector2d offset(i * step, j * step);
      if (offset.norm() <= radius) pixels.push_back(centre + offset);
    }
  }
  return pixels;
}

// Projection error of `estimate` against `truth` over the disc grid
// (DiscGrid): every grid pixel p is unprojected with the true intrinsics
// to its ray in the eye frame and projected with the estimate to
// p'; the error is sqrt(mean |p' - p|^2). Points whose unprojection does
// not converge, or that project behind the estimated eye, are counted as
// failed.
void ProjectionError(const EyeIntrinsics& truth, const EyeIntrinsics& estimate,
                     const Eigen::Vector2d& centre, double radius, double step,
                     EyeError* error) {
  double sum_squared = 0.0;
  double max = 0.0;
  int used = 0;
  error->grid_points = 0;
  error->grid_points_failed = 0;
  for (const Eigen::Vector2d& pixel : DiscGrid(centre, radius, step)) {
    ++error->grid_points;
    const std::optional<Eigen::Vector3d> ray = truth.Unproject(pixel);
    const std::optional<Eigen::Vector2d> projected =
        ray ? estimate.Project(*ray) : std::nullopt;
    if (!projected || !projected->allFinite()) {
      ++error->grid_points_failed;
      continue;
    }
    const double d = (*projected - pixel).norm();
    sum_squared += d * d;
    max = std::max(max, d);
    ++used;
  }
  error->projection_error_px = used > 0
                                   ? std::sqrt(sum_squared / used)
                                   : std::numeric_limits<double>::quiet_NaN();
  error->projection_max_px = max;
}

// The disc grid of a pair's first eye with each pixel's ray (x, y, 1) in
// the true and in the estimated first eye; pixels either eye cannot
// unproject are left out. Shared by the pairs with the same first eye.
struct FirstEyeRays {
  int id = 0;
  std::vector<Eigen::Vector3d> true_rays;
  std::vector<Eigen::Vector3d> estimated_rays;
};

FirstEyeRays RaysOfFirstEye(const Eye& truth, const Eye& estimate,
                            double step) {
  FirstEyeRays rays;
  rays.id = truth.id;
  for (const Eigen::Vector2d& pixel : DiscGrid(
           truth.sub_image.UprightCentre(), truth.sub_image.radius_px, step)) {
    const std::optional<Eigen::Vector3d> t = truth.intrinsics.Unproject(pixel);
    const std::optional<Eigen::Vector3d> e =
        estimate.intrinsics.Unproject(pixel);
    if (!t || !e || !(t->z() > 0) || !(e->z() > 0)) continue;
    rays.true_rays.push_back(*t / t->z());
    rays.estimated_rays.push_back(*e / e->z());
  }
  return rays;
}

// The pair's disparity errors (PairError::disparity_error_px): rays of unit
// z scaled to depth d in each first eye, mapped into each second eye.
void DisparityErrors(const FirstEyeRays& rays, const Eye& true_second,
                     const Pose& true_second_from_first,
                     const Eye& estimated_second,
                     const Pose& estimated_second_from_first,
                     PairError* error) {
  for (int k = 0; k < kDisparityDistanceCount; ++k) {
    const double depth = kDisparityDistancesMm[k];
    double sum_squared = 0.0;
    int used = 0;
    for (size_t i = 0; i < rays.true_rays.size(); ++i) {
      const std::optional<Eigen::Vector2d> q = true_second.intrinsics.Project(
          true_second_from_first * (depth * rays.true_rays[i]));
      if (!q || !true_second.sub_image.ContainsUpright(*q)) continue;
      const std::optional<Eigen::Vector2d> q_estimated =
          estimated_second.intrinsics.Project(estimated_second_from_first *
                                              (depth * rays.estimated_rays[i]));
      if (!q_estimated || !q_estimated->allFinite()) continue;
      sum_squared += (*q_estimated - *q).squaredNorm();
      ++used;
    }
    error->disparity_points[k] = used;
    error->disparity_error_px[k] =
        used > 0 ? std::sqrt(sum_squared / used)
                 : std::numeric_limits<double>::quiet_NaN();
  }
}

// PairError::disparity_predicted_px from the estimate's covariances.
void PredictDisparityErrors(const Calibration& estimate, int first, int second,
                            PairError* error) {
  if (!estimate.eye(first).uncertainty || !estimate.eye(second).uncertainty) {
    return;
  }
  const std::vector<Eigen::Vector2d> grid =
      DiscGrid(estimate.unit.eye(first), PairDisparityOptions{}.grid_step_px);
  for (int k = 0; k < kDisparityDistanceCount; ++k) {
    const double sigma = PredictedDisparitySigma(
        estimate, first, second, kDisparityDistancesMm[k], grid);
    if (sigma > 0.0 && std::isfinite(error->disparity_error_px[k])) {
      error->disparity_predicted_px[k] = std::sqrt(2.0) * sigma;
    }
  }
}

EyeError EvaluateEye(const Eye& truth, const Eye& estimate,
                     const EyeCalibration& calibration, bool has_pose,
                     double grid_step) {
  EyeError e;
  e.id = truth.id;
  e.ring = truth.ring;
  e.calibrated = calibration.calibrated;
  e.rms_px = calibration.rms_px;
  e.corners_used = calibration.corners_used;
  if (!e.calibrated) return e;
  const EyeIntrinsics& t = truth.intrinsics;
  const EyeIntrinsics& s = estimate.intrinsics;
  ProjectionError(t, s, truth.sub_image.UprightCentre(),
                  truth.sub_image.radius_px, grid_step, &e);
  e.fx_relative_error = s.fx() / t.fx() - 1.0;
  e.fy_relative_error = s.fy() / t.fy() - 1.0;
  e.cx_error_px = s.cx() - t.cx();
  e.cy_error_px = s.cy() - t.cy();
  e.principal_point_error_px = std::hypot(e.cx_error_px, e.cy_error_px);
  if (has_pose) {
    const Eigen::Vector3d delta = estimate.eye_from_rig.InverseTranslation() -
                                  truth.eye_from_rig.InverseTranslation();
    for (int i = 0; i < 3; ++i) e.position_delta_mm[i] = delta[i];
    e.position_error_mm = delta.norm();
  } else {
    e.position_delta_mm.fill(std::numeric_limits<double>::quiet_NaN());
    e.position_error_mm = std::numeric_limits<double>::quiet_NaN();
  }
  return e;
}

PairError EvaluatePair(const CameraUnit& truth, const Calibration& estimate,
                       const FirstEyeRays& first_rays, int first, int second) {
  PairError p;
  p.first = first;
  p.second = second;
  p.disparity_error_px.fill(std::numeric_limits<double>::quiet_NaN());
  p.disparity_predicted_px.fill(std::numeric_limits<double>::quiet_NaN());
  const std::optional<Pose> estimated = estimate.PairPose(first, second);
  p.calibrated = estimated.has_value();
  if (!p.calibrated) return p;
  const Pose true_pose = truth.EyeBFromEyeA(first, second);
  const PoseDifference d = ComparePoses(true_pose, *estimated);
  p.rotation_error_deg = RadToDeg(d.rotation_rad);
  p.translation_error_mm = d.translation_mm;
  if (estimate.eye(first).calibrated && estimate.eye(second).calibrated) {
    DisparityErrors(first_rays, truth.eye(second), true_pose,
                    estimate.unit.eye(second), *estimated, &p);
    PredictDisparityErrors(estimate, first, second, &p);
  }
  return p;
}

double Squared(double x) { return x * x; }

}  // namespace

void CheckSameLayout(const CameraUnit& truth, const Calibration& estimate) {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("calibration does not match the truth: " +
                                what);
  };
  if (estimate.unit.EyeCount() != truth.EyeCount()) {
    fail("its unit has " + std::to_string(estimate.unit.EyeCount()) +
         " eyes, the truth " + std::to_string(truth.EyeCount()));
  }
  if (estimate.unit.shell().rings != truth.shell().rings) {
    fail("its shell has " + std::to_string(estimate.unit.shell().rings) +
         " rings, the truth " + std::to_string(truth.shell().rings));
  }
  const SensorConfig& a = estimate.unit.sensor();
  const SensorConfig& b = truth.sensor();
  if (a.width_px != b.width_px || a.height_px != b.height_px) {
    fail("its sensor is " + std::to_string(a.width_px) + " x " +
         std::to_string(a.height_px) + " px, the truth's " +
         std::to_string(b.width_px) + " x " + std::to_string(b.height_px));
  }
  if (static_cast<int>(estimate.eyes.size()) != truth.EyeCount()) {
    fail("it has " + std::to_string(estimate.eyes.size()) +
         " eye entries for " + std::to_string(truth.EyeCount()) + " eyes");
  }
  for (size_t i = 0; i < estimate.eyes.size(); ++i) {
    if (estimate.eyes[i].id != static_cast<int>(i) + 1) {
      fail("eye entry " + std::to_string(i) + " has id " +
           std::to_string(estimate.eyes[i].id) + ", expected " +
           std::to_string(i + 1));
    }
  }
}

std::string DisparityDistanceName(int k) {
  return std::to_string(static_cast<int>(kDisparityDistancesMm.at(k) / 1000)) +
         "m";
}

SummaryStats Summarize(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(),
                              [](double v) { return !std::isfinite(v); }),
               values.end());
  SummaryStats s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) return s;
  s.median = Median(values);
  // ceil(0.95 n) in floating point is the integer ceil((95 n) / 100) for
  // every n up to 2e7 (checked), so no count rounds to the next rank.
  s.p95 = Percentile(values, 0.95);
  s.max = *std::max_element(values.begin(), values.end());
  return s;
}

void EvaluationOptions::Check() const {
  if (!(grid_step_px > 0.0) || !std::isfinite(grid_step_px)) {
    throw std::invalid_argument("grid_step_px must be positive, got " +
                                std::to_string(grid_step_px));
  }
}

CalibrationErrors EvaluateCalibration(const CameraUnit& truth,
                                      const Calibration& estimate,
                                      const EvaluationOptions& options) {
  options.Check();
  CheckSameLayout(truth, estimate);
  CalibrationErrors errors;
  errors.method = estimate.method;
  errors.dataset = estimate.dataset;
  errors.grid_step_px = options.grid_step_px;

  for (const Eye& eye : truth.eyes()) {
    errors.eyes.push_back(
        EvaluateEye(eye, estimate.unit.eye(eye.id), estimate.eye(eye.id),
                    estimate.HasRigPose(eye.id), options.grid_step_px));
  }

  const ShellLayout& layout = truth.Layout();
  std::optional<FirstEyeRays> first_rays;
  for (const auto& [first, second] : layout.AdjacentPairs()) {
    if (!first_rays || first_rays->id != first) {
      first_rays = RaysOfFirstEye(truth.eye(first), estimate.unit.eye(first),
                                  options.grid_step_px);
    }
    errors.pairs.push_back(
        EvaluatePair(truth, estimate, *first_rays, first, second));
  }

  errors.loops_total = static_cast<int>(layout.Triangles().size());
  for (const LoopClosure& loop : TriangleLoopClosures(estimate)) {
    errors.loops.push_back({loop.a, loop.b, loop.c, RadToDeg(loop.rotation_rad),
                            loop.translation_mm});
  }

  SummarizeRows(&errors);
  return errors;
}

namespace {

// The eyes' statistics of the summary, and the RMS per ring.
void SummarizeEyes(CalibrationErrors& r) {
  std::vector<double> projection, fx, fy, principal_point, position;
  int max_ring = 0;
  for (const EyeError& e : r.eyes) max_ring = std::max(max_ring, e.ring);
  r.rings.assign(max_ring + 1, RingRms());
  std::vector<double> ring_sum(max_ring + 1, 0.0);
  double sum = 0.0;
  long corners = 0;
  r.eyes_calibrated = 0;
  for (const EyeError& e : r.eyes) {
    if (!e.calibrated) continue;
    ++r.eyes_calibrated;
    projection.push_back(e.projection_error_px);
    fx.push_back(std::abs(e.fx_relative_error));
    fy.push_back(std::abs(e.fy_relative_error));
    principal_point.push_back(e.principal_point_error_px);
    position.push_back(e.position_error_mm);
    RingRms& ring = r.rings[e.ring];
    ++ring.eyes_calibrated;
    ring.corners += e.corners_used;
    ring_sum[e.ring] += Squared(e.rms_px) * e.corners_used;
    sum += Squared(e.rms_px) * e.corners_used;
    corners += e.corners_used;
  }
  for (int k = 0; k <= max_ring; ++k) {
    r.rings[k].ring = k;
    r.rings[k].rms_px = r.rings[k].corners > 0
                            ? std::sqrt(ring_sum[k] / r.rings[k].corners)
                            : 0.0;
  }
  r.reprojection_rms_px = corners > 0 ? std::sqrt(sum / corners) : 0.0;
  r.projection_error_px = Summarize(projection);
  r.fx_relative_error = Summarize(fx);
  r.fy_relative_error = Summarize(fy);
  r.principal_point_error_px = Summarize(principal_point);
  r.position_error_mm = Summarize(position);
}

// The pairs' statistics of the summary, with the z_rms of the predicted
// disparity errors per distance.
void SummarizePairs(CalibrationErrors& r) {
  std::vector<double> rotation, translation;
  std::array<std::vector<double>, kDisparityDistanceCount> disparity, predicted;
  std::array<double, kDisparityDistanceCount> z_sum{};
  std::array<int, kDisparityDistanceCount> z_count{};
  r.pairs_calibrated = 0;
  for (const PairError& p : r.pairs) {
    if (!p.calibrated) continue;
    ++r.pairs_calibrated;
    rotation.push_back(p.rotation_error_deg);
    translation.push_back(p.translation_error_mm);
    for (int k = 0; k < kDisparityDistanceCount; ++k) {
      disparity[k].push_back(p.disparity_error_px[k]);
      predicted[k].push_back(p.disparity_predicted_px[k]);
      const double z = p.disparity_error_px[k] / p.disparity_predicted_px[k];
      if (std::isfinite(z)) {
        z_sum[k] += z * z;
        ++z_count[k];
      }
    }
  }
  for (int k = 0; k < kDisparityDistanceCount; ++k) {
    r.pair_disparity_z_rms[k] = z_count[k] > 0
                                    ? std::sqrt(z_sum[k] / z_count[k])
                                    : std::numeric_limits<double>::quiet_NaN();
  }
  r.pair_disparity_predicted_2m_px = Summarize(predicted[0]);
  r.pair_disparity_predicted_5m_px = Summarize(predicted[1]);
  r.pair_disparity_predicted_10m_px = Summarize(predicted[2]);
  r.pair_rotation_error_deg = Summarize(rotation);
  r.pair_translation_error_mm = Summarize(translation);
  r.pair_disparity_error_2m_px = Summarize(disparity[0]);
  r.pair_disparity_error_5m_px = Summarize(disparity[1]);
  r.pair_disparity_error_10m_px = Summarize(disparity[2]);
}

}  // namespace

void SummarizeRows(CalibrationErrors* errors) {
  CalibrationErrors& r = *errors;
  r.eyes_total = static_cast<int>(r.eyes.size());
  r.pairs_total = static_cast<int>(r.pairs.size());
  r.loops_closed = static_cast<int>(r.loops.size());
  SummarizeEyes(r);
  SummarizePairs(r);
  std::vector<double> rotation, translation;
  for (const LoopError& l : r.loops) {
    rotation.push_back(l.rotation_closure_deg);
    translation.push_back(l.translation_closure_mm);
  }
  r.loop_rotation_closure_deg = Summarize(rotation);
  r.loop_translation_closure_mm = Summarize(translation);
}

}  // namespace omma
