#include "cli/eval_inputs.h"

#include <stdexcept>

#include "cli/flags.h"
#include "datasets-synthetic/synthetic_dataset.h"
#include "eval/calibration_errors.h"
#include "eval/comparison.h"
#include "model/file_io.h"

namespace omma::cli {

TruthStudyInputs ReadTruthStudyInputs(
    const std::vector<std::string>& calibration_files,
    const std::vector<std::string>& other_inputs) {
  RequireFlag("dataset", FLAGS_dataset);
  RequireFlag("out", FLAGS_out);
  if (calibration_files.empty()) {
    throw std::invalid_argument(
        "expected calibration files: --calib A.json,B.json or A.json B.json "
        "after the flags");
  }
  TruthStudyInputs in;
  in.truth_path = FLAGS_dataset + "/truth.json";
  in.input_files = {FLAGS_dataset, in.truth_path};
  in.input_files.insert(in.input_files.end(), calibration_files.begin(),
                        calibration_files.end());
  in.input_files.insert(in.input_files.end(), other_inputs.begin(),
                        other_inputs.end());
  CheckOutputAgainstInputs(FLAGS_out, in.input_files);
  in.truth = ReadTrueUnit(in.truth_path);
  std::vector<Calibration> read;
  std::vector<std::string> methods;
  for (const std::string& file : calibration_files) {
    read.push_back(ReadCalibration(file));
    try {
      CheckSameLayout(in.truth, read.back());
    } catch (const std::invalid_argument& e) {
      throw FormatError(file + ": " + e.what() + " (" + in.truth_path + ")");
    }
    methods.push_back(read.back().method);
  }
  const std::vector<std::string> labels =
      DefaultComparisonLabels(methods, calibration_files);
  for (size_t i = 0; i < read.size(); ++i) {
    if (labels[i] == "truth") {
      throw FormatError(calibration_files[i] +
                        ": a calibration labelled \"truth\" would be "
                        "confused with the true unit's row");
    }
    in.calibrations.push_back({labels[i], std::move(read[i])});
  }
  in.calibrations.push_back({"truth", CalibrationFromUnit(in.truth, "truth")});
  return in;
}

}  // namespace omma::cli
