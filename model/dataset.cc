#include "model/dataset.h"

#include "model/camera_unit.h"
#include "model/file_io.h"

namespace omma {

nlohmann::json ManifestToJson(const DatasetManifest& m) {
  nlohmann::json files = {{"board", m.board_file},
                          {"observations", m.observations_file}};
  if (!m.truth_file.empty()) files["truth"] = m.truth_file;
  nlohmann::json json = {
      {"format", "omma.dataset"},
      {"version", 1},
      {"name", m.name},
      {"seed", m.seed},
      {"shell", ShellConfigToJson(m.shell)},
      {"sensor", SensorConfigToJson(m.sensor)},
      {"eyes", m.eyes},
      {"pairs", m.pairs},
      {"exposures", m.exposures},
      {"observations", m.observations},
      {"min_qualifying_exposures_per_eye", m.min_qualifying_exposures_per_eye},
      {"median_qualifying_exposures_per_eye",
       m.median_qualifying_exposures_per_eye},
      {"files", files}};
  for (const auto& [key, value] : m.extra.items()) json[key] = value;
  return json;
}

DatasetManifest ManifestFromJson(const JsonNode& node) {
  node.CheckFormat("omma.dataset", 1);
  DatasetManifest m;
  m.name = node.String("name");
  if (!node["seed"].Raw().is_number_unsigned()) {
    node["seed"].Fail("expected a non-negative integer");
  }
  m.seed = node["seed"].Raw().get<uint64_t>();
  m.shell = ShellConfigFromJson(node["shell"]);
  m.sensor = SensorConfigFromJson(node["sensor"]);
  m.eyes = node.IntAtLeast("eyes", 1);
  const int layout_eyes = ShellLayout::EyeCountForRings(m.shell.rings);
  if (m.eyes != layout_eyes) {
    node["eyes"].Fail("expected " + std::to_string(layout_eyes) + " for " +
                      std::to_string(m.shell.rings) + " rings");
  }
  m.pairs = node.IntAtLeast("pairs", 0);
  m.exposures = node.IntAtLeast("exposures", 0);
  m.observations = node.IntAtLeast("observations", 0);
  m.min_qualifying_exposures_per_eye =
      node.IntAtLeast("min_qualifying_exposures_per_eye", 0);
  m.median_qualifying_exposures_per_eye =
      node.NumberAtLeast("median_qualifying_exposures_per_eye", 0.0);
  const JsonNode files = node["files"];
  m.board_file = files.String("board");
  m.observations_file = files.String("observations");
  if (files.Has("truth")) m.truth_file = files.String("truth");
  return m;
}

std::string Dataset::TruthPath() const {
  return manifest.truth_file.empty() ? "" : folder + "/" + manifest.truth_file;
}

Dataset ReadDataset(const std::string& folder) {
  Dataset dataset;
  dataset.folder = folder;
  const std::string manifest_path = folder + "/manifest.json";
  const nlohmann::json manifest_json = ReadJsonFile(manifest_path);
  dataset.manifest =
      ManifestFromJson(JsonNode::Root(manifest_json, manifest_path));
  const DatasetManifest& m = dataset.manifest;
  dataset.board = ReadBoard(folder + "/" + m.board_file);
  const std::string observations_path = folder + "/" + m.observations_file;
  dataset.observations = ReadObservations(observations_path);
  if (static_cast<int>(dataset.observations.size()) != m.observations) {
    throw FormatError(observations_path + ": holds " +
                      std::to_string(dataset.observations.size()) +
                      " observations, the manifest says " +
                      std::to_string(m.observations));
  }
  const Board& board = dataset.board;
  for (size_t i = 0; i < dataset.observations.size(); ++i) {
    const Observation& o = dataset.observations[i];
    std::string problem;
    if (o.eye < 1 || o.eye > m.eyes) {
      problem = "eye " + std::to_string(o.eye) + " is not in 1.." +
                std::to_string(m.eyes);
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
