// omma eval: judge results against the truth. Modes (the first positional
// argument): calib.
#include <gflags/gflags.h>

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/command.h"
#include "cli/flags.h"
#include "datasets-synthetic/synthetic_dataset.h"
#include "eval/calibration_errors.h"
#include "eval/calibration_report.h"
#include "model/calibration.h"
#include "model/camera_unit.h"
#include "model/file_io.h"

DEFINE_string(truth, "",
              "The true unit: a dataset's truth.json (\"omma.truth\") or an "
              "\"omma.camera_unit\" file.");
DEFINE_string(calib, "", "Calibration file (\"omma.calibration\").");

namespace omma::cli {
namespace {

constexpr char kModes[] = "calib";

// The unit of an "omma.truth" file or an "omma.camera_unit" file, chosen by
// its "format" key.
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

int RunEvalCalib() {
  RequireFlag("truth", FLAGS_truth);
  RequireFlag("calib", FLAGS_calib);
  const CameraUnit truth = ReadTrueUnit(FLAGS_truth);
  const Calibration calibration = ReadCalibration(FLAGS_calib);
  CalibrationErrors errors = EvaluateCalibration(truth, calibration);
  errors.truth_file = FLAGS_truth;
  errors.calibration_file = FLAGS_calib;
  if (!FLAGS_out.empty()) WriteReport(FLAGS_out, errors);
  std::fputs(FormatReportTable(errors).c_str(), stdout);
  if (!FLAGS_out.empty()) std::printf("\nreport: %s\n", FLAGS_out.c_str());
  return 0;
}

int RunEval(const std::vector<std::string>& args) {
  if (args.empty()) {
    throw std::invalid_argument(std::string("expected a mode (") + kModes +
                                "), e.g. omma eval calib --truth FILE "
                                "--calib FILE");
  }
  if (args[0] != "calib") {
    throw std::invalid_argument("unknown mode \"" + args[0] +
                                "\"; modes: " + kModes);
  }
  if (args.size() > 1) {
    throw std::invalid_argument("unexpected argument \"" + args[1] +
                                "\" (flags are --name=value)");
  }
  return RunEvalCalib();
}

}  // namespace

Command EvalCommand() {
  Command command;
  command.name = "eval";
  command.summary = "judge a calibration against the true unit";
  command.usage =
      "omma eval calib --truth FILE --calib FILE [--out report.json]\n\n"
      "Compares a calibration (omma calibrate) with the true unit it was\n"
      "made from: per eye, the RMS pixel displacement between true and\n"
      "estimated projection over the sub-image disc and the focal length\n"
      "and principal point errors; per adjacent pair, the rotation (deg)\n"
      "and translation (mm) of true^-1 * estimated; the closure of every\n"
      "triangle of pairs; the reprojection RMS overall and per ring.\n"
      "Prints a table of median, p95 and max; --out writes the report\n"
      "(\"omma.calibration_report\", docs/formats.md). --truth takes a\n"
      "dataset's truth.json or an omma.camera_unit file.";
  command.flags = {"truth", "calib", "out"};
  command.run = RunEval;
  command.takes_positional = true;
  return command;
}

}  // namespace omma::cli
