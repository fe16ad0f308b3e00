#include "inspect/inspection.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>

#include "calib/global_ba.h"
#include "calib/opencv_conversions.h"
#include "calib/strategy.h"
#include "calib/views.h"
#include "measure/measurement_unit.h"
#include "measure/predicted_error.h"
#include "measure/spot_points.h"
#include "measure/spot_views.h"
#include "measure/triangulation.h"
#include "model/file_io.h"
#include "model/parallel.h"
#include "model/statistics.h"

namespace omma {
namespace {

// Boards at this distance when the calibration gives no board poses.
constexpr double kDefaultBoardDistanceMm = 2200.0;

// eye_from_board of one view: from the calibration's board pose of the
// exposure, or fitted by PnP through the eye's intrinsics (methods with a
// pose per view, zhang-pairs).
std::optional<Pose> EyeFromBoard(const Calibration& calibration, const Eye& eye,
                                 const View& view, const Board& board) {
  if (const BoardPoseEstimate* b = calibration.FindBoardPose(view.exposure)) {
    return eye.eye_from_rig * b->rig_from_board;
  }
  if (!calibration.board_poses.empty() || view.corner_ids.size() < 6) {
    return std::nullopt;  // the method did not use this exposure
  }
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (size_t i = 0; i < view.corner_ids.size(); ++i) {
    const Eigen::Vector3d p = board.CornerPoint(view.corner_ids[i]);
    object.emplace_back(p.x(), p.y(), p.z());
    image.emplace_back(view.pixels[i].x(), view.pixels[i].y());
  }
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(object, image, CameraMatrix(eye.intrinsics),
                    DistortionVector(eye.intrinsics), rvec, tvec, false,
                    cv::SOLVEPNP_ITERATIVE)) {
    return std::nullopt;
  }
  return PoseFromCv(rvec, tvec);
}

std::vector<CornerResidual> EyeResiduals(const Calibration& calibration,
                                         const ViewIndex& index, int id) {
  std::vector<CornerResidual> out;
  const Eye& eye = calibration.unit.eye(id);
  const Board& board = index.board();
  for (const ViewResidual& used : calibration.eye(id).views) {
    const View* view = index.Find(id, used.exposure);
    if (view == nullptr) continue;
    const std::optional<Pose> eye_from_board =
        EyeFromBoard(calibration, eye, *view, board);
    if (!eye_from_board) continue;
    for (size_t i = 0; i < view->corner_ids.size(); ++i) {
      const int corner = view->corner_ids[i];
      const std::optional<Eigen::Vector2d> projected = eye.intrinsics.Project(
          *eye_from_board *
          board.WarpedCornerPoint(corner, calibration.board_warp));
      if (!projected) continue;
      CornerResidual r;
      r.exposure = view->exposure;
      r.grid_row = board.CornerRow(corner);
      r.grid_col = board.CornerCol(corner);
      r.observed = view->pixels[i];
      r.residual = *projected - view->pixels[i];
      out.push_back(r);
    }
  }
  return out;
}

// Outliers, inlier RMS, exposures used, and the view-bias statistic:
// per view v with n_v inliers and mean residual m_v,
//   z_v^2 = n_v |m_v|^2 / (2 sigma^2),
// a chi-square with 2 degrees of freedom over 2 when the residuals are
// white noise of sigma (the unit's robust sigma); view_bias_z is the RMS
// of z_v over the views. A shift common to a whole view (a lens that
// moved, a board pose the calibration got wrong) gives z_v ~ sqrt(n) times
// shift / sigma: with 100 corners, a 0.1 px shift at 0.25 px noise gives 2.8.
void SummariseResiduals(EyeInspection& eye, double sigma,
                        const InspectionOptions& options) {
  const double threshold = options.outlier_sigmas * sigma;
  std::map<int, std::pair<Eigen::Vector2d, int>> views;
  double sum = 0.0;
  int inliers = 0;
  for (CornerResidual& c : eye.corners) {
    c.outlier = c.residual.norm() > threshold;
    if (c.outlier) continue;
    sum += c.residual.squaredNorm();
    ++inliers;
    auto [it, inserted] =
        views.try_emplace(c.exposure, Eigen::Vector2d::Zero(), 0);
    it->second.first += c.residual;
    ++it->second.second;
  }
  eye.corners_used = inliers;
  eye.rms_px = inliers > 0 ? std::sqrt(sum / (2.0 * inliers)) : 0.0;
  double z2 = 0.0;
  int counted = 0;
  eye.exposures_used = 0;
  for (const auto& [exposure, v] : views) {
    if (v.second < options.min_corners_per_view) continue;
    ++eye.exposures_used;
    const Eigen::Vector2d mean = v.first / v.second;
    z2 += v.second * mean.squaredNorm() / (2.0 * sigma * sigma);
    ++counted;
  }
  eye.view_bias_z = counted > 0 ? std::sqrt(z2 / counted) : 0.0;
}

void ComputeCoverage(EyeInspection& inspection, const Eye& eye,
                     const InspectionOptions& options) {
  const SubImage& s = eye.sub_image;
  const int size = s.window_size;
  const Eigen::Vector2d centre = s.UprightCentre();
  const double radius = s.radius_px;
  cv::Mat covered = cv::Mat::zeros(size, size, CV_8U);
  const int reach =
      static_cast<int>(std::lround(options.coverage_radius_fraction * radius));
  for (const CornerResidual& c : inspection.corners) {
    if (c.outlier) continue;
    cv::circle(covered,
               cv::Point(static_cast<int>(std::lround(c.observed.x())),
                         static_cast<int>(std::lround(c.observed.y()))),
               reach, 255, cv::FILLED);
  }
  inspection.coverage_map = cv::Mat::zeros(size, size, CV_8U);
  long disc = 0, hit = 0;
  Eigen::Vector2d uncovered_sum = Eigen::Vector2d::Zero();
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      if ((Eigen::Vector2d(x, y) - centre).norm() > radius) continue;
      ++disc;
      const bool is_covered = covered.at<uint8_t>(y, x) != 0;
      hit += is_covered;
      inspection.coverage_map.at<uint8_t>(y, x) = is_covered ? 255 : 128;
      if (!is_covered) uncovered_sum += Eigen::Vector2d(x, y);
    }
  }
  inspection.coverage = disc > 0 ? static_cast<double>(hit) / disc : 0.0;
  if (hit < disc) inspection.uncovered_centroid = uncovered_sum / (disc - hit);
}

void CopyUncertainty(EyeInspection& inspection, const EyeCalibration& stats) {
  if (!stats.uncertainty) return;
  const EyeUncertainty& u = *stats.uncertainty;
  inspection.has_uncertainty = true;
  inspection.sigma_fx_px = u.intrinsics[kFx];
  inspection.sigma_cx_px = u.intrinsics[kCx];
  inspection.sigma_cy_px = u.intrinsics[kCy];
  inspection.sigma_rotation_deg = RadToDeg(
      Eigen::Vector3d(u.rotation_rad[0], u.rotation_rad[1], u.rotation_rad[2])
          .norm());
  inspection.sigma_position_mm =
      Eigen::Vector3d(u.position_mm[0], u.position_mm[1], u.position_mm[2])
          .norm();
}

// Where the eye projects a rig point (or, for an infinite distance, a rig
// direction).
std::optional<Eigen::Vector2d> ProjectRig(const Eye& eye,
                                          const Eigen::Vector3d& rig,
                                          bool direction) {
  const Eigen::Vector3d in_eye =
      direction ? Eigen::Vector3d(eye.eye_from_rig.RotationMatrix() * rig)
                : Eigen::Vector3d(eye.eye_from_rig * rig);
  return eye.intrinsics.Project(in_eye);
}

// mrcal's projection uncertainty: the point the eye sees at pixel q and
// distance d is fixed in the rig; the calibration's covariance of the
// eye's parameters (model/eye_parameters.h) moves its projection by Sigma_q = J
// Sigma J^T (J by central differences of 1e-3 sigma); reported per coordinate,
// sqrt(trace Sigma_q / 2).
void ComputeProjectionUncertainty(EyeInspection& inspection, const Eye& eye,
                                  const EyeCalibration& stats,
                                  const InspectionOptions& options) {
  if (!stats.uncertainty) return;
  const EyeUncertainty& u = *stats.uncertainty;
  const int dimension = u.Layout().dimension();
  Eigen::MatrixXd covariance(dimension, dimension);
  for (int i = 0; i < dimension; ++i) {
    for (int j = 0; j < dimension; ++j) {
      covariance(i, j) = u.Covariance(i, j);
    }
  }
  inspection.projection_grid = DiscGrid(eye, options.projection_grid_px);
  const Pose rig_from_eye = eye.eye_from_rig.Inverse();
  for (double distance : options.projection_distances_mm) {
    const bool direction = std::isinf(distance);
    std::vector<double> map;
    for (const Eigen::Vector2d& q : inspection.projection_grid) {
      const std::optional<Eigen::Vector3d> ray = eye.intrinsics.Unproject(q);
      if (!ray) {
        map.push_back(std::nan(""));
        continue;
      }
      const Eigen::Vector3d unit_ray = ray->normalized();
      const Eigen::Vector3d rig =
          direction ? Eigen::Vector3d(rig_from_eye.RotationMatrix() * unit_ray)
                    : Eigen::Vector3d(rig_from_eye * (distance * unit_ray));
      Eigen::Matrix2Xd jacobian = Eigen::Matrix2Xd::Zero(2, dimension);
      bool ok = true;
      for (int k = 0; k < dimension && ok; ++k) {
        const double step = 1e-3 * u.Sigma(k);
        if (!(step > 0)) continue;
        const auto plus =
            ProjectRig(StepEyeParameter(eye, k, step), rig, direction);
        const auto minus =
            ProjectRig(StepEyeParameter(eye, k, -step), rig, direction);
        ok = plus && minus;
        if (ok) jacobian.col(k) = (*plus - *minus) / (2 * step);
      }
      map.push_back(
          ok ? std::sqrt(
                   (jacobian * covariance * jacobian.transpose()).trace() / 2.0)
             : std::nan(""));
    }
    std::vector<double> finite;
    for (double v : map) {
      if (std::isfinite(v)) finite.push_back(v);
    }
    inspection.projection_sigma_median_px.push_back(Median(finite));
    inspection.projection_sigma_max_px.push_back(
        finite.empty() ? 0.0 : *std::max_element(finite.begin(), finite.end()));
    inspection.projection_sigma_map_px.push_back(std::move(map));
  }
}

void ComputeErrorCurves(EyeInspection& inspection,
                        const Triangulator& triangulator,
                        const InspectionOptions& options) {
  const CameraUnit& unit = triangulator.calibration().unit;
  const int id = inspection.eye;
  for (TriangulationMethod method :
       {TriangulationMethod::kNView, TriangulationMethod::kAveragedBinocular}) {
    ErrorCurve curve;
    curve.method = MethodName(method);
    for (double distance_m : options.error_distances_m) {
      double pct = std::nan("");
      try {
        const double distance_mm = 1000.0 * distance_m;
        const Eigen::Vector3d point =
            ExperimentSpotPoint(unit, id, distance_mm, options.spot_offset_deg);
        const std::vector<SubImageSpot> spots =
            SimulatedSpots(unit, point, options.spot_sigma_px);
        if (spots[id - 1].status == SpotStatus::kFound) {
          const AddressedUnit address =
              AddressMeasurementUnitInEye(unit, id, spots[id - 1].raw_px);
          const Point3D p = triangulator.Triangulate(
              method, ViewsForMethod(spots, address, method));
          const Eigen::Vector3d centre =
              unit.eye(id).eye_from_rig.InverseTranslation();
          const Eigen::Vector3d u = (p.in_rig - centre).normalized();
          pct = 100.0 * std::sqrt(u.dot(p.covariance * u)) / distance_mm;
        }
      } catch (const std::exception&) {
        // Not measurable at this distance (too few partners see the spot).
      }
      curve.error_pct.push_back(pct);
    }
    curve.distance_at_1pct_m =
        Crossing(options.error_distances_m, curve.error_pct, 1.0);
    curve.distance_at_5pct_m =
        Crossing(options.error_distances_m, curve.error_pct, 5.0);
    inspection.error_curves.push_back(std::move(curve));
  }
}

std::string DiscPart(const Eye& eye, const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d offset = pixel - eye.sub_image.UprightCentre();
  if (offset.norm() < 0.25 * eye.sub_image.radius_px) return "centre";
  // Upright image: x to the right, y down.
  static const char* kParts[] = {"right",      "lower right", "bottom",
                                 "lower left", "left",        "upper left",
                                 "top",        "upper right"};
  const double angle = std::atan2(offset.y(), offset.x());
  const int octant =
      static_cast<int>(std::lround(angle / (M_PI / 4.0)) + 8) % 8;
  return std::string(kParts[octant]) + " part";
}

// A board placement that shows the eye the part of its field through
// upright pixel q: the board centre on that ray at the boards' distance.
std::string PlacementFor(const Eye& eye, const Eigen::Vector2d& q,
                         double distance_mm) {
  const std::optional<Eigen::Vector3d> ray = eye.intrinsics.Unproject(q);
  const Eigen::Vector3d in_eye =
      ray ? ray->normalized() : Eigen::Vector3d::UnitZ();
  const Pose rig_from_eye = eye.eye_from_rig.Inverse();
  const Eigen::Vector3d direction = rig_from_eye.RotationMatrix() * in_eye;
  const Eigen::Vector3d centre =
      rig_from_eye * Eigen::Vector3d(distance_mm * in_eye);
  char text[256];
  std::snprintf(text, sizeof(text),
                "board centre at %.1f m on the ray through upright pixel "
                "(%.0f, %.0f): rig point (%.2f, %.2f, %.2f) m, azimuth "
                "%.1f deg, %.1f deg from the centre axis",
                distance_mm / 1000.0, q.x(), q.y(), centre.x() / 1000.0,
                centre.y() / 1000.0, centre.z() / 1000.0,
                RadToDeg(std::atan2(direction.y(), direction.x())),
                RadToDeg(std::acos(std::clamp(direction.z(), -1.0, 1.0))));
  return text;
}

void Judge(EyeInspection& eye, const Eye& geometry, const Inspection& unit,
           const InspectionOptions& options) {
  char text[512];
  const double board_mm = unit.median_board_distance_mm;
  if (!eye.calibrated || eye.exposures_used < options.min_exposures) {
    eye.reasons.push_back("few-exposures");
    const int more = options.min_exposures - eye.exposures_used + 2;
    std::snprintf(text, sizeof(text),
                  "eye %d: %d exposures with >= %d corners (needs >= %d): "
                  "take about %d more views that fill its field, ",
                  eye.eye, eye.exposures_used, options.min_corners_per_view,
                  options.min_exposures, std::max(more, 2));
    eye.advice.push_back(text + PlacementFor(geometry,
                                             geometry.sub_image.UprightCentre(),
                                             board_mm));
  }
  if (eye.calibrated && eye.coverage < options.min_coverage) {
    eye.reasons.push_back("poor-coverage");
    const Eigen::Vector2d target =
        eye.uncovered_centroid.value_or(geometry.sub_image.UprightCentre());
    std::snprintf(text, sizeof(text),
                  "eye %d: the %s of its disc has no corner (coverage "
                  "%.0f %%): take views with the ",
                  eye.eye, DiscPart(geometry, target).c_str(),
                  100.0 * eye.coverage);
    eye.advice.push_back(text + PlacementFor(geometry, target, board_mm));
  }
  if (eye.calibrated &&
      (eye.rms_px > options.high_residual_ratio * unit.median_eye_rms_px ||
       eye.calibration_rms_px >
           options.high_residual_ratio * unit.robust_sigma_px ||
       eye.view_bias_z > options.max_view_bias_z)) {
    eye.reasons.push_back("high-residual");
    std::snprintf(text, sizeof(text),
                  "eye %d: residual RMS %.3f px (unit median %.3f px; the "
                  "calibration's own %.3f px, unit robust sigma %.3f px), "
                  "view-bias z "
                  "%.1f (limit %.1f), %d outliers: check its lens and mount "
                  "(a shift within whole views means it moved during the "
                  "capture) and its corners, re-shoot its views, and "
                  "calibrate with outlier rejection (global)",
                  eye.eye, eye.rms_px, unit.median_eye_rms_px,
                  eye.calibration_rms_px, unit.robust_sigma_px, eye.view_bias_z,
                  options.max_view_bias_z, eye.outliers());
    eye.advice.push_back(text);
  }
  if (eye.calibrated &&
      eye.cross_validation_ratio > options.max_cross_validation_ratio) {
    eye.reasons.push_back("cross-validation");
    std::snprintf(text, sizeof(text),
                  "eye %d: its pairs' disparities differ between the two "
                  "halves of the exposures %.1f times more than predicted: "
                  "its calibration is not stable; add views of it and of "
                  "its neighbours, ",
                  eye.eye, eye.cross_validation_ratio);
    eye.advice.push_back(text + PlacementFor(geometry,
                                             geometry.sub_image.UprightCentre(),
                                             board_mm));
  }
  eye.verdict = eye.reasons.empty() ? "ok" : eye.reasons.front();
}

double MedianBoardDistance(const Calibration& calibration, const Board& board) {
  std::vector<double> distances;
  const Eigen::Vector3d middle(0.5 * board.width_mm(), 0.5 * board.height_mm(),
                               0.0);
  for (const BoardPoseEstimate& b : calibration.board_poses) {
    distances.push_back((b.rig_from_board * middle).norm());
  }
  return distances.empty() ? kDefaultBoardDistanceMm : Median(distances);
}

// The shell prior's estimated spread, from a global calibration's summary.
ShellPriorCheck ReadShellPrior(const Calibration& calibration) {
  ShellPriorCheck check;
  if (calibration.record.strategy != "global" ||
      !calibration.record.HasOptions()) {
    return check;
  }
  const GlobalSummary summary = RecordedGlobalSummary(calibration);
  if (!summary.shell_prior_scale) return check;
  const GlobalSummary::PriorScale& s = *summary.shell_prior_scale;
  check.available = true;
  check.stated_position_sigma_mm = s.stated_position_sigma_mm;
  check.estimated_position_sigma_mm = s.estimated_position_sigma_mm;
  check.stated_axis_sigma_deg = s.stated_axis_sigma_deg;
  check.estimated_axis_sigma_deg = s.estimated_axis_sigma_deg;
  return check;
}

void RunCrossValidation(Inspection& inspection, const Dataset& dataset,
                        const Calibration& calibration,
                        const InspectionOptions& options,
                        const InspectionProgress& progress) {
  CrossValidation& cv = inspection.cross_validation;
  cv.distances_mm = options.cross_validation_distances_mm;
  // The halves are solved by the strategy that made the calibration, with
  // its recorded options.
  std::unique_ptr<StrategyOptions> half_options;
  try {
    half_options = RecordedOptions(calibration);
  } catch (const FormatError& e) {
    cv.note = std::string("not run: ") + e.what();
    return;
  }
  const Strategy& strategy = RecordedStrategy(calibration);
  cv.strategy = strategy.name();
  StrategyRun run;
  run.threads = options.threads;
  Calibration halves[2];
  for (int parity = 0; parity < 2; ++parity) {
    if (progress) {
      progress(std::string("inspect: calibrating the ") +
               (parity == 0 ? "even" : "odd") + " exposures");
    }
    const auto start = std::chrono::steady_clock::now();
    try {
      halves[parity] =
          strategy.Calibrate(DatasetHalf(dataset, parity), *half_options, run);
    } catch (const std::exception& e) {
      cv.note = std::string("a half calibration failed: ") + e.what();
      return;
    }
    cv.half_seconds[parity] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
  }
  cv.run = true;
  cv.note = "even against odd exposures, " + calibration.method;
  cv.half_options = halves[0].record.options;  // what the halves used
  const auto& pairs = calibration.unit.Layout().AdjacentPairs();
  std::vector<std::vector<std::optional<PairDisparityDifference>>> found(
      cv.distances_mm.size(),
      std::vector<std::optional<PairDisparityDifference>>(pairs.size()));
  ParallelFor(pairs.size(), options.threads, [&](size_t p) {
    for (size_t k = 0; k < cv.distances_mm.size(); ++k) {
      found[k][p] = ComparePairDisparity(halves[0], halves[1], pairs[p].first,
                                         pairs[p].second, cv.distances_mm[k]);
    }
  });
  std::vector<double> eye_sum(inspection.eyes.size(), 0.0);
  std::vector<int> eye_count(inspection.eyes.size(), 0);
  for (size_t k = 0; k < cv.distances_mm.size(); ++k) {
    double z2 = 0.0;
    int n = 0;
    std::vector<double> measured;
    for (const auto& d : found[k]) {
      if (!d) continue;
      const CrossValidationPair pair{*d};
      cv.pairs.push_back(pair);
      measured.push_back(d->rms_px);
      if (d->predicted_px > 0) {
        z2 += pair.z() * pair.z();
        ++n;
        for (int eye : {d->first, d->second}) {
          eye_sum[eye - 1] += pair.z() * pair.z();
          ++eye_count[eye - 1];
        }
      }
    }
    cv.z_rms.push_back(n > 0 ? std::sqrt(z2 / n) : 0.0);
    cv.median_difference_px.push_back(Median(measured));
  }
  for (size_t i = 0; i < inspection.eyes.size(); ++i) {
    if (eye_count[i] > 0) {
      inspection.eyes[i].cross_validation_ratio =
          std::sqrt(eye_sum[i] / eye_count[i]);
    }
  }
}

nlohmann::json DistanceLabel(double mm) {
  return std::isinf(mm) ? nlohmann::json("infinity")
                        : nlohmann::json(mm / 1000.0);
}

}  // namespace

int EyeInspection::outliers() const {
  int n = 0;
  for (const CornerResidual& c : corners) n += c.outlier;
  return n;
}

int Inspection::OkCount() const {
  int n = 0;
  for (const EyeInspection& e : eyes) n += e.verdict == "ok";
  return n;
}

void InspectionOptions::Check() const {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(outlier_sigmas > 0, "outlier_sigmas must be > 0");
  require(min_corners_per_view >= 1, "min_corners_per_view must be >= 1");
  require(coverage_radius_fraction > 0 && coverage_radius_fraction < 1,
          "coverage_radius_fraction must be in (0, 1)");
  require(min_exposures >= 1, "min_exposures must be >= 1");
  require(min_coverage >= 0 && min_coverage <= 1,
          "min_coverage must be in [0, 1]");
  require(high_residual_ratio > 1, "high_residual_ratio must be > 1");
  require(max_view_bias_z > 0, "max_view_bias_z must be > 0");
  require(projection_grid_px > 0, "projection_grid_px must be > 0");
  require(spot_sigma_px > 0, "spot_sigma_px must be > 0");
  require(
      !error_distances_m.empty() &&
          std::is_sorted(error_distances_m.begin(), error_distances_m.end()) &&
          error_distances_m.front() > 0,
      "error_distances_m must be positive and ascending");
  require(threads >= 1, "threads must be >= 1");
}

Dataset DatasetHalf(const Dataset& dataset, int parity) {
  Dataset half = dataset;
  half.observations.clear();
  for (const Observation& o : dataset.observations) {
    if (o.exposure % 2 == parity) half.observations.push_back(o);
  }
  half.manifest.observations = static_cast<int>(half.observations.size());
  half.folder =
      dataset.folder + (parity == 0 ? " (even exposures)" : " (odd exposures)");
  return half;
}

namespace {

// Every calibrated eye's corner residuals, then the unit's robust residual
// sigma: 1.4826 x the median |component|.
void ComputeResiduals(Inspection& inspection, const Dataset& dataset,
                      const Calibration& calibration,
                      const InspectionOptions& options) {
  const int eye_count = calibration.unit.EyeCount();
  const ViewIndex index(dataset.board, dataset.observations, eye_count);
  inspection.eyes.resize(eye_count);
  ParallelFor(eye_count, options.threads, [&](size_t i) {
    EyeInspection& eye = inspection.eyes[i];
    eye.eye = static_cast<int>(i) + 1;
    eye.calibrated = calibration.eye(eye.eye).calibrated;
    if (eye.calibrated) {
      eye.corners = EyeResiduals(calibration, index, eye.eye);
    }
  });
  std::vector<double> components;
  for (const EyeInspection& eye : inspection.eyes) {
    for (const CornerResidual& c : eye.corners) {
      components.push_back(c.residual.x());
      components.push_back(c.residual.y());
    }
  }
  inspection.robust_sigma_px = MadSigmaAboutZero(components);
  if (!(inspection.robust_sigma_px > 0)) inspection.robust_sigma_px = 1e-6;
}

// Per eye: residual summary, coverage, the calibration's uncertainty and
// its projection; then the unit's medians.
void SummariseEyes(Inspection& inspection, const Calibration& calibration,
                   const InspectionOptions& options) {
  ParallelFor(inspection.eyes.size(), options.threads, [&](size_t i) {
    EyeInspection& eye = inspection.eyes[i];
    const Eye& geometry = calibration.unit.eye(eye.eye);
    SummariseResiduals(eye, inspection.robust_sigma_px, options);
    ComputeCoverage(eye, geometry, options);
    if (!eye.calibrated) return;
    eye.calibration_rms_px = calibration.eye(eye.eye).rms_px;
    CopyUncertainty(eye, calibration.eye(eye.eye));
    ComputeProjectionUncertainty(eye, geometry, calibration.eye(eye.eye),
                                 options);
  });
  std::vector<double> rms, bias, calibration_rms;
  for (const EyeInspection& eye : inspection.eyes) {
    if (!eye.calibrated || eye.corners_used == 0) continue;
    rms.push_back(eye.rms_px);
    bias.push_back(eye.view_bias_z);
    calibration_rms.push_back(eye.calibration_rms_px);
  }
  inspection.median_eye_rms_px = Median(rms);
  inspection.median_calibration_rms_px = Median(calibration_rms);
  inspection.median_view_bias_z = Median(bias);
}

// The median over eyes of `method`'s predicted error at each distance, and
// where it crosses 1 % and 5 %; nullopt when no eye has a prediction.
std::optional<PooledErrorCurve> PoolErrorCurves(
    const Inspection& inspection, const std::string& method,
    const InspectionOptions& options) {
  PooledErrorCurve pooled;
  pooled.method = method;
  for (size_t k = 0; k < options.error_distances_m.size(); ++k) {
    std::vector<double> values;
    for (const EyeInspection& eye : inspection.eyes) {
      for (const ErrorCurve& c : eye.error_curves) {
        if (c.method == method && std::isfinite(c.error_pct[k])) {
          values.push_back(c.error_pct[k]);
        }
      }
    }
    pooled.median_error_pct.push_back(values.empty() ? std::nan("")
                                                     : Median(values));
  }
  if (std::none_of(pooled.median_error_pct.begin(),
                   pooled.median_error_pct.end(),
                   [](double v) { return std::isfinite(v); })) {
    return std::nullopt;
  }
  pooled.distance_at_1pct_m =
      Crossing(options.error_distances_m, pooled.median_error_pct, 1.0);
  pooled.distance_at_5pct_m =
      Crossing(options.error_distances_m, pooled.median_error_pct, 5.0);
  return pooled;
}

void PredictErrors(Inspection& inspection, const Calibration& calibration,
                   const InspectionOptions& options) {
  const Triangulator triangulator(calibration);
  ParallelFor(inspection.eyes.size(), options.threads, [&](size_t i) {
    EyeInspection& eye = inspection.eyes[i];
    // Without a covariance the prediction would be the centroid noise
    // alone, far below any calibration's error: none is given.
    if (eye.calibrated && calibration.eye(eye.eye).uncertainty) {
      ComputeErrorCurves(eye, triangulator, options);
    }
  });
  for (const std::string method : {"nview", "avg-binocular"}) {
    if (auto pooled = PoolErrorCurves(inspection, method, options)) {
      inspection.pooled_error.push_back(*pooled);
    }
  }
}

}  // namespace

Inspection InspectCalibration(const Dataset& dataset,
                              const Calibration& calibration,
                              const InspectionOptions& options,
                              const InspectionProgress& progress) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  if (calibration.unit.EyeCount() != dataset.manifest.eyes) {
    throw std::invalid_argument(
        "the calibration has " + std::to_string(calibration.unit.EyeCount()) +
        " eyes, the dataset " + std::to_string(dataset.manifest.eyes));
  }
  const auto report = [&](const std::string& m) {
    if (progress) progress(m);
  };
  Inspection inspection;
  inspection.dataset = dataset.folder;
  inspection.calibration_method = calibration.method;
  inspection.error_distances_m = options.error_distances_m;
  inspection.projection_distances_mm = options.projection_distances_mm;
  inspection.median_board_distance_mm =
      MedianBoardDistance(calibration, dataset.board);
  inspection.shell_prior = ReadShellPrior(calibration);
  report("inspect: residuals of every corner");
  ComputeResiduals(inspection, dataset, calibration, options);
  report("inspect: coverage and projection uncertainty");
  SummariseEyes(inspection, calibration, options);
  report("inspect: predicted 3D error against distance");
  PredictErrors(inspection, calibration, options);
  if (options.cross_validation) {
    RunCrossValidation(inspection, dataset, calibration, options, progress);
  } else {
    inspection.cross_validation.note = "not run (--cross_validation=false)";
  }
  for (EyeInspection& eye : inspection.eyes) {
    Judge(eye, calibration.unit.eye(eye.eye), inspection, options);
    for (const std::string& line : eye.advice)
      inspection.advice.push_back(line);
  }
  inspection.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  return inspection;
}

namespace {

nlohmann::json EyeInspectionToJson(const EyeInspection& e,
                                   const InspectionOptions& options) {
  nlohmann::json outliers = nlohmann::json::array();
  for (const CornerResidual& c : e.corners) {
    if (!c.outlier) continue;
    outliers.push_back({{"exposure", c.exposure},
                        {"grid_row", c.grid_row},
                        {"grid_col", c.grid_col},
                        {"residual_px", {c.residual.x(), c.residual.y()}}});
  }
  nlohmann::json projection = nlohmann::json::array();
  for (size_t k = 0; k < e.projection_sigma_median_px.size(); ++k) {
    projection.push_back(
        {{"distance_m", DistanceLabel(options.projection_distances_mm[k])},
         {"median_px", e.projection_sigma_median_px[k]},
         {"max_px", e.projection_sigma_max_px[k]}});
  }
  nlohmann::json curves = nlohmann::json::object();
  for (const ErrorCurve& c : e.error_curves) {
    nlohmann::json values = nlohmann::json::array();
    for (double v : c.error_pct) values.push_back(FiniteOrNull(v));
    curves[c.method] = {
        {"error_pct", values},
        {"distance_at_1pct_m", NumberOrNull(c.distance_at_1pct_m)},
        {"distance_at_5pct_m", NumberOrNull(c.distance_at_5pct_m)}};
  }
  nlohmann::json row = {
      {"eye", e.eye},
      {"verdict", e.verdict},
      {"reasons", e.reasons},
      {"advice", e.advice},
      {"calibrated", e.calibrated},
      {"exposures_used", e.exposures_used},
      {"corners_used", e.corners_used},
      {"residual_rms_px", e.rms_px},
      {"calibration_rms_px", e.calibration_rms_px},
      {"view_bias_z", e.view_bias_z},
      {"outliers", outliers},
      {"coverage", e.coverage},
      {"predicted_error", curves},
      {"projection_uncertainty", projection},
      {"cross_validation_ratio", e.cross_validation_ratio},
      {"figures",
       {{"coverage", "figures/eye_" + std::to_string(e.eye) + "_coverage.png"},
        {"residuals",
         "figures/eye_" + std::to_string(e.eye) + "_residuals.png"}}}};
  row["predicted_sigma"] = nullptr;
  if (e.has_uncertainty) {
    row["predicted_sigma"] = {
        {"fx_px", e.sigma_fx_px},
        {"cx_px", e.sigma_cx_px},
        {"cy_px", e.sigma_cy_px},
        {"principal_point_px", std::hypot(e.sigma_cx_px, e.sigma_cy_px)},
        {"rotation_deg", e.sigma_rotation_deg},
        {"position_mm", e.sigma_position_mm}};
  }
  return row;
}

nlohmann::json CrossValidationToJson(const CrossValidation& cv) {
  nlohmann::json json = {{"run", cv.run}, {"note", cv.note}};
  if (!cv.strategy.empty()) {
    json["strategy"] = cv.strategy;
    json["half_options"] = cv.half_options;
  }
  if (!cv.run) return json;
  nlohmann::json per_distance = nlohmann::json::array();
  for (size_t k = 0; k < cv.distances_mm.size(); ++k) {
    per_distance.push_back(
        {{"distance_m", cv.distances_mm[k] / 1000.0},
         {"z_rms", cv.z_rms[k]},
         {"median_difference_px", cv.median_difference_px[k]}});
  }
  nlohmann::json pairs = nlohmann::json::array();
  for (const CrossValidationPair& p : cv.pairs) {
    pairs.push_back({{"eyes", {p.difference.first, p.difference.second}},
                     {"distance_m", p.difference.distance_mm / 1000.0},
                     {"difference_px", p.difference.rms_px},
                     {"predicted_px", p.difference.predicted_px}});
  }
  json["distances"] = per_distance;
  json["pairs"] = pairs;
  json["half_seconds"] = {cv.half_seconds[0], cv.half_seconds[1]};
  return json;
}

nlohmann::json PooledErrorToJson(const Inspection& inspection) {
  nlohmann::json pooled = nlohmann::json::object();
  for (const PooledErrorCurve& p : inspection.pooled_error) {
    nlohmann::json values = nlohmann::json::array();
    for (double v : p.median_error_pct) values.push_back(FiniteOrNull(v));
    pooled[p.method] = {
        {"median_error_pct", values},
        {"distance_at_1pct_m", NumberOrNull(p.distance_at_1pct_m)},
        {"distance_at_5pct_m", NumberOrNull(p.distance_at_5pct_m)}};
  }
  return pooled;
}

nlohmann::json ShellPriorToJson(const ShellPriorCheck& prior) {
  if (!prior.available) return nullptr;
  return {{"stated_position_sigma_mm", prior.stated_position_sigma_mm},
          {"estimated_position_sigma_mm", prior.estimated_position_sigma_mm},
          {"stated_axis_sigma_deg", prior.stated_axis_sigma_deg},
          {"estimated_axis_sigma_deg", prior.estimated_axis_sigma_deg}};
}

nlohmann::json ThresholdsToJson(const InspectionOptions& options) {
  return {{"outlier_sigmas", options.outlier_sigmas},
          {"min_corners_per_view", options.min_corners_per_view},
          {"coverage_radius_fraction", options.coverage_radius_fraction},
          {"min_exposures", options.min_exposures},
          {"min_coverage", options.min_coverage},
          {"high_residual_ratio", options.high_residual_ratio},
          {"max_view_bias_z", options.max_view_bias_z},
          {"max_cross_validation_ratio", options.max_cross_validation_ratio}};
}

}  // namespace

nlohmann::json InspectionToJson(const Inspection& inspection,
                                const InspectionOptions& options) {
  nlohmann::json eyes = nlohmann::json::array();
  for (const EyeInspection& e : inspection.eyes) {
    eyes.push_back(EyeInspectionToJson(e, options));
  }
  nlohmann::json projection_distances = nlohmann::json::array();
  for (double d : options.projection_distances_mm) {
    projection_distances.push_back(DistanceLabel(d));
  }
  return {
      {"format", "omma.inspection"},
      {"version", 1},
      {"dataset", inspection.dataset},
      {"calibration_method", inspection.calibration_method},
      {"eyes_ok", inspection.OkCount()},
      {"robust_sigma_px", inspection.robust_sigma_px},
      {"median_eye_rms_px", inspection.median_eye_rms_px},
      {"median_calibration_rms_px", inspection.median_calibration_rms_px},
      {"median_view_bias_z", inspection.median_view_bias_z},
      {"median_board_distance_m", inspection.median_board_distance_mm / 1000.0},
      {"thresholds", ThresholdsToJson(options)},
      {"error_distances_m", options.error_distances_m},
      {"spot_sigma_px", options.spot_sigma_px},
      {"spot_offset_deg", options.spot_offset_deg},
      {"projection_distances_m", projection_distances},
      {"eyes", eyes},
      {"pooled_error", PooledErrorToJson(inspection)},
      {"shell_prior", ShellPriorToJson(inspection.shell_prior)},
      {"cross_validation", CrossValidationToJson(inspection.cross_validation)},
      {"advice", inspection.advice},
      {"seconds", inspection.seconds}};
}

}  // namespace omma
