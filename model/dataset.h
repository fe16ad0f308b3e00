// A dataset folder: what `omma simulate` writes and `omma calibrate` reads.
//
//   manifest.json      "omma.dataset" v1: the unit's shell and sensor, the
//                      counts, the seed and the file names below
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
#include <string>
#include <vector>

#include "model/board.h"
#include "model/observations.h"
#include "model/shell_layout.h"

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
  uint64_t seed = 0;
  ShellConfig shell;
  SensorConfig sensor;
  int eyes = 0;
  int pairs = 0;
  int exposures = 0;
  int observations = 0;
  int min_qualifying_exposures_per_eye = 0;
  double median_qualifying_exposures_per_eye = 0.0;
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
  Board board = Board::PaperA0();
  std::vector<Observation> observations;
  std::string TruthPath() const;  // empty when there is none
  // Whether the manifest names a truth file and it is there.
  bool HasTruth() const;
  // Every file and folder the dataset consists of (the folder, manifest,
  // board, observations, truth and images): a command's inputs, which its
  // outputs must never replace (CheckOutputAgainstInputs).
  std::vector<std::string> InputFiles() const;
  // The folder-qualified path of a file the manifest names.
  std::string FilePath(const std::string& name) const;
};

// Reads and cross-checks a dataset folder: observation eye ids within the
// unit, grid corners on the board, exposures below the manifest's count,
// the row count equal to the manifest's, every pixel near its eye's
// sub-image window, every listed image file present (images are not
// loaded). Errors name the file.
Dataset ReadDataset(const std::string& folder);

}  // namespace omma

#endif  // OMMA_MODEL_DATASET_H_
