// The inputs every study against a dataset's truth reads (omma eval
// distance, omma eval depth): the true unit of --dataset and the
// calibrations to judge, each checked to describe the same unit.
#ifndef OMMA_CLI_EVAL_INPUTS_H_
#define OMMA_CLI_EVAL_INPUTS_H_

#include <string>
#include <vector>

#include "eval/distance_experiment.h"
#include "model/camera_unit.h"

namespace omma::cli {

struct TruthStudyInputs {
  std::string truth_path;  // --dataset/truth.json
  // Every file and folder read: what --out must never replace.
  std::vector<std::string> input_files;
  CameraUnit truth;
  // The files in order, labelled by eval compare's rule
  // (DefaultComparisonLabels), then the true unit's own row "truth".
  std::vector<NamedCalibration> calibrations;
};

// Checks --out against every input first (--dataset, its truth, the
// calibration files and `other_inputs`), then reads them. Throws
// FormatError naming the file for a calibration of another unit or one
// whose label would be "truth".
TruthStudyInputs ReadTruthStudyInputs(
    const std::vector<std::string>& calibration_files,
    const std::vector<std::string>& other_inputs = {});

}  // namespace omma::cli

#endif  // OMMA_CLI_EVAL_INPUTS_H_
