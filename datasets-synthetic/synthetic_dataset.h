// A whole synthetic calibration dataset: true unit, exposure plan, corner
// observations and the truth that judges every method (docs/formats.md).
#ifndef OMMA_DATASETS_SYNTHETIC_SYNTHETIC_DATASET_H_
#define OMMA_DATASETS_SYNTHETIC_SYNTHETIC_DATASET_H_

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "datasets-synthetic/capture_plan.h"
#include "datasets-synthetic/corner_simulator.h"
#include "datasets-synthetic/exposure_planner.h"
#include "datasets-synthetic/synthetic_config.h"
#include "model/board.h"
#include "model/camera_unit.h"
#include "model/dataset.h"
#include "model/file_io.h"
#include "model/unit_design.h"

namespace omma {

// truth.json, format "omma.truth" v1.
struct SyntheticTruth {
  CameraUnit unit;
  BoardWarp board_warp;
  std::vector<Eigen::Vector2d> detection_bias_px;  // per eye, id - 1
  std::vector<PlannedExposure> exposures;          // index = exposure
  std::vector<size_t> outlier_rows;   // rows of observations.csv (0-based)
  std::vector<size_t> wrong_id_rows;  // rows with a wrong corner id
};

nlohmann::json TruthToJson(const SyntheticTruth& truth);
SyntheticTruth TruthFromJson(const JsonNode& node);
SyntheticTruth ReadTruth(const std::string& path);
// The true unit of an "omma.truth" file or of an "omma.camera_unit" file,
// chosen by the file's "format" key.
CameraUnit ReadTrueUnit(const std::string& path);

struct SyntheticDataset {
  SyntheticConfig config;
  UnitDesign design;  // what a lab would know of this unit (design.json)
  Board board = Board::PaperA0();
  SyntheticTruth truth;
  ExposurePlan plan;
  SimulatedObservations simulated;
  DatasetManifest manifest;
};

// The design of the units a config simulates: its shell and sensor, the
// mean focal length as the nominal one and the manufacturing spread as
// the tolerances.
UnitDesign DesignOfConfig(const SyntheticConfig& config);

// Generates the unit, plans the exposures and simulates the corners.
// Throws PlanError when an eye cannot be covered. With a capture plan
// (omma simulate --plan) its poses are the exposures, in its order, instead
// of the config's pose sets (which are then not used); its board must be
// the config's (FormatError naming plan_file).
SyntheticDataset SimulateDataset(const SyntheticConfig& config,
                                 const ProgressCallback& progress = nullptr,
                                 const CapturePlan* plan = nullptr,
                                 const std::string& plan_file = "");

// Which raw images WriteSyntheticDataset renders (omma simulate --render).
struct ImageRendering {
  bool enabled = false;
  int max_exposures = 0;  // render the first this many; 0: every exposure
};

// Writes manifest.json, board.json, truth.json, observations.csv and
// coverage.csv into `out` and commits it: nothing is left behind on
// failure. Create the AtomicDirectory before simulating so that an
// unwritable output fails at once. With rendering enabled, also images/:
// the flat field, one raw image per rendered exposure (RawRenderer with
// config.render) and their corner truth, all listed in the manifest;
// progress reports each image's render and PNG times. Returns the manifest
// as written.
DatasetManifest WriteSyntheticDataset(
    AtomicDirectory& out, const SyntheticDataset& dataset,
    const ImageRendering& rendering = {},
    const ProgressCallback& progress = nullptr);

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_SYNTHETIC_DATASET_H_
