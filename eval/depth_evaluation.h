// The depth-map study against the truth (`omma eval depth`, docs/depth.md):
// each scene rendered through the true unit (scene_renderer.h), its depth
// map made with every calibration (measure/depth_map.h, one matching per
// calibration, every triangulation method from it), and judged pixel by
// pixel on the panorama against the scene's exact geometry.
//
// The truth of a panorama pixel p owned by eye n2 at upright pixel x2:
// the ray of x2 through n2's TRUE intrinsics and pose, traced through the
// scene: the true range rho* from n2's true optical centre, and the
// surface. p is eligible when the surface is textured and at least two
// eyes see its point: its true projection lies inside the eye's disc,
// `seen_margin_px` inside the edge (a window match needs its half-width
// plus one pixel of image around the point; completeness_any_view counts
// with no margin), and nothing nearer hides it (the ray from the eye's
// centre meets the point first).
// Per (scene, calibration, method), over the panorama's owned pixels:
//   rel(p) = rho(p) / rho*(p) - 1 at pixels with a depth and a surface;
//   median_rel_error_pct, p90_rel_error_pct: of |rel| x 100 over them
//     (also restricted to rho* in [1, 10] m: median_rel_error_pct_1_10m);
//   completeness: eligible pixels with a depth / eligible pixels;
//   wrong_fraction: pixels with a depth and |rel| > 10 %, or with a depth
//     where the truth has no surface, / pixels with a depth;
//   blockiness: pixel pairs (p, p + s e_x) and (p, p + s e_y), s =
//     jump_offset_px (beyond the matching window, so the two pixels' noise
//     is independent whether or not they share a unit), both with a depth,
//     on one smooth surface (the same SurfaceId at both and half-way);
//     the jump |rel(p) - rel(q)| x 100; across when the two pixels' units
//     (n2, n3) differ, inside otherwise:
//       blockiness = median(jumps across) - median(jumps inside)   (%),
//     so the noise, equal in both, cancels and what remains is the step
//     between units' systematic errors. The truth calibration's is the
//     floor.
#ifndef OMMA_EVAL_DEPTH_EVALUATION_H_
#define OMMA_EVAL_DEPTH_EVALUATION_H_

#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "datasets-synthetic/scene.h"
#include "datasets-synthetic/synthetic_config.h"
#include "eval/distance_experiment.h"
#include "measure/depth_map.h"
#include "measure/panorama.h"
#include "measure/triangulation.h"
#include "model/camera_unit.h"

namespace omma {

struct DepthEvaluationConfig {
  std::vector<std::string> scene_files;
  std::vector<TriangulationMethod> methods = {
      TriangulationMethod::kAveragedBinocular, TriangulationMethod::kNView};
  uint64_t seed = 1;    // the scene images' noise
  RenderConfig render;  // the raw-image model (docs/simulator.md)
  DepthMapOptions matching;
  // An eye sees a point for the completeness when its projection lies
  // this far inside the disc: the half-window plus one pixel, the room a
  // window match needs (completeness_any_view counts with 0).
  double seen_margin_px = 5.0;
  int jump_offset_px = 8;
  double wrong_threshold = 0.10;
  double accuracy_near_mm = 1000.0;
  double accuracy_far_mm = 10000.0;
  // The edges (mm, ascending) of the true-range bins of
  // DepthMetrics::by_true_range; the last bin is open above.
  std::vector<double> range_bin_edges_mm = {0.0,     1000.0,  2000.0,  5000.0,
                                            10000.0, 15000.0, 20000.0, 25000.0};
  // The figures show every calibration with its strategy's triangulation
  // (SolveRecord::triangulation; the truth with nview).
  void Check() const;  // throws std::invalid_argument
};

// The truth on one calibration's panorama.
struct PanoramaTruth {
  cv::Mat range_mm;           // CV_32FC1, NaN where the ray meets no surface
  cv::Mat surface;            // CV_32SC1, SceneHit::SurfaceId or -1
  cv::Mat eligible;           // CV_8UC1, 1: textured and seen by two eyes
  cv::Mat eligible_any_view;  // the same with a margin of 0 px
  cv::Mat eyes_seeing;        // CV_8UC1
};
PanoramaTruth ComputePanoramaTruth(const CameraUnit& truth, const Scene& scene,
                                   const Panorama& panorama,
                                   double seen_margin_px, int threads);

// The pixels with a depth whose true range lies in [from_mm, to_mm).
struct RangeBinMetrics {
  double from_mm = 0.0;
  double to_mm = 0.0;  // infinity for the last bin
  int pixels_with_depth = 0;
  int wrong_pixels = 0;
  std::optional<double> median_rel_error_pct;
  double WrongFraction() const {
    return pixels_with_depth > 0
               ? static_cast<double>(wrong_pixels) / pixels_with_depth
               : 0.0;
  }
};

struct DepthMetrics {
  std::optional<double> median_rel_error_pct;
  std::optional<double> p90_rel_error_pct;
  std::optional<double> median_rel_error_pct_1_10m;
  int pixels_1_10m = 0;
  double completeness = 0.0;
  int eligible_pixels = 0;
  int eligible_with_depth = 0;
  // The same when an eye sees a point anywhere in its disc (no margin).
  double completeness_any_view = 0.0;
  int eligible_any_view_pixels = 0;
  int eligible_any_view_with_depth = 0;
  double wrong_fraction = 0.0;
  int pixels_with_depth = 0;
  int wrong_pixels = 0;
  int pixels_without_surface = 0;  // of wrong_pixels: no true surface
  std::optional<double> blockiness_pct;
  std::optional<double> jump_across_pct;
  std::optional<double> jump_inside_pct;
  int pairs_across = 0;
  int pairs_inside = 0;
  // The errors by the true range (pixels with a depth and a true surface;
  // range_bin_edges_mm).
  std::vector<RangeBinMetrics> by_true_range;
};
// `range_mm` is one method's map of `map`.
DepthMetrics EvaluateDepth(const cv::Mat& range_mm, const DepthMap& map,
                           const PanoramaTruth& truth,
                           const DepthEvaluationConfig& config);
// The signed relative error rel(p) (CV_32FC1, NaN where undefined).
cv::Mat RelativeError(const cv::Mat& range_mm, const PanoramaTruth& truth);

struct DepthRow {
  std::string scene;
  std::string calibration;  // label
  std::string method;
  DepthMetrics metrics;
  double seconds = 0.0;  // the calibration's depth map (all methods)
};

using DepthEvaluationProgress = std::function<void(const std::string&)>;

// Rows per scene, calibration (in the order given), method; the figures
// (one PNG per scene: depth maps and error maps side by side) go to
// `figure_dir` when it is not empty. Throws FormatError for a scene file
// or a calibration of another unit (eye count, shell or sensor differ).
std::vector<DepthRow> RunDepthEvaluation(
    const CameraUnit& truth, const std::vector<NamedCalibration>& calibrations,
    const DepthEvaluationConfig& config, const std::string& figure_dir,
    const DepthEvaluationProgress& progress = nullptr);

// "omma.depth_evaluation" v1 (docs/formats.md).
nlohmann::json DepthRowsToJson(const std::vector<DepthRow>& rows,
                               const DepthEvaluationConfig& config);
std::string FormatDepthTable(const std::vector<DepthRow>& rows);
// The wrong fraction (%) of every row by true range (m), one column per
// bin of by_true_range ("-": no pixel with a depth there).
std::string FormatWrongByRangeTable(const std::vector<DepthRow>& rows);

}  // namespace omma

#endif  // OMMA_EVAL_DEPTH_EVALUATION_H_
