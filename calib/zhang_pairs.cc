#include "calib/zhang_pairs.h"

#include <algorithm>
#include <cfloat>
#include <climits>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "calib/opencv_conversions.h"
#include "calib/record_json.h"
#include "calib/views.h"
#include "model/parallel.h"

namespace omma {
namespace {

cv::Point3f BoardPoint(const Board& board, int corner_id) {
  const Eigen::Vector3d p = board.CornerPoint(corner_id);
  return {static_cast<float>(p.x()), static_cast<float>(p.y()),
          static_cast<float>(p.z())};
}

cv::Point2f ImagePoint(const Eigen::Vector2d& pixel) {
  return {static_cast<float>(pixel.x()), static_cast<float>(pixel.y())};
}

cv::TermCriteria Criteria(const ZhangPairsOptions& options) {
  return cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS,
                          options.max_iterations, DBL_EPSILON);
}

bool IsFisheye(LensModelId model) {
  return model.opencv().family == OpenCvCounterpart::kFisheye;
}

// Zhang's method in OpenCV for the model's counterpart: cv::calibrateCamera
// with the flags of its terms, or cv::fisheye::calibrate (no skew), from
// the camera matrix `k` and zero distortion; one rvec, tvec per view.
void OpenCvCalibrate(LensModelId model,
                     const std::vector<std::vector<cv::Point3f>>& objects,
                     const std::vector<std::vector<cv::Point2f>>& images,
                     const cv::Size& size, const cv::TermCriteria& criteria,
                     int fixed_flags, cv::Matx33d& k, cv::Mat& distortion,
                     std::vector<cv::Mat>& rvecs, std::vector<cv::Mat>& tvecs) {
  const int coefficients = model.opencv().coefficients;
  distortion = cv::Mat::zeros(1, coefficients, CV_64F);
  if (!IsFisheye(model)) {
    cv::calibrateCamera(objects, images, size, k, distortion, rvecs, tvecs,
                        cv::CALIB_USE_INTRINSIC_GUESS |
                            PinholeDistortionFlags(coefficients) | fixed_flags,
                        criteria);
    return;
  }
  std::vector<cv::Vec3d> r, t;
  cv::fisheye::calibrate(objects, images, size, k, distortion, r, t,
                         cv::fisheye::CALIB_USE_INTRINSIC_GUESS |
                             cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC |
                             cv::fisheye::CALIB_FIX_SKEW | fixed_flags,
                         criteria);
  rvecs.clear();
  tvecs.clear();
  for (size_t v = 0; v < r.size(); ++v) {
    rvecs.push_back(cv::Mat(r[v]).clone());
    tvecs.push_back(cv::Mat(t[v]).clone());
  }
}

// The flags that hold the distortion terms `names` of `model` at their
// start, zero: cv::CALIB_FIX_K1 ... for a pinhole model,
// cv::fisheye::CALIB_FIX_K1 ... for a fisheye one. Throws
// std::invalid_argument for a name the model lacks, and for a subset OpenCV
// cannot hold: p1 and p2 only together (CALIB_FIX_TANGENT_DIST), s1..s4
// only together (CALIB_FIX_S1_S2_S3_S4).
int FixedDistortionFlags(LensModelId model,
                         const std::vector<std::string>& names) {
  const std::vector<int> fixed = model.DistortionIndices(names);
  const auto holds = [&](int coefficient) {
    return std::find(fixed.begin(), fixed.end(),
                     kCoreParameterCount + coefficient) != fixed.end();
  };
  const auto together = [&](int first, int last, const char* names,
                            const char* flag) {
    int held = 0;
    for (int c = first; c <= last; ++c) held += holds(c);
    if (held != 0 && held != last - first + 1) {
      throw std::invalid_argument(std::string("OpenCV holds ") + names +
                                  " only together (" + flag + ")");
    }
    return held != 0;
  };
  if (IsFisheye(model)) {
    constexpr int kFisheyeFix[] = {
        cv::fisheye::CALIB_FIX_K1, cv::fisheye::CALIB_FIX_K2,
        cv::fisheye::CALIB_FIX_K3, cv::fisheye::CALIB_FIX_K4};
    int flags = 0;
    for (int c = 0; c < 4; ++c) flags |= holds(c) ? kFisheyeFix[c] : 0;
    return flags;
  }
  // OpenCV's order: k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4.
  constexpr std::pair<int, int> kRadialFix[] = {
      {0, cv::CALIB_FIX_K1}, {1, cv::CALIB_FIX_K2}, {4, cv::CALIB_FIX_K3},
      {5, cv::CALIB_FIX_K4}, {6, cv::CALIB_FIX_K5}, {7, cv::CALIB_FIX_K6}};
  int flags = 0;
  for (const auto& [coefficient, flag] : kRadialFix) {
    if (holds(coefficient)) flags |= flag;
  }
  if (together(2, 3, "p1 and p2", "CALIB_FIX_TANGENT_DIST")) {
    flags |= cv::CALIB_FIX_TANGENT_DIST;
  }
  if (together(8, 11, "s1..s4", "CALIB_FIX_S1_S2_S3_S4")) {
    flags |= cv::CALIB_FIX_S1_S2_S3_S4;
  }
  return flags;
}

const char* OpenCvCalibrateName(LensModelId model) {
  return IsFisheye(model) ? "cv::fisheye::calibrate" : "cv::calibrateCamera";
}

}  // namespace

EyeZhangResult CalibrateEyeZhang(const ViewIndex& index, const Eye& nominal,
                                 const ZhangPairsOptions& options) {
  EyeZhangResult result;
  result.stats.id = nominal.id;
  const LensModelId model = options.lens_model;
  result.intrinsics = nominal.intrinsics.WithoutDistortion(model);
  std::vector<const View*> views;
  for (const View& view : index.ViewsOfEye(nominal.id)) {
    if (view.whole_markers >= options.min_markers_per_view) {
      views.push_back(&view);
    }
  }
  if (static_cast<int>(views.size()) < options.min_views_per_eye) {
    result.stats.failure =
        "only " + std::to_string(views.size()) +
        " views with >= " + std::to_string(options.min_markers_per_view) +
        " whole markers (needs " + std::to_string(options.min_views_per_eye) +
        ")";
    return result;
  }
  const Board& board = index.board();
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  for (const View* view : views) {
    object_points.emplace_back();
    image_points.emplace_back();
    for (size_t i = 0; i < view->corner_ids.size(); ++i) {
      object_points.back().push_back(BoardPoint(board, view->corner_ids[i]));
      image_points.back().push_back(ImagePoint(view->pixels[i]));
    }
  }
  cv::Matx33d k = CameraMatrix(result.intrinsics);
  cv::Mat dist;
  std::vector<cv::Mat> rvecs, tvecs;
  const int size = nominal.sub_image.window_size;
  try {
    OpenCvCalibrate(model, object_points, image_points, cv::Size(size, size),
                    Criteria(options),
                    FixedDistortionFlags(model, options.fixed_distortion), k,
                    dist, rvecs, tvecs);
  } catch (const cv::Exception& e) {
    result.stats.failure =
        std::string(OpenCvCalibrateName(model)) + " failed: " + e.what();
    return result;
  }
  if (!cv::checkRange(k) || !cv::checkRange(dist)) {
    result.stats.failure =
        std::string(OpenCvCalibrateName(model)) + " gave non-finite intrinsics";
    return result;
  }
  result.intrinsics = IntrinsicsFromCv(model, k, dist);
  ReprojectionSum total;
  for (size_t v = 0; v < views.size(); ++v) {
    const ReprojectionSum sum = ReprojectView(
        result.intrinsics, PoseFromCv(rvecs[v], tvecs[v]), *views[v], board);
    result.stats.views.push_back({views[v]->exposure, sum.corners, sum.Rms()});
    total.sum_squared += sum.sum_squared;
    total.corners += sum.corners;
  }
  result.stats.views_used = static_cast<int>(views.size());
  result.stats.corners_used = total.corners;
  result.stats.rms_px = total.Rms();
  if (!(result.stats.rms_px <= options.max_rms_px)) {
    result.stats.failure =
        "reprojection RMS " + FormatNumber(result.stats.rms_px) +
        " px after the fit (more than " + FormatNumber(options.max_rms_px) +
        "): the corners do not fit a camera";
    result.intrinsics = nominal.intrinsics;
    return result;
  }
  result.stats.calibrated = true;
  return result;
}

namespace {

// cv::fisheye::stereoCalibrate (OpenCV 4.6) sizes its Jacobian by the
// first view's point count and fails on a view of another size, so each
// view keeps as many common corners as the smallest, spread evenly over
// its own (every k-th). Returns the corners kept.
int EqualiseViewSizes(std::vector<std::vector<cv::Point3f>>& object_points,
                      std::vector<std::vector<cv::Point2f>>& first_points,
                      std::vector<std::vector<cv::Point2f>>& second_points) {
  if (object_points.empty()) return 0;
  size_t smallest = object_points.front().size();
  for (const auto& view : object_points) {
    smallest = std::min(smallest, view.size());
  }
  for (size_t v = 0; v < object_points.size(); ++v) {
    const size_t size = object_points[v].size();
    for (size_t i = 0; i < smallest; ++i) {
      const size_t from = i * size / smallest;  // ascending, from >= i
      object_points[v][i] = object_points[v][from];
      first_points[v][i] = first_points[v][from];
      second_points[v][i] = second_points[v][from];
    }
    object_points[v].resize(smallest);
    first_points[v].resize(smallest);
    second_points[v].resize(smallest);
  }
  return static_cast<int>(smallest * object_points.size());
}

// The views in which both eyes of a pair see at least min_common_corners
// common corners: the board points and each eye's pixels of them.
struct CommonViews {
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> first_points, second_points;
  int corners = 0;
};

CommonViews FindCommonViews(const ViewIndex& index, int first, int second,
                            const ZhangPairsOptions& options) {
  CommonViews views;
  for (const View& a : index.ViewsOfEye(first)) {
    const View* b = index.Find(second, a.exposure);
    if (b == nullptr) continue;
    const std::vector<int> common = CommonCorners(a, *b);
    if (static_cast<int>(common.size()) < options.min_common_corners) continue;
    views.object_points.emplace_back();
    views.first_points.emplace_back();
    views.second_points.emplace_back();
    for (int corner : common) {
      views.object_points.back().push_back(BoardPoint(index.board(), corner));
      views.first_points.back().push_back(ImagePoint(a.pixels[a.Find(corner)]));
      views.second_points.back().push_back(
          ImagePoint(b->pixels[b->Find(corner)]));
    }
    views.corners += static_cast<int>(common.size());
  }
  if (IsFisheye(options.lens_model)) {
    views.corners = EqualiseViewSizes(views.object_points, views.first_points,
                                      views.second_points);
  }
  return views;
}

// cv::stereoCalibrate (cv::fisheye's for a fisheye model) of the views,
// second_from_first into r, t; OpenCV's RMS over residual norms. Throws
// cv::Exception.
double StereoFit(const CommonViews& views, const EyeIntrinsics& first,
                 const EyeIntrinsics& second, int window_size,
                 const ZhangPairsOptions& options, cv::Mat& r, cv::Mat& t) {
  cv::Matx33d k1 = CameraMatrix(first);
  cv::Matx33d k2 = CameraMatrix(second);
  cv::Mat d1 = DistortionVector(first);
  cv::Mat d2 = DistortionVector(second);
  const LensModelId model = options.lens_model;
  const int fixed_flags = FixedDistortionFlags(model, options.fixed_distortion);
  const cv::Size size(window_size, window_size);
  if (IsFisheye(model)) {
    const int flags = options.refine_pair_intrinsics
                          ? cv::fisheye::CALIB_USE_INTRINSIC_GUESS |
                                cv::fisheye::CALIB_FIX_SKEW | fixed_flags
                          : cv::fisheye::CALIB_FIX_INTRINSIC;
    return cv::fisheye::stereoCalibrate(views.object_points, views.first_points,
                                        views.second_points, k1, d1, k2, d2,
                                        size, r, t, flags, Criteria(options));
  }
  const int flags =
      options.refine_pair_intrinsics
          ? cv::CALIB_USE_INTRINSIC_GUESS |
                PinholeDistortionFlags(model.opencv().coefficients) |
                fixed_flags
          : cv::CALIB_FIX_INTRINSIC;
  cv::Mat e, f, per_view;
  return cv::stereoCalibrate(views.object_points, views.first_points,
                             views.second_points, k1, d1, k2, d2, size, r, t, e,
                             f, per_view, flags, Criteria(options));
}

// Stereo calibration of (first, second) on their common corners.
PairCalibration CalibratePair(const ViewIndex& index, int first, int second,
                              const EyeIntrinsics& first_intrinsics,
                              const EyeIntrinsics& second_intrinsics,
                              int window_size,
                              const ZhangPairsOptions& options) {
  PairCalibration pair;
  pair.first = first;
  pair.second = second;
  const CommonViews views = FindCommonViews(index, first, second, options);
  pair.common_corners = views.corners;
  pair.views_used = static_cast<int>(views.object_points.size());
  if (pair.views_used < options.min_views_per_pair) {
    pair.failure = pair.views_used == 0
                       ? "no exposure in which both eyes see >= " +
                             std::to_string(options.min_common_corners) +
                             " common corners"
                       : "only " + std::to_string(pair.views_used) +
                             " common views (needs " +
                             std::to_string(options.min_views_per_pair) + ")";
    return pair;
  }
  cv::Mat r, t;
  double rms = 0.0;
  try {
    rms = StereoFit(views, first_intrinsics, second_intrinsics, window_size,
                    options, r, t);
  } catch (const cv::Exception& ex) {
    pair.failure =
        std::string(IsFisheye(options.lens_model) ? "cv::fisheye" : "cv") +
        "::stereoCalibrate failed: " + ex.what();
    return pair;
  }
  Eigen::Matrix3d rotation;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rotation(i, j) = r.at<double>(i, j);
  }
  pair.second_from_first =
      Pose(rotation,
           Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2)));
  // OpenCV's RMS is over residual norms; omma's is per component.
  pair.rms_px = rms / std::sqrt(2.0);
  if (!cv::checkRange(r) || !cv::checkRange(t) ||
      !(pair.rms_px <= options.max_rms_px)) {
    pair.failure = "reprojection RMS " + FormatNumber(pair.rms_px) +
                   " px after the stereo fit (more than " +
                   FormatNumber(options.max_rms_px) +
                   "): the corners do not fit the pair";
    return pair;
  }
  pair.calibrated = true;
  return pair;
}

// The eye the rig is chained from: the centre eye when it is calibrated,
// else the calibrated eye of the innermost ring with the most common
// corners in calibrated pairs (0 when no eye is calibrated).
int RigRoot(const Calibration& calibration) {
  const CameraUnit& unit = calibration.unit;
  const int centre = unit.Layout().CentreEyeId();
  if (calibration.eye(centre).calibrated) return centre;
  std::vector<long> corners(unit.EyeCount() + 1, 0);
  for (const PairCalibration& p : calibration.pairs) {
    if (!p.calibrated) continue;
    corners[p.first] += p.common_corners;
    corners[p.second] += p.common_corners;
  }
  // The centre eye is the ring 0 of the shell, listed last; ring r >= 1.
  int best = 0;
  for (int id = 1; id <= unit.EyeCount(); ++id) {
    if (!calibration.eye(id).calibrated) continue;
    if (best == 0 || unit.eye(id).ring < unit.eye(best).ring ||
        (unit.eye(id).ring == unit.eye(best).ring &&
         corners[id] > corners[best])) {
      best = id;
    }
  }
  return best;
}

// Chains pair extrinsics outward from `root` along a maximum spanning tree
// (Prim) weighted by common corners. Eyes out of reach keep their nominal
// pose and are returned.
std::vector<int> ChainRig(Calibration& calibration, int root) {
  CameraUnit& unit = calibration.unit;
  const int eye_count = unit.EyeCount();
  std::vector<char> reached(eye_count + 1, 0);
  if (root > 0) reached[root] = 1;
  while (true) {
    const PairCalibration* best = nullptr;
    for (const PairCalibration& p : calibration.pairs) {
      if (!p.calibrated || reached[p.first] == reached[p.second]) continue;
      if (!calibration.eye(p.first).calibrated ||
          !calibration.eye(p.second).calibrated) {
        continue;
      }
      if (best == nullptr || p.common_corners > best->common_corners) best = &p;
    }
    if (best == nullptr) break;
    const bool first_known = reached[best->first];
    const int known = first_known ? best->first : best->second;
    const int added = first_known ? best->second : best->first;
    const Pose added_from_known = first_known
                                      ? best->second_from_first
                                      : best->second_from_first.Inverse();
    unit.mutable_eye(added).eye_from_rig =
        added_from_known * unit.eye(known).eye_from_rig;
    reached[added] = 1;
  }
  std::vector<int> unreached;
  for (int id = 1; id <= eye_count; ++id) {
    if (!reached[id]) unreached.push_back(id);
  }
  return unreached;
}

}  // namespace

void ZhangPairsOptions::Check() const {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(min_markers_per_view >= 1, "min_markers_per_view must be >= 1");
  require(min_views_per_eye >= 3, "min_views_per_eye must be >= 3");
  require(min_common_corners >= 4, "min_common_corners must be >= 4");
  require(min_views_per_pair >= 1, "min_views_per_pair must be >= 1");
  require(max_iterations >= 1, "max_iterations must be >= 1");
  require(max_rms_px > 0, "max_rms_px must be > 0");
  require(threads >= 1, "threads must be >= 1");
  if (lens_model.opencv().family == OpenCvCounterpart::kNone) {
    throw std::invalid_argument(
        std::string("lens_model: zhang-pairs calibrates with OpenCV, which "
                    "has no counterpart of ") +
        lens_model.name());
  }
  try {
    CheckOpenCvCanHold(lens_model, fixed_distortion);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("fixed_distortion: ") + e.what());
  }
}

void CheckOpenCvCanHold(LensModelId model,
                        const std::vector<std::string>& names) {
  FixedDistortionFlags(model, names);
}

namespace {

// Zhang's method for every eye, side by side.
void CalibrateEyes(const ViewIndex& index, const ZhangPairsOptions& options,
                   Calibration& calibration) {
  std::vector<EyeZhangResult> eyes(calibration.unit.EyeCount());
  ParallelFor(eyes.size(), options.threads, [&](size_t i) {
    eyes[i] = CalibrateEyeZhang(
        index, calibration.unit.eye(static_cast<int>(i) + 1), options);
  });
  for (EyeZhangResult& e : eyes) {
    calibration.unit.mutable_eye(e.stats.id).intrinsics = e.intrinsics;
    calibration.eyes.push_back(std::move(e.stats));
  }
}

// The stereo calibration of every adjacent pair whose eyes are calibrated.
void CalibratePairs(const ViewIndex& index, const ZhangPairsOptions& options,
                    Calibration& calibration) {
  const auto& adjacent = calibration.unit.Layout().AdjacentPairs();
  calibration.pairs.resize(adjacent.size());
  ParallelFor(adjacent.size(), options.threads, [&](size_t i) {
    const auto [a, b] = adjacent[i];
    if (!calibration.eye(a).calibrated || !calibration.eye(b).calibrated) {
      PairCalibration& p = calibration.pairs[i];
      p.first = a;
      p.second = b;
      p.failure = "eye " +
                  std::to_string(calibration.eye(a).calibrated ? b : a) +
                  " is not calibrated";
      return;
    }
    calibration.pairs[i] =
        CalibratePair(index, a, b, calibration.unit.eye(a).intrinsics,
                      calibration.unit.eye(b).intrinsics,
                      calibration.unit.eye(a).sub_image.window_size, options);
  });
}

// The rig chained from the pairs (RigRoot, ChainRig), said in the rig frame
// and the summary.
void ChainRigAndDescribe(Calibration& calibration, ZhangPairsSummary& summary) {
  const int root = RigRoot(calibration);
  const std::vector<int> unreached = ChainRig(calibration, root);
  const int centre = calibration.unit.Layout().CentreEyeId();
  const std::string rig =
      root == centre ? "chained from eye " + std::to_string(centre) +
                           " along a maximum spanning tree (common corners)"
      : root == 0 ? "no rig: no eye could be calibrated"
                  : "chained from eye " + std::to_string(root) +
                        " (the centre eye " + std::to_string(centre) +
                        " could not be calibrated) along a maximum "
                        "spanning tree (common corners)";
  calibration.extrinsics = ExtrinsicsKind::kPairs;
  calibration.rig_frame.description =
      root == 0 ? rig
                : "the nominal pose of eye " + std::to_string(root) +
                      " in the shell frame; the other eyes " + rig +
                      " of the pair extrinsics (for reference only)";
  calibration.rig_frame.eyes_without_pose = unreached;
  summary.rig = rig;
  summary.rig_root_eye = root;
  summary.rig_unreached_eyes = unreached;
}

}  // namespace

Calibration CalibrateZhangPairs(const Dataset& dataset,
                                const ZhangPairsOptions& options,
                                const ProgressFunction& progress) {
  options.Check();
  const DatasetManifest& m = dataset.manifest;
  Calibration calibration;
  calibration.method = "zhang-pairs";
  calibration.dataset = dataset.folder;
  calibration.unit = dataset.NominalUnit();
  const ViewIndex index(dataset.board, dataset.observations, m.eyes);
  if (progress) {
    progress("zhang-pairs: calibrating " + std::to_string(m.eyes) + " eyes");
  }
  CalibrateEyes(index, options, calibration);
  if (progress) {
    progress("zhang-pairs: stereo calibration of " +
             std::to_string(calibration.unit.Layout().AdjacentPairs().size()) +
             " adjacent pairs");
  }
  CalibratePairs(index, options, calibration);
  ZhangPairsSummary summary;
  summary.library = "OpenCV " CV_VERSION;
  summary.per_eye = std::string(OpenCvCalibrateName(options.lens_model)) +
                    ", " + options.lens_model.DistortionNames() +
                    ", nominal start";
  summary.per_pair =
      std::string(IsFisheye(options.lens_model) ? "cv::fisheye::stereoCalibrate"
                                                : "cv::stereoCalibrate") +
      (options.refine_pair_intrinsics ? ", intrinsics refined"
                                      : ", CALIB_FIX_INTRINSIC");
  ChainRigAndDescribe(calibration, summary);
  calibration.record = {"zhang-pairs", kZhangPairsTriangulation,
                        ZhangPairsOptionsToJson(options),
                        ZhangPairsSummaryToJson(summary), ""};
  return calibration;
}

nlohmann::json ZhangPairsOptionsToJson(const ZhangPairsOptions& o) {
  return {{"lens_model", o.lens_model.name()},
          {"fixed_distortion", o.fixed_distortion},
          {"min_markers_per_view", o.min_markers_per_view},
          {"min_views_per_eye", o.min_views_per_eye},
          {"min_common_corners", o.min_common_corners},
          {"min_views_per_pair", o.min_views_per_pair},
          {"refine_pair_intrinsics", o.refine_pair_intrinsics},
          {"max_iterations", o.max_iterations},
          {"max_rms_px", o.max_rms_px}};
}

ZhangPairsOptions ZhangPairsOptionsFromJson(const JsonNode& node) {
  ZhangPairsOptions o;
  o.lens_model = LensModelFromJson(node["lens_model"]);
  o.fixed_distortion = StringsFromJson(node["fixed_distortion"]);
  o.min_markers_per_view = node.IntAtLeast("min_markers_per_view", 1);
  o.min_views_per_eye = node.IntAtLeast("min_views_per_eye", 3);
  o.min_common_corners = node.IntAtLeast("min_common_corners", 4);
  o.min_views_per_pair = node.IntAtLeast("min_views_per_pair", 1);
  o.refine_pair_intrinsics = node["refine_pair_intrinsics"].Bool();
  o.max_iterations = node.IntAtLeast("max_iterations", 1);
  o.max_rms_px = node.NumberAbove("max_rms_px", 0.0);
  node.CheckNoUnknownKeys();
  try {
    o.Check();
  } catch (const std::invalid_argument& e) {
    node.Fail(std::string("expected consistent options: ") + e.what());
  }
  return o;
}

nlohmann::json ZhangPairsSummaryToJson(const ZhangPairsSummary& s) {
  return {{"library", s.library},
          {"per_eye", s.per_eye},
          {"per_pair", s.per_pair},
          {"rig", s.rig},
          {"rig_root_eye", s.rig_root_eye},
          {"rig_unreached_eyes", s.rig_unreached_eyes}};
}

ZhangPairsSummary ZhangPairsSummaryFromJson(const JsonNode& node) {
  ZhangPairsSummary s;
  s.library = node.String("library");
  s.per_eye = node.String("per_eye");
  s.per_pair = node.String("per_pair");
  s.rig = node.String("rig");
  s.rig_root_eye = node.IntAtLeast("rig_root_eye", 0);
  const JsonNode unreached = node["rig_unreached_eyes"];
  for (size_t i = 0; i < unreached.Size(); ++i) {
    s.rig_unreached_eyes.push_back(unreached[i].Int(1, INT32_MAX));
  }
  node.CheckNoUnknownKeys();
  return s;
}

ZhangPairsOptions RecordedZhangPairsOptions(const Calibration& calibration) {
  return ZhangPairsOptionsFromJson(
      RecordOptionsNode(calibration, "zhang-pairs"));
}

ZhangPairsSummary RecordedZhangPairsSummary(const Calibration& calibration) {
  return ZhangPairsSummaryFromJson(
      RecordSummaryNode(calibration, "zhang-pairs"));
}

}  // namespace omma
