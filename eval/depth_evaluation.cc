#include "eval/depth_evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "datasets-synthetic/raw_renderer.h"
#include "datasets-synthetic/scene_renderer.h"
#include "eval/calibration_errors.h"
#include "image/figure.h"
#include "image/png_codec.h"
#include "measure/depth_outputs.h"
#include "model/file_io.h"
#include "model/parallel.h"
#include "model/statistics.h"

namespace omma {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// A point is unoccluded from an eye when the eye's ray meets the scene
// within this relative distance of it (plus kOcclusionSlackMm).
constexpr double kOcclusionTolerance = 1e-4;
constexpr double kOcclusionSlackMm = 0.5;
// Figures: each panel's width, and the error maps' colour limit (%).
constexpr int kPanelWidthPx = 800;
constexpr double kErrorLimitPct = 5.0;

// CheckSameLayout, and the shell and pixel pitch the panorama is laid out
// by.
void CheckSameUnit(const CameraUnit& truth, const NamedCalibration& c) {
  try {
    CheckSameLayout(truth, c.calibration);
  } catch (const std::invalid_argument& e) {
    throw FormatError("calibration \"" + c.label + "\": " + e.what());
  }
  const CameraUnit& u = c.calibration.unit;
  const auto describe = [](const CameraUnit& unit) {
    char text[160];
    std::snprintf(text, sizeof(text),
                  "shell %.1f mm at a %.2f deg pitch, %.1f px per pitch",
                  unit.shell().radius_mm, unit.shell().pitch_deg,
                  unit.sensor().pixels_per_pitch);
    return std::string(text);
  };
  if (std::abs(u.shell().radius_mm - truth.shell().radius_mm) > 1e-9 ||
      std::abs(u.shell().pitch_deg - truth.shell().pitch_deg) > 1e-9 ||
      std::abs(u.sensor().pixels_per_pitch - truth.sensor().pixels_per_pitch) >
          1e-9) {
    throw FormatError("calibration \"" + c.label + "\": a unit of " +
                      describe(u) + ", but the dataset's unit has " +
                      describe(truth) +
                      " (expected a calibration of the dataset's unit)");
  }
}

// The signed error colour of `pct`: blue (< 0) - white - red (> 0),
// saturated at +-limit_pct.
cv::Vec3b ErrorColour(double pct, double limit_pct) {
  const double t = std::clamp(pct / limit_pct, -1.0, 1.0);
  const auto fade =
      static_cast<uint8_t>(std::lround(255.0 * (1.0 - std::abs(t))));
  return t < 0 ? cv::Vec3b(255, fade, fade) : cv::Vec3b(fade, fade, 255);
}

// A signed error map in ErrorColour, black where undefined, with a scale
// bar from -limit_pct to +limit_pct.
cv::Mat ErrorPicture(const cv::Mat& rel, const std::string& title,
                     double limit_pct) {
  cv::Mat map(rel.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int v = 0; v < rel.rows; ++v) {
    for (int u = 0; u < rel.cols; ++u) {
      const float e = rel.at<float>(v, u);
      if (!std::isnan(e))
        map.at<cv::Vec3b>(v, u) = ErrorColour(100.0 * e, limit_pct);
    }
  }
  TitledPicture picture(map, title);
  // The bar's fraction f is the error (2 f - 1) limit_pct.
  std::vector<ColourBarTick> ticks;
  for (double pct :
       {limit_pct, limit_pct / 2, 0.0, -limit_pct / 2, -limit_pct}) {
    char label[32];
    std::snprintf(label, sizeof(label), "%+.1f %%", pct);
    ticks.push_back({(pct / limit_pct + 1.0) / 2.0, label});
  }
  picture.AddColourBar(
      [limit_pct](double f) {
        const cv::Vec3b c = ErrorColour(limit_pct * (2.0 * f - 1.0), limit_pct);
        return cv::Scalar(c[0], c[1], c[2]);
      },
      ticks);
  return picture.image();
}

// Eligible pixels with a depth grey, eligible ones without red, depths
// where the truth has no surface yellow, the rest black.
cv::Mat CompletenessPicture(const cv::Mat& range_mm, const PanoramaTruth& truth,
                            const std::string& title) {
  cv::Mat map(range_mm.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int v = 0; v < map.rows; ++v) {
    for (int u = 0; u < map.cols; ++u) {
      const bool depth = !std::isnan(range_mm.at<float>(v, u));
      if (truth.eligible.at<uint8_t>(v, u)) {
        map.at<cv::Vec3b>(v, u) =
            depth ? cv::Vec3b(150, 150, 150) : cv::Vec3b(0, 0, 255);
      } else if (depth && std::isnan(truth.range_mm.at<float>(v, u))) {
        map.at<cv::Vec3b>(v, u) = cv::Vec3b(0, 255, 255);
      } else if (depth) {
        map.at<cv::Vec3b>(v, u) = cv::Vec3b(90, 90, 90);
      }
    }
  }
  return TitledPicture(map, title).image();
}

// The triangulation a calibration is shown with: its strategy's (the
// record's), nview for the truth and any calibration without one.
std::string FigureMethod(const Calibration& calibration) {
  return calibration.record.triangulation.empty()
             ? MethodName(TriangulationMethod::kNView)
             : calibration.record.triangulation;
}

// Metres of a bin edge in mm, as short as it reads: "0.5", "10".
std::string MetresText(double mm) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", mm / 1000.0);
  return text;
}

nlohmann::json RangeBinsJson(const std::vector<RangeBinMetrics>& bins) {
  nlohmann::json out = nlohmann::json::array();
  for (const RangeBinMetrics& b : bins) {
    out.push_back(
        {{"from_m", b.from_mm / 1000.0},
         {"to_m", std::isinf(b.to_mm) ? nlohmann::json(nullptr)
                                      : nlohmann::json(b.to_mm / 1000.0)},
         {"pixels_with_depth", b.pixels_with_depth},
         {"wrong_fraction", b.WrongFraction()},
         {"median_rel_error_pct", NumberOrNull(b.median_rel_error_pct)}});
  }
  return out;
}

// The first three columns of the tables, the calibration's as wide as its
// longest label: "scene calibration method".
std::string RowKey(const std::string& scene, const std::string& calibration,
                   const std::string& method, int calibration_width) {
  char text[256];
  std::snprintf(text, sizeof(text), "%-13s %-*s %-13s", scene.c_str(),
                calibration_width, calibration.c_str(), method.c_str());
  return text;
}

int CalibrationWidth(const std::vector<DepthRow>& rows) {
  size_t width = 12;
  for (const DepthRow& r : rows) width = std::max(width, r.calibration.size());
  return static_cast<int>(std::min<size_t>(width, 60));
}

}  // namespace

void DepthEvaluationConfig::Check() const {
  if (scene_files.empty()) {
    throw std::invalid_argument(
        "depth evaluation: expected at least one scene");
  }
  if (methods.empty()) {
    throw std::invalid_argument(
        "depth evaluation: expected at least one method");
  }
  if (jump_offset_px < 1) {
    throw std::invalid_argument(
        "depth evaluation: jump_offset_px: expected >= 1");
  }
  if (!(seen_margin_px >= 0.0)) {
    throw std::invalid_argument(
        "depth evaluation: seen_margin_px: expected >= 0");
  }
  if (range_bin_edges_mm.empty() ||
      !std::is_sorted(range_bin_edges_mm.begin(), range_bin_edges_mm.end(),
                      std::less_equal<double>())) {
    throw std::invalid_argument(
        "depth evaluation: range_bin_edges_mm: expected ascending edges");
  }
  matching.Check();
  render.Check();
}

PanoramaTruth ComputePanoramaTruth(const CameraUnit& truth, const Scene& scene,
                                   const Panorama& panorama,
                                   double seen_margin_px, int threads) {
  const int size = panorama.geometry().size;
  PanoramaTruth out;
  out.range_mm = cv::Mat(size, size, CV_32FC1, cv::Scalar(kNaN));
  out.surface = cv::Mat(size, size, CV_32SC1, cv::Scalar(-1));
  out.eligible = cv::Mat::zeros(size, size, CV_8UC1);
  out.eligible_any_view = cv::Mat::zeros(size, size, CV_8UC1);
  out.eyes_seeing = cv::Mat::zeros(size, size, CV_8UC1);
  const int count = truth.EyeCount();
  std::vector<EyeRayGrid> rays(static_cast<size_t>(count));
  std::vector<Pose> rig_from_eye(static_cast<size_t>(count));
  ParallelFor(static_cast<size_t>(count), threads, [&](size_t i) {
    const Eye& eye = truth.eyes()[i];
    rays[i] = EyeRayGrid(eye.intrinsics, eye.sub_image.window_size);
    rig_from_eye[i] = eye.eye_from_rig.Inverse();
  });
  const ShellLayout& layout = truth.Layout();
  ParallelFor(static_cast<size_t>(size), threads, [&](size_t row) {
    const int v = static_cast<int>(row);
    for (int u = 0; u < size; ++u) {
      const int id = panorama.owner().at<int16_t>(v, u);
      if (id <= 0) continue;
      const cv::Vec2f x2 = panorama.upright().at<cv::Vec2f>(v, u);
      const Pose& pose = rig_from_eye[static_cast<size_t>(id - 1)];
      const Eigen::Vector3d centre = pose.translation();
      const Eigen::Vector3d direction =
          pose.rotation() *
          rays[static_cast<size_t>(id - 1)].Ray(x2[0], x2[1]).cast<double>();
      const std::optional<SceneHit> hit = scene.Intersect(centre, direction);
      if (!hit) continue;
      out.range_mm.at<float>(v, u) = static_cast<float>(hit->range_mm);
      out.surface.at<int32_t>(v, u) = hit->SurfaceId();
      // The owner sees it (x2 lies in its disc); which neighbours do?
      int seeing = 1, seeing_any = 1;
      for (int other : layout.Eye(id).neighbours) {
        const Eye& eye = truth.eye(other);
        const std::optional<Eigen::Vector2d> pixel =
            eye.intrinsics.Project(eye.eye_from_rig * hit->point);
        if (!pixel) continue;
        const double from_centre =
            (*pixel - eye.sub_image.UprightCentre()).norm();
        if (from_centre > eye.sub_image.radius_px) continue;
        const Eigen::Vector3d from =
            rig_from_eye[static_cast<size_t>(other - 1)].translation();
        const double distance = (hit->point - from).norm();
        const std::optional<SceneHit> first =
            scene.Intersect(from, hit->point - from);
        if (first && first->range_mm >= distance * (1.0 - kOcclusionTolerance) -
                                            kOcclusionSlackMm) {
          ++seeing_any;
          seeing += from_centre <= eye.sub_image.radius_px - seen_margin_px;
        }
      }
      const bool textured = scene.IsTextured(*hit);
      out.eyes_seeing.at<uint8_t>(v, u) = static_cast<uint8_t>(seeing);
      out.eligible.at<uint8_t>(v, u) = textured && seeing >= 2;
      out.eligible_any_view.at<uint8_t>(v, u) = textured && seeing_any >= 2;
    }
  });
  return out;
}

cv::Mat RelativeError(const cv::Mat& range_mm, const PanoramaTruth& truth) {
  cv::Mat rel(range_mm.size(), CV_32FC1, cv::Scalar(kNaN));
  for (int v = 0; v < range_mm.rows; ++v) {
    for (int u = 0; u < range_mm.cols; ++u) {
      const float rho = range_mm.at<float>(v, u);
      const float truth_rho = truth.range_mm.at<float>(v, u);
      if (std::isnan(rho) || std::isnan(truth_rho)) continue;
      rel.at<float>(v, u) = rho / truth_rho - 1.0f;
    }
  }
  return rel;
}

namespace {

std::vector<RangeBinMetrics> EmptyRangeBins(const std::vector<double>& edges) {
  std::vector<RangeBinMetrics> bins;
  for (size_t k = 0; k < edges.size(); ++k) {
    RangeBinMetrics bin;
    bin.from_mm = edges[k];
    bin.to_mm = k + 1 < edges.size() ? edges[k + 1]
                                     : std::numeric_limits<double>::infinity();
    bins.push_back(bin);
  }
  return bins;
}

// Completeness, wrong pixels and the relative error's quantiles, overall,
// per true-range bin and between accuracy_near_mm and accuracy_far_mm.
void MeasurePixelErrors(const cv::Mat& range_mm, const cv::Mat& rel,
                        const cv::Mat& owner, const PanoramaTruth& truth,
                        const DepthEvaluationConfig& config, DepthMetrics& m) {
  std::vector<double> errors, errors_near;
  const std::vector<double>& edges = config.range_bin_edges_mm;
  std::vector<std::vector<double>> binned(edges.size());
  m.by_true_range = EmptyRangeBins(edges);
  for (int v = 0; v < rel.rows; ++v) {
    for (int u = 0; u < rel.cols; ++u) {
      if (owner.at<int16_t>(v, u) <= 0) continue;
      const bool has_depth = !std::isnan(range_mm.at<float>(v, u));
      const bool eligible = truth.eligible.at<uint8_t>(v, u) != 0;
      m.eligible_pixels += eligible;
      m.eligible_with_depth += eligible && has_depth;
      const bool any = truth.eligible_any_view.at<uint8_t>(v, u) != 0;
      m.eligible_any_view_pixels += any;
      m.eligible_any_view_with_depth += any && has_depth;
      if (!has_depth) continue;
      ++m.pixels_with_depth;
      const float e = rel.at<float>(v, u);
      if (std::isnan(e)) {
        ++m.wrong_pixels;  // a depth where the truth has no surface
        ++m.pixels_without_surface;
        continue;
      }
      const double pct = 100.0 * std::abs(e);
      m.wrong_pixels += std::abs(e) > config.wrong_threshold;
      errors.push_back(pct);
      const float truth_rho = truth.range_mm.at<float>(v, u);
      const auto bin = std::upper_bound(edges.begin(), edges.end(),
                                        static_cast<double>(truth_rho));
      if (bin != edges.begin()) {
        const size_t k = static_cast<size_t>(bin - edges.begin()) - 1;
        ++m.by_true_range[k].pixels_with_depth;
        m.by_true_range[k].wrong_pixels += std::abs(e) > config.wrong_threshold;
        binned[k].push_back(pct);
      }
      if (truth_rho >= config.accuracy_near_mm &&
          truth_rho <= config.accuracy_far_mm) {
        errors_near.push_back(pct);
      }
    }
  }
  if (!errors.empty()) {
    m.median_rel_error_pct = Median(errors);
    m.p90_rel_error_pct = Percentile(errors, 0.9);
  }
  for (size_t k = 0; k < binned.size(); ++k) {
    if (!binned[k].empty()) {
      m.by_true_range[k].median_rel_error_pct = Median(std::move(binned[k]));
    }
  }
  m.pixels_1_10m = static_cast<int>(errors_near.size());
  if (!errors_near.empty()) m.median_rel_error_pct_1_10m = Median(errors_near);
}

double Fraction(int part, int whole) {
  return whole > 0 ? static_cast<double>(part) / whole : 0.0;
}

// Blockiness: the median jump of the relative error between pixels
// jump_offset_px apart on one true surface, across measurement units
// against inside one.
void MeasureBlockiness(const cv::Mat& rel, const cv::Mat& owner,
                       const DepthMap& map, const PanoramaTruth& truth,
                       int offset_px, DepthMetrics& m) {
  std::vector<double> across, inside;
  const auto unit_of = [&](int u, int v) {
    return std::make_pair(owner.at<int16_t>(v, u),
                          map.unit_n3.at<int16_t>(v, u));
  };
  const int s = offset_px;
  for (int v = 0; v < rel.rows; ++v) {
    for (int u = 0; u < rel.cols; ++u) {
      const float ep = rel.at<float>(v, u);
      if (std::isnan(ep)) continue;
      const int surface = truth.surface.at<int32_t>(v, u);
      for (const auto& [du, dv] : {std::pair<int, int>{s, 0}, {0, s}}) {
        const int uq = u + du, vq = v + dv;
        if (uq >= rel.cols || vq >= rel.rows) continue;
        const float eq = rel.at<float>(vq, uq);
        if (std::isnan(eq) || truth.surface.at<int32_t>(vq, uq) != surface ||
            truth.surface.at<int32_t>(v + dv / 2, u + du / 2) != surface) {
          continue;
        }
        const double jump = 100.0 * std::abs(ep - eq);
        (unit_of(u, v) == unit_of(uq, vq) ? inside : across).push_back(jump);
      }
    }
  }
  m.pairs_across = static_cast<int>(across.size());
  m.pairs_inside = static_cast<int>(inside.size());
  if (!across.empty()) m.jump_across_pct = Median(across);
  if (!inside.empty()) m.jump_inside_pct = Median(inside);
  if (m.jump_across_pct && m.jump_inside_pct) {
    m.blockiness_pct = *m.jump_across_pct - *m.jump_inside_pct;
  }
}

}  // namespace

DepthMetrics EvaluateDepth(const cv::Mat& range_mm, const DepthMap& map,
                           const PanoramaTruth& truth,
                           const DepthEvaluationConfig& config) {
  DepthMetrics m;
  const cv::Mat rel = RelativeError(range_mm, truth);
  const cv::Mat& owner = map.panorama.owner();
  MeasurePixelErrors(range_mm, rel, owner, truth, config, m);
  m.completeness = Fraction(m.eligible_with_depth, m.eligible_pixels);
  m.completeness_any_view =
      Fraction(m.eligible_any_view_with_depth, m.eligible_any_view_pixels);
  m.wrong_fraction = Fraction(m.wrong_pixels, m.pixels_with_depth);
  MeasureBlockiness(rel, owner, map, truth, config.jump_offset_px, m);
  return m;
}

namespace {

// One calibration's depth maps of a rendered scene and the truth on its
// panorama.
struct SceneResult {
  DepthMap map;
  PanoramaTruth truth;
};

// The figure: the truth, then each calibration with its strategy's
// triangulation; depth above, error below (under the truth: where the
// first column misses).
void WriteDepthFigure(const std::string& path, const std::string& scene_name,
                      const std::vector<NamedCalibration>& calibrations,
                      const std::vector<SceneResult>& results,
                      const DepthEvaluationConfig& config) {
  const size_t truth_index =
      static_cast<size_t>(std::find_if(calibrations.begin(), calibrations.end(),
                                       [](const NamedCalibration& c) {
                                         return c.label == "truth";
                                       }) -
                          calibrations.begin());
  const size_t reference = truth_index < results.size() ? truth_index : 0;
  const auto [near, far] = DepthPictureRange(results[reference].truth.range_mm);
  std::vector<cv::Mat> depth_row = {
      ScaleToWidth(DepthPicture(results[reference].truth.range_mm,
                                "truth (" + scene_name + ")", near, far),
                   kPanelWidthPx)};
  std::vector<cv::Mat> error_row;
  for (size_t c = 0; c < calibrations.size(); ++c) {
    const std::string method = FigureMethod(calibrations[c].calibration);
    for (size_t k = 0; k < config.methods.size(); ++k) {
      if (MethodName(config.methods[k]) != method) continue;
      const cv::Mat& range = results[c].map.range_mm[k];
      const std::string shown = calibrations[c].label + ", " + method;
      depth_row.push_back(
          ScaleToWidth(DepthPicture(range, shown, near, far), kPanelWidthPx));
      if (error_row.empty()) {
        error_row.push_back(ScaleToWidth(
            CompletenessPicture(range, results[c].truth,
                                shown + ": eligible without depth red"),
            kPanelWidthPx));
      }
      error_row.push_back(
          ScaleToWidth(ErrorPicture(RelativeError(range, results[c].truth),
                                    shown + ": error", kErrorLimitPct),
                       kPanelWidthPx));
    }
  }
  WritePngFile(path, TileRows({depth_row, error_row}));
}

}  // namespace

std::vector<DepthRow> RunDepthEvaluation(
    const CameraUnit& truth, const std::vector<NamedCalibration>& calibrations,
    const DepthEvaluationConfig& config, const std::string& figure_dir,
    const DepthEvaluationProgress& progress) {
  config.Check();
  for (const NamedCalibration& c : calibrations) CheckSameUnit(truth, c);
  const auto say = [&](const std::string& text) {
    if (progress) progress(text);
  };
  DepthMapOptions matching = config.matching;
  matching.methods = config.methods;
  std::vector<DepthRow> rows;
  for (const std::string& file : config.scene_files) {
    const Scene scene = ReadScene(file);
    say("scene \"" + scene.name + "\": rendering");
    const SceneRenderer renderer(truth, scene, config.render);
    const RenderedScene rendered = renderer.Render(
        SceneNoiseSeed(config.seed), FlatFieldNoiseSeed(config.seed));
    std::vector<SceneResult> results;
    for (const NamedCalibration& c : calibrations) {
      say("scene \"" + scene.name + "\": depth map with " + c.label);
      const auto start = std::chrono::steady_clock::now();
      SceneResult r;
      r.map = ComputeDepthMap(c.calibration, rendered.raw, file + " (rendered)",
                              rendered.flat, "flat field (rendered)", matching);
      const double seconds = std::chrono::duration<double>(
                                 std::chrono::steady_clock::now() - start)
                                 .count();
      r.truth = ComputePanoramaTruth(truth, scene, r.map.panorama,
                                     config.seen_margin_px, matching.threads);
      for (size_t k = 0; k < config.methods.size(); ++k) {
        DepthRow row;
        row.scene = scene.name;
        row.calibration = c.label;
        row.method = MethodName(config.methods[k]);
        row.metrics = EvaluateDepth(r.map.range_mm[k], r.map, r.truth, config);
        row.seconds = seconds;
        rows.push_back(row);
      }
      results.push_back(std::move(r));
    }
    if (figure_dir.empty()) continue;
    std::filesystem::create_directories(figure_dir);
    WriteDepthFigure(figure_dir + "/depth-" + FileStem(file) + ".png",
                     scene.name, calibrations, results, config);
  }
  return rows;
}

nlohmann::json DepthRowsToJson(const std::vector<DepthRow>& rows,
                               const DepthEvaluationConfig& config) {
  nlohmann::json list = nlohmann::json::array();
  for (const DepthRow& r : rows) {
    const DepthMetrics& m = r.metrics;
    list.push_back(
        {{"scene", r.scene},
         {"calibration", r.calibration},
         {"method", r.method},
         {"median_rel_error_pct", NumberOrNull(m.median_rel_error_pct)},
         {"p90_rel_error_pct", NumberOrNull(m.p90_rel_error_pct)},
         {"median_rel_error_pct_1_10m",
          NumberOrNull(m.median_rel_error_pct_1_10m)},
         {"pixels_1_10m", m.pixels_1_10m},
         {"completeness", m.completeness},
         {"eligible_pixels", m.eligible_pixels},
         {"eligible_with_depth", m.eligible_with_depth},
         {"completeness_any_view", m.completeness_any_view},
         {"wrong_fraction", m.wrong_fraction},
         {"pixels_with_depth", m.pixels_with_depth},
         {"wrong_pixels", m.wrong_pixels},
         {"pixels_without_surface", m.pixels_without_surface},
         {"blockiness", NumberOrNull(m.blockiness_pct)},
         {"jump_across_pct", NumberOrNull(m.jump_across_pct)},
         {"jump_inside_pct", NumberOrNull(m.jump_inside_pct)},
         {"pairs_across", m.pairs_across},
         {"pairs_inside", m.pairs_inside},
         {"by_true_range", RangeBinsJson(m.by_true_range)},
         {"seconds", r.seconds}});
  }
  std::vector<std::string> methods;
  for (TriangulationMethod m : config.methods) methods.push_back(MethodName(m));
  return {
      {"format", "omma.depth_evaluation"},
      {"version", 1},
      {"scenes", config.scene_files},
      {"methods", methods},
      {"seed", config.seed},
      {"seen_margin_px", config.seen_margin_px},
      {"jump_offset_px", config.jump_offset_px},
      {"wrong_threshold", config.wrong_threshold},
      {"accuracy_range_mm", {config.accuracy_near_mm, config.accuracy_far_mm}},
      {"render", RenderConfigToJson(config.render)},
      {"rows", list}};
}

std::string FormatWrongByRangeTable(const std::vector<DepthRow>& rows) {
  if (rows.empty()) return "";
  const int width = CalibrationWidth(rows);
  std::string out = RowKey("scene", "calibration", "method", width);
  char cell[64];
  for (const RangeBinMetrics& b : rows.front().metrics.by_true_range) {
    const std::string range =
        MetresText(b.from_mm) + "-" +
        (std::isinf(b.to_mm) ? std::string() : MetresText(b.to_mm));
    std::snprintf(cell, sizeof(cell), " %7s", range.c_str());
    out += cell;
  }
  out += "\n";
  for (const DepthRow& r : rows) {
    out += RowKey(r.scene, r.calibration, r.method, width);
    for (const RangeBinMetrics& b : r.metrics.by_true_range) {
      if (b.pixels_with_depth == 0) {
        std::snprintf(cell, sizeof(cell), " %7s", "-");
      } else {
        std::snprintf(cell, sizeof(cell), " %7.2f", 100.0 * b.WrongFraction());
      }
      out += cell;
    }
    out += "\n";
  }
  return out;
}

std::string FormatDepthTable(const std::vector<DepthRow>& rows) {
  const int width = CalibrationWidth(rows);
  std::string out = RowKey("scene", "calibration", "method", width);
  char line[256];
  std::snprintf(line, sizeof(line), " %8s %8s %8s %7s %7s %8s %6s\n", "med %",
                "p90 %", "1-10m %", "compl.", "wrong", "blocky %", "s");
  out += line;
  const auto value = [](const std::optional<double>& v) {
    char text[32];
    if (!v) return std::string("-");
    std::snprintf(text, sizeof(text), "%.3f", *v);
    return std::string(text);
  };
  for (const DepthRow& r : rows) {
    const DepthMetrics& m = r.metrics;
    out += RowKey(r.scene, r.calibration, r.method, width);
    std::snprintf(line, sizeof(line), " %8s %8s %8s %7.3f %7.4f %8s %6.1f\n",
                  value(m.median_rel_error_pct).c_str(),
                  value(m.p90_rel_error_pct).c_str(),
                  value(m.median_rel_error_pct_1_10m).c_str(), m.completeness,
                  m.wrong_fraction, value(m.blockiness_pct).c_str(), r.seconds);
    out += line;
  }
  return out;
}

}  // namespace omma
