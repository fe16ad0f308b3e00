// A dataset folder: what `omma simulate` writes and `omma calibrate` reads.
//
//   manifest.json      "omma.dataset" v1: the unit's shell and sensor, the
//                      counts, the file names below, and for simulated
//                      datasets the seed and the exposure plan's counts
//   design.json        "omma.unit_design" v1 (model/unit_design.h), when
//                      the manifest names it: every simulated dataset and
//                      every dataset detected from photographs
//   board.json         "omma.board" v1
//   observations.csv   corner observations (observations.h)
//   truth.json         "omma.truth" v1, synthetic datasets only
//   coverage.csv       per-eye exposure coverage, synthetic datasets only
//   images/            raw sensor images, when rendered (simulate --render):
//     exposure_NNNN.png  one per rendered exposure
//     flat_field.png     a uniform white target through every eye
//     corners_truth.csv  true corner projections (observations format)
//     corners_decodable.csv  those with a decodable marker beside them
// All formats are described in docs/formats.md.
#ifndef OMMA_MODEL_DATASET_H_
#define OMMA_MODEL_DATASET_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "model/board.h"
#include "model/camera_unit.h"
#include "model/observations.h"
#include "model/shell_layout.h"
#include "model/unit_design.h"

namespace omma {

// One raw sensor image of an exposure.
struct ExposureImage {
  int exposure = 0;
  std::string file;  // relative to the dataset folder
};

// The raw images of a dataset and the truth beside them; all empty when
// none were rendered. File names are relative to the dataset folder.
struct DatasetImages {
  std::vector<ExposureImage> exposures;  // ascending exposure, no repeats
  std::string flat_field;
  std::string corners_truth;
  std::string corners_decodable;
  bool empty() const { return exposures.empty() && flat_field.empty(); }
};

// The most exposures a dataset may declare (the paper's has about 230);
// the solvers hold a board pose per exposure.
inline constexpr int kMaxExposures = 100000;

struct DatasetManifest {
  std::string name;
  ShellConfig shell;
  SensorConfig sensor;
  int eyes = 0;
  int pairs = 0;
  int exposures = 0;
  int observations = 0;
  // The simulator's seed and its exposure plan's counts; all three are
  // written (and required) only when `simulated`.
  bool simulated = false;
  uint64_t seed = 0;
  int min_qualifying_exposures_per_eye = 0;
  double median_qualifying_exposures_per_eye = 0.0;
  std::string design_file;  // empty for an older dataset without one
  std::string board_file = "board.json";
  std::string observations_file = "observations.csv";
  std::string truth_file;  // empty for a dataset without truth
  DatasetImages images;
  nlohmann::json extra = nlohmann::json::object();  // e.g. the config
};

nlohmann::json ManifestToJson(const DatasetManifest& manifest);
DatasetManifest ManifestFromJson(const JsonNode& node);

struct Dataset {
  std::string folder;
  DatasetManifest manifest;
  std::optional<UnitDesign> design;  // when the manifest names one
  Board board = Board::PaperA0();
  std::vector<Observation> observations;
  std::string TruthPath() const;  // empty when there is none
  // Whether the manifest names a truth file and it is there.
  bool HasTruth() const;
  // Every file and folder the dataset consists of (the folder, manifest,
  // board, observations, truth and images): a command's inputs, which its
  // outputs must never replace (CheckOutputAgainstInputs).
  std::vector<std::string> InputFiles() const;
  // The path of a file the manifest names: relative to the dataset's
  // folder, or an absolute path as written.
  std::string FilePath(const std::string& name) const;
  // The nominal unit calibration starts from: the design's, or for a
  // dataset without one a pinhole of f = subimage_radius / tan(half_fov).
  CameraUnit NominalUnit() const;
};

// Reads and cross-checks a dataset folder: the design's shell and sensor
// equal to the manifest's, observation eye ids within the unit, grid
// corners on the board, exposures below the manifest's count, the row
// count equal to the manifest's, every pixel near its eye's sub-image
// window, every listed image file present (images are not loaded). Errors
// name the file.
Dataset ReadDataset(const std::string& folder);

}  // namespace omma

#endif  // OMMA_MODEL_DATASET_H_
