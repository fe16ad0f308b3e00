// Strategy comparisons: several calibrations of one true unit, each judged
// with EvaluateCalibration, side by side. The JSON file is
// "omma.comparison" v1 (docs/formats.md): one "omma.calibration_report" per
// calibration, with its label and file.
#ifndef OMMA_EVAL_COMPARISON_H_
#define OMMA_EVAL_COMPARISON_H_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/calibration_errors.h"
#include "model/calibration.h"
#include "model/camera_unit.h"
#include "model/file_io.h"

namespace omma {

struct ComparisonEntry {
  std::string label;  // column header, unique within a comparison
  std::string file;   // the calibration file; empty when in memory
  CalibrationErrors report;
};

struct Comparison {
  std::string truth_file;  // empty when in memory
  std::vector<ComparisonEntry> entries;
};

// One label per calibration: its method when the methods are distinct;
// otherwise a repeated method gets the file's name without folder and
// ".json" in parentheses ("global (calib-a)"), or its 1-based position
// ("global #2") where the file names do not tell them apart. `files` is
// empty or has one entry per method. Used wherever calibrations are
// compared side by side (eval compare, eval distance).
std::vector<std::string> DefaultComparisonLabels(
    const std::vector<std::string>& methods,
    const std::vector<std::string>& files = {});

// Evaluates every calibration against `truth`. `files` (empty or one per
// calibration) are recorded as each report's calibration_file and the
// entry's file; `labels` (empty for DefaultComparisonLabels, or one per
// calibration) must be distinct and non-empty. Throws std::invalid_argument
// when there is no calibration, on size or label mismatches, and when a
// calibration does not match the truth's layout (naming which one).
Comparison CompareCalibrations(
    const CameraUnit& truth, const std::vector<Calibration>& calibrations,
    const std::vector<std::string>& files = {},
    const std::vector<std::string>& labels = {},
    const EvaluationOptions& options = EvaluationOptions());

//   {"format": "omma.comparison", "version": 1, "truth": "truth.json",
//    "reports": [{"label": .., "file": .., "report": {calibration_report}}]}
nlohmann::json ComparisonToJson(const Comparison& comparison);
// Validated: at least one report, distinct labels, each report read with
// CalibrationErrorsFromJson (summaries recomputed from its rows).
Comparison ComparisonFromJson(const JsonNode& node);
Comparison ReadComparison(const std::string& path);
// Atomic (temporary name, then rename).
void WriteComparison(const std::string& path, const Comparison& comparison);

// For a terminal: the truth, one line per column (label, method, dataset,
// file), then FormatComparisonTable of the reports under their labels.
std::string FormatComparison(const Comparison& comparison);

}  // namespace omma

#endif  // OMMA_EVAL_COMPARISON_H_
