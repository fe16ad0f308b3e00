#include "model/dataset.h"

#include <cmath>
#include <filesystem>

#include "model/camera_unit.h"
#include "model/file_io.h"

namespace omma {

namespace {

nlohmann::json ImagesToJson(const DatasetImages& images) {
  nlohmann::json exposures = nlohmann::json::array();
  for (const ExposureImage& image : images.exposures) {
    exposures.push_back({{"exposure", image.exposure}, {"file", image.file}});
  }
  return {{"exposures", exposures},
          {"flat_field", images.flat_field},
          {"corners_truth", images.corners_truth},
          {"corners_decodable", images.corners_decodable}};
}

DatasetImages ImagesFromJson(const JsonNode& node, int exposure_count) {
  DatasetImages images;
  const JsonNode exposures = node["exposures"];
  for (size_t i = 0; i < exposures.Size(); ++i) {
    ExposureImage image;
    const int first =
        images.exposures.empty() ? 0 : images.exposures.back().exposure + 1;
    image.exposure = exposures[i].IntIn("exposure", first, exposure_count - 1);
    image.file = exposures[i].String("file");
    images.exposures.push_back(image);
  }
  images.flat_field = node.String("flat_field");
  images.corners_truth = node.String("corners_truth");
  images.corners_decodable = node.String("corners_decodable");
  return images;
}

// Upright pixels of a detection lie in the eye's window; a gross outlier
// may stray beyond it, but not by more than the window's size.
bool PixelNearWindow(const Eigen::Vector2d& pixel, const SubImage& sub_image) {
  const double size = sub_image.window_size;
  return pixel.x() >= -size && pixel.x() <= 2 * size && pixel.y() >= -size &&
         pixel.y() <= 2 * size;
}

}  // namespace

nlohmann::json ManifestToJson(const DatasetManifest& m) {
  nlohmann::json files = {{"board", m.board_file},
                          {"observations", m.observations_file}};
  if (!m.truth_file.empty()) files["truth"] = m.truth_file;
  if (!m.design_file.empty()) files["design"] = m.design_file;
  if (!m.images.empty()) files["images"] = ImagesToJson(m.images);
  nlohmann::json json = {{"format", "omma.dataset"},
                         {"version", 1},
                         {"name", m.name},
                         {"shell", ShellConfigToJson(m.shell)},
                         {"sensor", SensorConfigToJson(m.sensor)},
                         {"eyes", m.eyes},
                         {"pairs", m.pairs},
                         {"exposures", m.exposures},
                         {"observations", m.observations},
                         {"files", files}};
  if (m.simulated) {
    json["seed"] = m.seed;
    json["min_qualifying_exposures_per_eye"] =
        m.min_qualifying_exposures_per_eye;
    json["median_qualifying_exposures_per_eye"] =
        m.median_qualifying_exposures_per_eye;
  }
  for (const auto& [key, value] : m.extra.items()) json[key] = value;
  return json;
}

DatasetManifest ManifestFromJson(const JsonNode& node) {
  node.CheckFormat("omma.dataset", 1);
  DatasetManifest m;
  m.name = node.String("name");
  m.simulated = node.Has("seed");
  if (m.simulated) {
    if (!node["seed"].Raw().is_number_unsigned()) {
      node["seed"].Fail("expected a non-negative integer");
    }
    m.seed = node["seed"].Raw().get<uint64_t>();
    m.min_qualifying_exposures_per_eye =
        node.IntAtLeast("min_qualifying_exposures_per_eye", 0);
    m.median_qualifying_exposures_per_eye =
        node.NumberAtLeast("median_qualifying_exposures_per_eye", 0.0);
  }
  m.shell = ShellConfigFromJson(node["shell"]);
  m.sensor = SensorConfigFromJson(node["sensor"]);
  try {
    ShellLayout layout(m.shell, m.sensor);
  } catch (const std::invalid_argument& e) {
    node.FailBelow(e.what());
  }
  m.eyes = node.IntAtLeast("eyes", 1);
  const int layout_eyes = m.shell.EyeCount();
  if (m.eyes != layout_eyes) {
    node["eyes"].Fail("expected " + std::to_string(layout_eyes) +
                      " (the shell's eyes)");
  }
  m.pairs = node.IntAtLeast("pairs", 0);
  const int layout_pairs =
      static_cast<int>(ShellLayout(m.shell, m.sensor).AdjacentPairs().size());
  if (m.pairs != layout_pairs) {
    node["pairs"].Fail("expected " + std::to_string(layout_pairs) + " for " +
                       std::to_string(m.shell.rings) + " rings");
  }
  m.exposures = node.IntIn("exposures", 0, kMaxExposures);
  m.observations = node.IntAtLeast("observations", 0);
  const JsonNode files = node["files"];
  m.board_file = files.String("board");
  m.observations_file = files.String("observations");
  if (files.Has("truth")) m.truth_file = files.String("truth");
  if (files.Has("design")) m.design_file = files.String("design");
  if (files.Has("images")) {
    m.images = ImagesFromJson(files["images"], m.exposures);
  }
  return m;
}

std::string Dataset::TruthPath() const {
  return manifest.truth_file.empty() ? "" : FilePath(manifest.truth_file);
}

std::string Dataset::FilePath(const std::string& name) const {
  if (std::filesystem::path(name).is_absolute()) return name;
  return folder + "/" + name;
}

CameraUnit Dataset::NominalUnit() const {
  if (design) return design->NominalUnit();
  const double focal_px = manifest.sensor.subimage_radius_px /
                          std::tan(DegToRad(manifest.shell.half_fov_deg));
  return CameraUnit::Nominal(manifest.shell, manifest.sensor, focal_px);
}

namespace {

// The manifest repeats the design's shell and sensor (for readers that do
// not know designs); the two must agree.
void CheckDesignMatchesManifest(const UnitDesign& design,
                                const DatasetManifest& m,
                                const std::string& design_path,
                                const std::string& manifest_path) {
  if (ShellConfigToJson(design.shell) != ShellConfigToJson(m.shell)) {
    throw FormatError(design_path + ": shell: expected the shell of " +
                      manifest_path + " (" + ShellConfigToJson(m.shell).dump() +
                      "), got " + ShellConfigToJson(design.shell).dump());
  }
  if (SensorConfigToJson(design.sensor) != SensorConfigToJson(m.sensor)) {
    throw FormatError(design_path + ": sensor: expected the sensor of " +
                      manifest_path + " (" +
                      SensorConfigToJson(m.sensor).dump() + "), got " +
                      SensorConfigToJson(design.sensor).dump());
  }
}

}  // namespace

bool Dataset::HasTruth() const {
  std::error_code error;
  return !manifest.truth_file.empty() &&
         std::filesystem::is_regular_file(TruthPath(), error);
}

std::vector<std::string> Dataset::InputFiles() const {
  const DatasetManifest& m = manifest;
  std::vector<std::string> files = {folder, FilePath("manifest.json"),
                                    FilePath(m.board_file),
                                    FilePath(m.observations_file)};
  if (!m.truth_file.empty()) files.push_back(TruthPath());
  if (!m.design_file.empty()) files.push_back(FilePath(m.design_file));
  for (const std::string& name : {m.images.flat_field, m.images.corners_truth,
                                  m.images.corners_decodable}) {
    if (!name.empty()) files.push_back(FilePath(name));
  }
  for (const ExposureImage& image : m.images.exposures) {
    files.push_back(FilePath(image.file));
  }
  return files;
}

Dataset ReadDataset(const std::string& folder) {
  Dataset dataset;
  dataset.folder = folder;
  const std::string manifest_path = folder + "/manifest.json";
  const nlohmann::json manifest_json = ReadJsonFile(manifest_path);
  dataset.manifest =
      ManifestFromJson(JsonNode::Root(manifest_json, manifest_path));
  const DatasetManifest& m = dataset.manifest;
  if (!m.design_file.empty()) {
    const std::string design_path = dataset.FilePath(m.design_file);
    dataset.design = ReadUnitDesign(design_path);
    CheckDesignMatchesManifest(*dataset.design, m, design_path, manifest_path);
  }
  dataset.board = ReadBoard(dataset.FilePath(m.board_file));
  const std::string observations_path = dataset.FilePath(m.observations_file);
  dataset.observations = ReadObservations(observations_path);
  if (static_cast<int>(dataset.observations.size()) != m.observations) {
    throw FormatError(observations_path + ": holds " +
                      std::to_string(dataset.observations.size()) +
                      " observations, the manifest says " +
                      std::to_string(m.observations));
  }
  const DatasetImages& images = m.images;
  std::vector<std::string> image_files = {
      images.flat_field, images.corners_truth, images.corners_decodable};
  for (const ExposureImage& image : images.exposures) {
    image_files.push_back(image.file);
  }
  for (const std::string& file : image_files) {
    if (!file.empty() && !std::filesystem::exists(dataset.FilePath(file))) {
      throw FormatError(manifest_path + ": files.images: " + file +
                        " is missing from " + folder);
    }
  }
  const Board& board = dataset.board;
  const ShellLayout layout(m.shell, m.sensor);
  for (size_t i = 0; i < dataset.observations.size(); ++i) {
    const Observation& o = dataset.observations[i];
    std::string problem;
    if (o.eye < 1 || o.eye > m.eyes) {
      problem = "eye " + std::to_string(o.eye) + " is not in 1.." +
                std::to_string(m.eyes);
    } else if (!PixelNearWindow(o.pixel, layout.Eye(o.eye).sub_image)) {
      const int size = layout.Eye(o.eye).sub_image.window_size;
      problem = "pixel (" + FormatNumber(o.pixel.x()) + ", " +
                FormatNumber(o.pixel.y()) + ") is far outside eye " +
                std::to_string(o.eye) + "'s " + std::to_string(size) + " x " +
                std::to_string(size) + " px sub-image (expected " +
                std::to_string(-size) + " to " + std::to_string(2 * size) + ")";
    } else if (o.exposure >= m.exposures) {
      problem = "exposure " + std::to_string(o.exposure) +
                " is not below the manifest's " + std::to_string(m.exposures);
    } else if (o.grid_row > board.rows() || o.grid_col > board.cols()) {
      problem = "grid corner (" + std::to_string(o.grid_row) + ", " +
                std::to_string(o.grid_col) + ") is off the " +
                std::to_string(board.rows()) + " x " +
                std::to_string(board.cols()) + " board";
    }
    if (!problem.empty()) {
      throw FormatError(observations_path + ": line " + std::to_string(i + 2) +
                        ": " + problem);
    }
  }
  return dataset;
}

}  // namespace omma
