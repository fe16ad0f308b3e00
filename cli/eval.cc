// omma eval: judge results against the truth. Modes (the first positional
// argument): calib (one calibration), compare (several, side by side),
// distance (the paper's laser experiment, cli/eval_distance.cc), depth
// (depth maps of scenes, cli/eval_depth.cc).
#include <gflags/gflags.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/command.h"
#include "cli/flags.h"
#include "datasets-synthetic/synthetic_dataset.h"
#include "eval/calibration_errors.h"
#include "eval/calibration_report.h"
#include "eval/comparison.h"
#include "model/calibration.h"
#include "model/camera_unit.h"
#include "model/file_io.h"

DEFINE_string(labels, "",
              "compare: comma-separated column labels, one per calibration "
              "(default: each method, made unique with the file name).");

namespace omma::cli {
namespace {

constexpr char kModes[] = "calib, compare, distance, depth";

// EvaluateCalibration with the calibration's file named in a mismatch.
CalibrationErrors EvaluateWithFile(const CameraUnit& truth,
                                   const Calibration& calibration,
                                   const std::string& file) {
  try {
    CheckSameLayout(truth, calibration);
  } catch (const std::invalid_argument& e) {
    throw FormatError(file + ": " + e.what() + " (" + FLAGS_truth + ")");
  }
  return EvaluateCalibration(truth, calibration);
}

int RunEvalCalib() {
  RequireFlag("truth", FLAGS_truth);
  RequireFlag("calib", FLAGS_calib);
  if (!FLAGS_out.empty()) {
    CheckOutputAgainstInputs(FLAGS_out, {FLAGS_truth, FLAGS_calib});
    CheckOutputFile(FLAGS_out, OmmaFileKind("omma.calibration_report"));
  }
  const CameraUnit truth = ReadTrueUnit(FLAGS_truth);
  const Calibration calibration = ReadCalibration(FLAGS_calib);
  CalibrationErrors errors = EvaluateWithFile(truth, calibration, FLAGS_calib);
  errors.truth_file = FLAGS_truth;
  errors.calibration_file = FLAGS_calib;
  if (!FLAGS_out.empty()) WriteReport(FLAGS_out, errors);
  std::fputs(FormatReportTable(errors).c_str(), stdout);
  if (!FLAGS_out.empty()) std::printf("\nreport: %s\n", FLAGS_out.c_str());
  return 0;
}

// The calibration files: those of --calib (comma-separated), then the
// positional arguments after the mode.
int RunEvalCompare(const std::vector<std::string>& args) {
  RequireFlag("truth", FLAGS_truth);
  std::vector<std::string> files = SplitCommas(FLAGS_calib);
  files.insert(files.end(), args.begin() + 1, args.end());
  if (files.empty()) {
    throw std::invalid_argument(
        "expected calibration files: --calib A.json,B.json or A.json B.json "
        "after the flags");
  }
  const std::vector<std::string> labels = SplitCommas(FLAGS_labels);
  if (!FLAGS_labels.empty() && labels.size() != files.size()) {
    throw std::invalid_argument(
        "--labels has " + std::to_string(labels.size()) + " labels for " +
        std::to_string(files.size()) + " calibration files");
  }
  if (!FLAGS_out.empty()) {
    std::vector<std::string> inputs = files;
    inputs.push_back(FLAGS_truth);
    CheckOutputAgainstInputs(FLAGS_out, inputs);
    CheckOutputFile(FLAGS_out, OmmaFileKind("omma.comparison"));
  }
  const CameraUnit truth = ReadTrueUnit(FLAGS_truth);
  std::vector<Calibration> calibrations;
  for (const std::string& file : files) {
    calibrations.push_back(ReadCalibration(file));
    EvaluateWithFile(truth, calibrations.back(), file);  // fits the truth?
  }
  Comparison comparison =
      CompareCalibrations(truth, calibrations, files, labels);
  comparison.truth_file = FLAGS_truth;
  for (ComparisonEntry& e : comparison.entries) {
    e.report.truth_file = FLAGS_truth;
  }
  if (!FLAGS_out.empty()) WriteComparison(FLAGS_out, comparison);
  std::fputs(FormatComparison(comparison).c_str(), stdout);
  if (!FLAGS_out.empty()) std::printf("\ncomparison: %s\n", FLAGS_out.c_str());
  return 0;
}

int RunEval(const std::vector<std::string>& args) {
  if (args.empty()) {
    throw std::invalid_argument(std::string("expected a mode (") + kModes +
                                "), e.g. omma eval calib --truth FILE "
                                "--calib FILE");
  }
  if (args[0] == "compare") return RunEvalCompare(args);
  if (args[0] == "depth") {
    std::vector<std::string> files = SplitCommas(FLAGS_calib);
    files.insert(files.end(), args.begin() + 1, args.end());
    return RunEvalDepth(files);
  }
  if (args[0] == "distance") {
    std::vector<std::string> files = SplitCommas(FLAGS_calib);
    files.insert(files.end(), args.begin() + 1, args.end());
    return RunEvalDistance(files);
  }
  if (args.size() > 1) {
    throw std::invalid_argument("unexpected argument \"" + args[1] +
                                "\" (flags are --name=value)");
  }
  return RunEvalCalib();
}

}  // namespace

Command EvalCommand() {
  const std::string calib =
      "omma eval calib --truth FILE --calib FILE [--out report.json]\n\n"
      "Compares a calibration (omma calibrate) with the true unit it was\n"
      "made from: per eye, the RMS pixel displacement between true and\n"
      "estimated projection over the sub-image disc and the focal length\n"
      "and principal point errors; per adjacent pair, the rotation (deg)\n"
      "and translation (mm) of true^-1 * estimated, and the disparity\n"
      "error at 2, 5 and 10 m: the RMS over the first eye's disc of the\n"
      "difference between estimated and true pixel in the second eye of\n"
      "points at that depth (free of the principal point / rotation\n"
      "trade-off of the narrow field); the closure of every triangle of\n"
      "pairs; the reprojection RMS overall and per ring.\n"
      "Prints a table of median, p95 and max; --out writes the report\n"
      "(\"omma.calibration_report\", docs/formats.md). --truth takes a\n"
      "dataset's truth.json or an omma.camera_unit file. The eye position\n"
      "error is |centre_est - centre_true| (mm) in the calibration's own\n"
      "rig frame, not aligned to the truth: the shell frame for global,\n"
      "the frame chained from the rig's root eye's nominal pose for\n"
      "zhang-pairs.";
  const std::string compare =
      "omma eval compare --truth FILE [--calib A.json,B.json,...]\n"
      "                  [--labels a,b,...] [--out compare.json] "
      "[A.json B.json ...]\n\n"
      "Judges several calibrations of the same truth (e.g. one per\n"
      "strategy) and prints one table with a column each, the statistics\n"
      "of eval calib. The files are given as a comma-separated --calib,\n"
      "as arguments after the mode (for names with commas), or both\n"
      "(--calib ones first). Columns are labelled by method, or by\n"
      "--labels. --out writes \"omma.comparison\": per calibration its\n"
      "label, file and the full report of eval calib.";
  const std::string distance =
      "omma eval distance --dataset D --calib A.json,B.json --out DIR\n"
      "    [--eyes 127,25,71] [--first_m 0.8] [--last_m 4.0] [--step_m 0.4]\n"
      "    [--repeats 5] [--offset_deg 2.5] [--seed N] [--threads N]\n"
      "    [--force]\n\n"
      "The paper's laser experiment on D's true unit: per eye and distance\n"
      "a spot rendered near the eye's axis (--offset_deg towards n3, so\n"
      "all four eyes of its unit see it whole), found by the spot detector,\n"
      "addressed and triangulated by binocular, averaged binocular and\n"
      "n-view with each calibration and with the true one (the floor).\n"
      "Writes the folder DIR: distance.json and distance.csv, per (eye,\n"
      "distance, method, calibration) the paper's error p averaged over\n"
      "the repeats, the limit error (3 sigma of the repeats) and the error\n"
      "predicted by the propagated covariance. The work is bounded: at\n"
      "most 1000 distances, 10000 repeats and 100000 spot images in all.\n"
      "The (eye, distance) items run on --threads workers (0: every\n"
      "core); the figures do not depend on the count.\n"
      "An existing DIR is replaced only when omma wrote it and --force is\n"
      "given.";
  const std::string depth =
      "omma eval depth --dataset D --calib A.json,B.json --out DIR\n"
      "    [--scenes a.json,b.json] [--seed N] [--threads N] [--force]\n\n"
      "Depth maps against the truth (docs/depth.md): each scene (default:\n"
      "the standard scenes of datasets-synthetic/scenes/) rendered through\n"
      "D's true unit, reconstructed with each calibration and the true one\n"
      "(the floor), triangulated by avg-binocular and nview, and judged per\n"
      "panorama pixel against the scene's geometry: median and p90 relative\n"
      "range error, completeness (textured pixels two eyes see that get a\n"
      "depth), wrong fraction (> 10 % off), blockiness (the median error\n"
      "jump across measurement-unit boundaries minus inside units) and\n"
      "seconds. Writes the folder DIR: depth.json and per scene\n"
      "depth-<scene>.png (the truth, zhang-pairs with avg-binocular and\n"
      "global with nview, depth maps above their error maps). An existing\n"
      "DIR is replaced only when omma wrote it and --force is given.";
  Command command;
  command.name = "eval";
  command.summary = "judge calibrations and 3D against the truth";
  command.usage =
      "omma eval calib|compare|distance|depth ...: four modes, each with\n"
      "its own page (omma eval calib --help).\n\n" +
      calib + "\n\n" + compare + "\n\n" + distance + "\n\n" + depth;
  command.modes = {
      {"calib", "calib", calib, {"truth", "calib", "out"}},
      {"compare", "compare", compare, {"truth", "calib", "labels", "out"}},
      {"distance",
       "distance",
       distance,
       {"dataset", "calib", "out", "force", "eyes", "first_m", "last_m",
        "step_m", "repeats", "offset_deg", "seed", "threads"}},
      {"depth",
       "depth",
       depth,
       {"dataset", "calib", "out", "force", "scenes", "seed", "threads"}}};
  command.selected_mode = [](const std::vector<std::string>& positional) {
    return positional.empty() ? std::string() : positional[0];
  };
  command.mode_key = "the mode";
  command.run = RunEval;
  command.takes_positional = true;
  return command;
}

}  // namespace omma::cli
