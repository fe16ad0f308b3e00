#include "datasets-synthetic/synthetic_dataset.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <opencv2/core.hpp>

#include "datasets-synthetic/raw_renderer.h"
#include "datasets-synthetic/unit_generator.h"
#include "image/png_codec.h"
#include "model/file_io.h"

namespace omma {

nlohmann::json TruthToJson(const SyntheticTruth& truth) {
  nlohmann::json bias = nlohmann::json::array();
  for (const Eigen::Vector2d& b : truth.detection_bias_px) {
    bias.push_back({b.x(), b.y()});
  }
  nlohmann::json exposures = nlohmann::json::array();
  for (size_t i = 0; i < truth.exposures.size(); ++i) {
    const PlannedExposure& e = truth.exposures[i];
    exposures.push_back({{"index", i},
                         {"pose_set", e.pose_set},
                         {"aim", {e.aim.x(), e.aim.y(), e.aim.z()}},
                         {"rig_from_board", PoseToJson(e.rig_from_board)},
                         {"qualifying_eyes", e.qualifying_eyes}});
  }
  return {{"format", "omma.truth"},
          {"version", 1},
          {"unit", CameraUnitToJson(truth.unit)},
          {"board_warp", BoardWarpToJson(truth.board_warp)},
          {"detection_bias_px", bias},
          {"exposures", exposures},
          {"outlier_rows", truth.outlier_rows},
          {"wrong_id_rows", truth.wrong_id_rows}};
}

SyntheticTruth TruthFromJson(const JsonNode& node) {
  node.CheckFormat("omma.truth", 1);
  SyntheticTruth truth;
  truth.unit = CameraUnitFromJson(node["unit"]);
  truth.board_warp = BoardWarpFromJson(node["board_warp"]);
  const JsonNode bias = node["detection_bias_px"];
  if (static_cast<int>(bias.Size()) != truth.unit.EyeCount()) {
    bias.Fail("expected one [x, y] per eye");
  }
  for (size_t i = 0; i < bias.Size(); ++i) {
    const std::vector<double> b = bias[i].Numbers(2);
    truth.detection_bias_px.emplace_back(b[0], b[1]);
  }
  const JsonNode exposures = node["exposures"];
  for (size_t i = 0; i < exposures.Size(); ++i) {
    const JsonNode e = exposures[i];
    PlannedExposure exposure;
    exposure.pose_set = e.IntAtLeast("pose_set", 0);
    const std::vector<double> aim = e["aim"].Numbers(3);
    exposure.aim = {aim[0], aim[1], aim[2]};
    exposure.rig_from_board = PoseFromJson(e["rig_from_board"]);
    const JsonNode eyes = e["qualifying_eyes"];
    for (size_t k = 0; k < eyes.Size(); ++k) {
      exposure.qualifying_eyes.push_back(eyes[k].Int(1, truth.unit.EyeCount()));
    }
    truth.exposures.push_back(exposure);
  }
  const JsonNode outliers = node["outlier_rows"];
  for (size_t k = 0; k < outliers.Size(); ++k) {
    truth.outlier_rows.push_back(
        static_cast<size_t>(outliers[k].Int(0, INT32_MAX)));
  }
  if (node.Has("wrong_id_rows")) {
    const JsonNode wrong = node["wrong_id_rows"];
    for (size_t k = 0; k < wrong.Size(); ++k) {
      truth.wrong_id_rows.push_back(
          static_cast<size_t>(wrong[k].Int(0, INT32_MAX)));
    }
  }
  return truth;
}

SyntheticTruth ReadTruth(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  return TruthFromJson(JsonNode::Root(json, path));
}

CameraUnit ReadTrueUnit(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  const JsonNode root = JsonNode::Root(json, path);
  const std::string format = root.String("format");
  if (format == "omma.truth") return TruthFromJson(root).unit;
  if (format == "omma.camera_unit") return CameraUnitFromJson(root);
  root["format"].Fail(
      "expected \"omma.truth\" or \"omma.camera_unit\", got \"" + format +
      "\"");
}

UnitDesign DesignOfConfig(const SyntheticConfig& config) {
  UnitDesign design;
  design.name = config.name;
  design.shell = config.shell;
  design.sensor = config.sensor;
  design.nominal_focal_px = config.intrinsics.focal_px;
  design.tolerances.position_sigma_mm = config.manufacturing.position_sigma_mm;
  design.tolerances.axis_sigma_deg = config.manufacturing.axis_tilt_sigma_deg;
  design.tolerances.roll_sigma_deg = config.manufacturing.roll_sigma_deg;
  return design;
}

SyntheticDataset SimulateDataset(const SyntheticConfig& config,
                                 const ProgressCallback& progress,
                                 const CapturePlan* plan,
                                 const std::string& plan_file) {
  SyntheticDataset d;
  d.config = config;
  d.board = config.MakeBoard();
  if (progress) progress("generating the true unit");
  GeneratedUnit generated = GenerateTrueUnit(config);
  d.truth.unit = std::move(generated.unit);
  d.truth.detection_bias_px = std::move(generated.detection_bias_px);
  d.truth.board_warp = config.realism.board_warp;

  const double max_obliquity = DegToRad(config.observations.max_obliquity_deg);
  if (plan != nullptr) {
    plan->CheckBoard(d.board, plan_file);
    std::vector<CapturePose> ordered = plan->poses;
    std::sort(ordered.begin(), ordered.end(),
              [](const CapturePose& a, const CapturePose& b) {
                return a.order < b.order;
              });
    CapturePlan sorted = *plan;
    sorted.poses = ordered;
    if (progress) {
      progress("exposures from the capture plan " + plan_file + " (" +
               std::to_string(ordered.size()) + " poses)");
    }
    d.plan = PlanAtPoses(d.truth.unit, d.board, d.truth.board_warp,
                         sorted.Exposures(),
                         config.exposures.min_markers_per_view, max_obliquity);
  } else {
    d.plan = PlanExposures(d.truth.unit, d.board, d.truth.board_warp,
                           config.exposures, max_obliquity, progress);
  }
  d.truth.exposures = d.plan.exposures;

  if (progress) progress("simulating corner observations");
  d.simulated = SimulateCorners(d.truth.unit, d.truth.detection_bias_px,
                                d.board, d.truth.board_warp, d.plan.exposures,
                                config.observations, config.seed);
  d.truth.outlier_rows = d.simulated.outlier_rows;
  d.truth.wrong_id_rows = d.simulated.wrong_id_rows;

  d.design = DesignOfConfig(config);
  DatasetManifest& m = d.manifest;
  const ShellLayout& layout = d.truth.unit.Layout();
  m.name = config.name;
  m.simulated = true;
  m.seed = config.seed;
  m.design_file = "design.json";
  m.shell = config.shell;
  m.sensor = config.sensor;
  m.eyes = layout.EyeCount();
  m.pairs = static_cast<int>(layout.AdjacentPairs().size());
  m.exposures = static_cast<int>(d.plan.exposures.size());
  m.observations = static_cast<int>(d.simulated.observations.size());
  m.min_qualifying_exposures_per_eye = d.plan.MinQualifying();
  m.median_qualifying_exposures_per_eye = d.plan.MedianQualifying();
  m.truth_file = "truth.json";
  m.extra = {{"coverage", "coverage.csv"},
             {"outliers", d.simulated.outlier_rows.size()},
             {"wrong_ids", d.simulated.wrong_id_rows.size()},
             {"config", config.source}};
  return d;
}

namespace {

std::string CoverageCsv(const SyntheticDataset& d) {
  std::vector<int> observations(d.truth.unit.EyeCount(), 0);
  for (const Observation& o : d.simulated.observations)
    ++observations[o.eye - 1];
  std::string csv =
      "eye,ring,qualifying_exposures,observed_exposures,observations\n";
  char line[96];
  for (const Eye& eye : d.truth.unit.eyes()) {
    std::snprintf(line, sizeof(line), "%d,%d,%d,%d,%d\n", eye.id, eye.ring,
                  d.plan.qualifying_per_eye[eye.id - 1],
                  d.simulated.observed_exposures_per_eye[eye.id - 1],
                  observations[eye.id - 1]);
    csv += line;
  }
  return csv;
}

// Wall-clock and process CPU seconds (all threads) since construction.
class Stopwatch {
 public:
  double Wall() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                         wall_)
        .count();
  }
  double Cpu() const {
    return static_cast<double>(std::clock() - cpu_) / CLOCKS_PER_SEC;
  }

 private:
  std::chrono::steady_clock::time_point wall_ =
      std::chrono::steady_clock::now();
  std::clock_t cpu_ = std::clock();
};

std::string ExposureImageName(int exposure) {
  char name[48];
  std::snprintf(name, sizeof(name), "images/exposure_%04d.png", exposure);
  return name;
}

// Renders the raw image of exposures 0 .. count-1 into `out` and adds
// their corner truth.
void WriteExposureImages(AtomicDirectory& out, const SyntheticDataset& d,
                         const RawRenderer& renderer, int count,
                         const ProgressCallback& progress,
                         DatasetImages* images, ImageCornerTruth* corners) {
  const double max_obliquity =
      DegToRad(d.config.observations.max_obliquity_deg);
  double render_wall = 0.0, render_cpu = 0.0, write_wall = 0.0;
  char line[160];
  for (int e = 0; e < count; ++e) {
    const Pose& rig_from_board = d.plan.exposures[e].rig_from_board;
    const Stopwatch render;
    const cv::Mat image = renderer.RenderExposure(
        rig_from_board, ExposureNoiseSeed(d.config.seed, e));
    const double wall = render.Wall(), cpu = render.Cpu();
    const Stopwatch write;
    images->exposures.push_back({e, ExposureImageName(e)});
    WritePngFile(out.FilePath(images->exposures.back().file), image);
    AddImageCornerTruth(d.truth.unit, d.board, d.truth.board_warp,
                        rig_from_board, e, d.config.render.decodable_margin_px,
                        max_obliquity, corners);
    render_wall += wall;
    render_cpu += cpu;
    write_wall += write.Wall();
    std::snprintf(line, sizeof(line),
                  "image %d/%d rendered in %.2f s (%.2f s CPU), written in "
                  "%.2f s",
                  e + 1, count, wall, cpu, write.Wall());
    if (progress) progress(line);
  }
  if (count > 0 && progress) {
    std::snprintf(line, sizeof(line),
                  "%d images: %.2f s (%.2f s CPU) to render and %.2f s to "
                  "write each, on average",
                  count, render_wall / count, render_cpu / count,
                  write_wall / count);
    progress(line);
  }
}

// Renders images/ (see WriteSyntheticDataset) and returns its listing.
DatasetImages WriteRawImages(AtomicDirectory& out, const SyntheticDataset& d,
                             const ImageRendering& rendering,
                             const ProgressCallback& progress) {
  std::error_code error;
  std::filesystem::create_directory(out.FilePath("images"), error);
  if (error) {
    throw FormatError(out.FilePath("images") + ": cannot create (" +
                      error.message() + ")");
  }
  const Stopwatch tables;
  const RawRenderer renderer(d.truth.unit, d.board, d.truth.board_warp,
                             d.config.render);
  char line[160];
  std::snprintf(line, sizeof(line), "ray tables of %d eyes in %.1f s",
                d.truth.unit.EyeCount(), tables.Wall());
  if (progress) progress(line);

  DatasetImages images;
  images.flat_field = "images/flat_field.png";
  images.corners_truth = "images/corners_truth.csv";
  images.corners_decodable = "images/corners_decodable.csv";
  WritePngFile(out.FilePath(images.flat_field),
               renderer.RenderFlatField(FlatFieldNoiseSeed(d.config.seed)));
  if (progress) progress("flat field written");

  const int total = static_cast<int>(d.plan.exposures.size());
  const int count = rendering.max_exposures > 0
                        ? std::min(rendering.max_exposures, total)
                        : total;
  ImageCornerTruth corners;
  WriteExposureImages(out, d, renderer, count, progress, &images, &corners);
  WriteObservations(out.FilePath(images.corners_truth), corners.visible);
  WriteObservations(out.FilePath(images.corners_decodable), corners.decodable);
  return images;
}

}  // namespace

DatasetManifest WriteSyntheticDataset(AtomicDirectory& out,
                                      const SyntheticDataset& d,
                                      const ImageRendering& rendering,
                                      const ProgressCallback& progress) {
  DatasetManifest manifest = d.manifest;
  if (rendering.enabled) {
    manifest.images = WriteRawImages(out, d, rendering, progress);
    manifest.extra["render"] = RenderConfigToJson(d.config.render);
  }
  WriteJsonFile(out.FilePath("manifest.json"), ManifestToJson(manifest));
  WriteBoard(out.FilePath(d.manifest.board_file), d.board);
  WriteUnitDesign(out.FilePath(d.manifest.design_file), d.design);
  WriteJsonFile(out.FilePath(d.manifest.truth_file), TruthToJson(d.truth));
  WriteObservations(out.FilePath(d.manifest.observations_file),
                    d.simulated.observations);
  WriteFileAtomically(out.FilePath("coverage.csv"), CoverageCsv(d));
  out.Commit();
  return manifest;
}

}  // namespace omma
