// omma calibrate: a calibration from a dataset's observations.
#include <gflags/gflags.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "calib/coverage.h"
#include "calib/global_ba.h"
#include "calib/strategy.h"
#include "calib/zhang_pairs.h"
#include "cli/command.h"
#include "cli/flags.h"
#include "image/raw_image.h"
#include "measure/far_field.h"
#include "model/calibration.h"
#include "model/dataset.h"
#include "model/file_io.h"
#include "model/lens_models.h"
#include "model/statistics.h"

namespace {
// The libraries' defaults are the flags' defaults (stated once, in
// calib/global_ba.h and calib/zhang_pairs.h).
const omma::GlobalConfig kGlobalConfig;
const omma::GlobalSolverOptions kGlobalOptions;
const omma::ZhangPairsOptions kZhangOptions;
}  // namespace

DEFINE_string(method, "global",
              "Calibration strategy, by its name in the registry "
              "(calib/strategy.h; omma calibrate --help lists them): global "
              "(one bundle adjustment over all eyes, anchored on the shell) "
              "or zhang-pairs (the paper's baseline: Zhang per eye, stereo "
              "per adjacent pair).");
DEFINE_string(fix_distortion, "",
              "Comma-separated distortion terms of --lens_model held at "
              "zero, both methods and the global method's Zhang start, as "
              "OpenCV's CALIB_FIX_K3 ... flags (e.g. k3,k4,k5,k6 for "
              "opencv12 on a narrow field, where the higher radial and "
              "rational terms are not determined; docs/calibration.md). "
              "zhang-pairs holds p1, p2 only together, s1..s4 likewise.");
DEFINE_string(variant, "",
              "global: \"\" (full), no-shell-prior (gauge fixed by the "
              "centre eye instead) or fixed-intrinsics (intrinsics held at "
              "per-eye Zhang values).");
DEFINE_bool(board_warp, kGlobalConfig.estimate_board_warp,
            "global: estimate the board's non-flatness (two sags).");
DEFINE_bool(estimate_shell_radius, kGlobalConfig.estimate_shell_radius,
            "global: estimate the shell radius with the rig.");
DEFINE_string(init_intrinsics,
              kGlobalConfig.init_intrinsics_from_zhang ? "zhang" : "nominal",
              "global: initial intrinsics, nominal (pinhole from the "
              "design) or zhang (per eye); the variant fixed-intrinsics "
              "always starts from, and keeps, Zhang's.");
DEFINE_bool(estimate_prior_scale, kGlobalConfig.estimate_prior_scale,
            "global: estimate the shell prior's true spread from its "
            "residuals (variance components) and reweight the prior, at "
            "most GlobalConfig::prior_scale_iterations re-solves; false "
            "trusts --position_sigma_mm and "
            "--axis_sigma_deg as stated.");
DEFINE_double(noise_sigma_px, kGlobalOptions.noise_sigma_px,
              "global: a priori corner noise (px, per coordinate); weighs "
              "corners against the prior and scales the robust loss.");
DEFINE_double(huber_sigmas, kGlobalOptions.huber_sigmas,
              "global: Huber loss scale in noise sigmas (0: plain least "
              "squares).");
DEFINE_double(outlier_sigmas, kGlobalOptions.outlier_sigmas,
              "global: after the first solve, corners with a residual beyond "
              "this many robust sigmas are rejected and the problem solved "
              "again.");
DEFINE_int32(max_iterations, kGlobalOptions.max_iterations,
             "global: solver iteration limit.");
DEFINE_double(function_tolerance, kGlobalOptions.function_tolerance,
              "global: stop when an iteration lowers the cost by less than "
              "this fraction (the first, coarse solve uses 1000 times "
              "more).");
DEFINE_bool(solver_progress, false,
            "global: print Ceres' per-iteration progress (cost, gradient, "
            "step, trust region radius, times) to stdout.");
DEFINE_string(trust_region, kGlobalOptions.dogleg ? "dogleg" : "lm",
              "global: trust-region strategy, dogleg (Powell) or lm "
              "(Levenberg-Marquardt).");
DEFINE_bool(covariance, kGlobalOptions.covariance,
            "global: standard deviations of every eye's parameters.");
DEFINE_int32(min_markers, kZhangOptions.min_markers_per_view,
             "An eye's view is used when it shows at least this many whole "
             "markers (the paper's rule).");
DEFINE_int32(min_common_corners, kZhangOptions.min_common_corners,
             "zhang-pairs: a pair's view is used when both eyes see at least "
             "this many common corners.");
DEFINE_bool(refine_pair_intrinsics, kZhangOptions.refine_pair_intrinsics,
            "zhang-pairs: let cv::stereoCalibrate refine both eyes' "
            "intrinsics (default: CALIB_FIX_INTRINSIC).");
DEFINE_bool(allow_missing, false,
            "Write the calibration even when eyes or pairs could not be "
            "calibrated (they are listed with the reason either way).");

DEFINE_string(far_field, "",
              "global: a raw image of a scene at infinity (a skyline "
              "kilometres away, or a textured target through a collimator) "
              "whose far-field tracks between adjacent eyes are solved "
              "beside the corners (docs/calibration.md, \"Far-field "
              "tracks\").");
DEFINE_string(far_field_start, "",
              "global: a calibration of this unit (omma.calibration) that "
              "predicts the far-field tracks, instead of a first solve on "
              "the corners (the result is the same up to the matches' "
              "start; it saves that solve).");
DEFINE_string(far_field_flat, "",
              "global: the unit's flat field for --far_field (a uniformly "
              "lit white target), so the vignetting is divided out.");

OMMA_FLAG_RANGE(position_sigma_mm, omma::NumberRange::AboveAtMost(0.0, 100.0));
OMMA_FLAG_RANGE(axis_sigma_deg, omma::NumberRange::AboveAtMost(0.0, 90.0));
OMMA_FLAG_RANGE(noise_sigma_px, omma::NumberRange::AboveAtMost(0.0, 100.0));
OMMA_FLAG_RANGE(huber_sigmas, omma::NumberRange::In(0.0, 1000.0));
OMMA_FLAG_RANGE(outlier_sigmas, omma::NumberRange::AboveAtMost(0.0, 1e6));
OMMA_FLAG_RANGE(max_iterations, omma::NumberRange::In(1, 100000));
// The first, coarse solve uses 1000 times the tolerance, which must stay
// below 1.
OMMA_FLAG_RANGE(function_tolerance, omma::NumberRange::In(1e-16, 1e-4));
OMMA_FLAG_RANGE(min_markers, omma::NumberRange::In(1, 100000));
OMMA_FLAG_RANGE(min_common_corners, omma::NumberRange::In(4, 1000000));

namespace omma::cli {
namespace {

std::string Quantiles(std::vector<double> values, double scale) {
  if (values.empty()) return "n/a";
  const double largest = *std::max_element(values.begin(), values.end());
  char text[96];
  std::snprintf(text, sizeof(text), "median %.4g, max %.4g",
                scale * UpperMedian(std::move(values)), scale * largest);
  return text;
}

// Lists what cannot be calibrated, found before solving.
void ReportGaps(const CalibrationCoverage& coverage) {
  for (const std::vector<CoverageGap>* gaps :
       {&coverage.eyes, &coverage.pairs}) {
    for (const CoverageGap& gap : *gaps) {
      std::fprintf(stderr, "  %s: %s\n", gap.Name().c_str(),
                   gap.reason.c_str());
    }
  }
}

// Lists what could not be calibrated and was not reported before the
// solve; returns how many could not be calibrated in all.
int ReportMissing(const Calibration& calibration,
                  const CalibrationCoverage& predicted) {
  const auto was_predicted = [&](int first, int second) {
    for (const std::vector<CoverageGap>* gaps :
         {&predicted.eyes, &predicted.pairs}) {
      for (const CoverageGap& gap : *gaps) {
        if (gap.first == first && gap.second == second) return true;
      }
    }
    return false;
  };
  int missing = 0;
  for (const EyeCalibration& e : calibration.eyes) {
    if (e.calibrated) continue;
    ++missing;
    if (was_predicted(e.id, 0)) continue;
    std::fprintf(stderr, "  eye %d (ring %d): %s\n", e.id,
                 calibration.unit.eye(e.id).ring, e.failure.c_str());
  }
  for (const PairCalibration& p : calibration.pairs) {
    if (p.calibrated) continue;
    ++missing;
    if (was_predicted(p.first, p.second)) continue;
    std::fprintf(stderr, "  pair %d-%d: %s\n", p.first, p.second,
                 p.failure.c_str());
  }
  return missing;
}

// The shell prior's spread: the design's manufacturing tolerances, unless
// a flag sets it (or the dataset has no design).
void ShellPriorFromDesignOrFlags(const Dataset& dataset, GlobalConfig* config) {
  config->position_sigma_mm = FLAGS_position_sigma_mm;
  config->axis_sigma_deg = FLAGS_axis_sigma_deg;
  if (!dataset.design) return;
  const ShellTolerances& tolerances = dataset.design->tolerances;
  if (gflags::GetCommandLineFlagInfoOrDie("position_sigma_mm").is_default) {
    config->position_sigma_mm = tolerances.position_sigma_mm;
  }
  if (gflags::GetCommandLineFlagInfoOrDie("axis_sigma_deg").is_default) {
    config->axis_sigma_deg = tolerances.axis_sigma_deg;
  }
}

// Fails before the solve when the dataset cannot determine what the run
// must write; lists every gap either way.
void CheckCoverage(const CalibrationCoverage& coverage) {
  if (!coverage.fatal.empty()) throw std::runtime_error(coverage.fatal);
  ReportGaps(coverage);
  if (coverage.GapCount() > 0 && !FLAGS_allow_missing) {
    throw std::runtime_error(
        std::to_string(coverage.GapCount()) +
        " eyes or pairs cannot be calibrated (listed above, found before "
        "solving); --allow-missing calibrates the others");
  }
}

// --fix_distortion's terms of --lens_model; `through_opencv`: also held by
// OpenCV's flags (zhang-pairs, or the global method's Zhang start).
std::vector<std::string> FixedDistortionFromFlag(bool through_opencv) {
  const std::vector<std::string> names = SplitCommas(FLAGS_fix_distortion);
  try {
    const LensModelId model = LensModelFromFlag();
    if (through_opencv) {
      CheckOpenCvCanHold(model, names);
    } else {
      model.DistortionIndices(names);
    }
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--fix_distortion: ") + e.what());
  }
  return names;
}

ZhangPairsOptions ZhangOptionsFromFlags() {
  ZhangPairsOptions options;
  options.lens_model = LensModelFromFlag();
  options.fixed_distortion = FixedDistortionFromFlag(/*through_opencv=*/true);
  options.min_markers_per_view = FLAGS_min_markers;
  options.min_common_corners = FLAGS_min_common_corners;
  options.refine_pair_intrinsics = FLAGS_refine_pair_intrinsics;
  options.threads = ThreadsFromFlag();
  return options;
}

GlobalConfig GlobalConfigFromFlags() {
  GlobalConfig config;
  config.lens_model = LensModelFromFlag();
  if (FLAGS_variant == "no-shell-prior") {
    config.shell_prior = false;
  } else if (FLAGS_variant == "fixed-intrinsics") {
    config.fix_intrinsics = true;
  } else if (!FLAGS_variant.empty()) {
    throw std::invalid_argument(
        "--variant: expected no-shell-prior or fixed-intrinsics, got \"" +
        FLAGS_variant + "\"");
  }
  if (FLAGS_init_intrinsics != "zhang" && FLAGS_init_intrinsics != "nominal") {
    throw std::invalid_argument("--init_intrinsics: expected zhang or nominal");
  }
  config.init_intrinsics_from_zhang =
      FLAGS_init_intrinsics == "zhang" || config.fix_intrinsics;
  config.fixed_distortion =
      FixedDistortionFromFlag(config.init_intrinsics_from_zhang);
  if (!config.init_intrinsics_from_zhang &&
      !gflags::GetCommandLineFlagInfoOrDie("min_markers").is_default) {
    throw std::invalid_argument(
        "--min_markers applies to global only with --init_intrinsics zhang "
        "or --variant fixed-intrinsics (it selects Zhang's views)");
  }
  if (config.fix_intrinsics &&
      !gflags::GetCommandLineFlagInfoOrDie("init_intrinsics").is_default &&
      FLAGS_init_intrinsics != "zhang") {
    throw std::invalid_argument(
        "--variant fixed-intrinsics holds Zhang's intrinsics: "
        "--init_intrinsics "
        "nominal does not apply");
  }
  if (!config.shell_prior &&
      (FLAGS_estimate_shell_radius ||
       !gflags::GetCommandLineFlagInfoOrDie("position_sigma_mm").is_default ||
       !gflags::GetCommandLineFlagInfoOrDie("axis_sigma_deg").is_default)) {
    throw std::invalid_argument(
        "--variant no-shell-prior has no shell prior: --estimate_shell_radius, "
        "--position_sigma_mm and --axis_sigma_deg do not apply");
  }
  config.estimate_board_warp = FLAGS_board_warp;
  config.estimate_shell_radius = FLAGS_estimate_shell_radius;
  config.position_sigma_mm = FLAGS_position_sigma_mm;
  config.axis_sigma_deg = FLAGS_axis_sigma_deg;
  config.estimate_prior_scale = FLAGS_estimate_prior_scale;
  config.min_markers_per_view = FLAGS_min_markers;
  return config;
}

GlobalSolverOptions GlobalOptionsFromFlags() {
  GlobalSolverOptions options;
  options.noise_sigma_px = FLAGS_noise_sigma_px;
  options.huber_sigmas = FLAGS_huber_sigmas;
  options.outlier_sigmas = FLAGS_outlier_sigmas;
  options.max_iterations = FLAGS_max_iterations;
  if (FLAGS_trust_region != "dogleg" && FLAGS_trust_region != "lm") {
    throw std::invalid_argument("--trust_region: expected dogleg or lm");
  }
  options.dogleg = FLAGS_trust_region == "dogleg";
  options.covariance = FLAGS_covariance;
  options.verbose = FLAGS_solver_progress;
  options.function_tolerance = FLAGS_function_tolerance;
  options.threads = ThreadsFromFlag();
  return options;
}

// The global strategy's options from the flags, the shell prior's spread
// from the dataset's design unless a flag sets it.
GlobalOptions GlobalFromFlags(const Dataset& dataset) {
  GlobalOptions options;
  options.problem = GlobalConfigFromFlags();
  if (options.problem.shell_prior) {
    ShellPriorFromDesignOrFlags(dataset, &options.problem);
  }
  options.solve = GlobalOptionsFromFlags();
  return options;
}

// The strategy --method names.
const Strategy& StrategyFromFlag() {
  try {
    return FindStrategy(FLAGS_method);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--method: ") + e.what());
  }
}

// The options record of `strategy` from the flags: the built-in
// strategies' own flags (their modes of this command), another registered
// strategy's defaults in --lens_model. Read back through the strategy, as
// every record is.
std::unique_ptr<StrategyOptions> OptionsFromFlags(const Strategy& strategy,
                                                  const Dataset& dataset) {
  nlohmann::json record;
  if (strategy.name() == "global") {
    record = GlobalOptionsToJson(GlobalFromFlags(dataset));
  } else if (strategy.name() == "zhang-pairs") {
    record = ZhangPairsOptionsToJson(ZhangOptionsFromFlags());
  } else {
    return strategy.DefaultOptions(LensModelFromFlag());
  }
  return strategy.OptionsFromJson(JsonNode::Root(record, "the command line"));
}

// The global solve with far-field tracks: a solve on the corners (or the
// --far_field_start calibration) predicts the tracks (measure/far_field.h),
// then the solve with them. The images are read and checked first, so that
// a bad one fails before any solve.
Calibration CalibrateWithFarField(const Strategy& strategy,
                                  const Dataset& dataset,
                                  const StrategyOptions& options,
                                  StrategyRun run) {
  const cv::Mat raw = ReadRawImage(FLAGS_far_field);
  const cv::Mat flat = FLAGS_far_field_flat.empty()
                           ? cv::Mat()
                           : ReadRawImage(FLAGS_far_field_flat);
  const SensorConfig& sensor = dataset.manifest.sensor;
  CheckRawImage(raw, sensor.width_px, sensor.height_px, FLAGS_far_field,
                "the dataset's sensor");
  if (!flat.empty()) {
    CheckRawImage(flat, sensor.width_px, sensor.height_px, FLAGS_far_field_flat,
                  "the dataset's sensor");
  }
  if (flat.empty()) {
    Progress(
        "no --far_field_flat: the vignetting is not divided out (less "
        "accurate)");
  }
  const Calibration first = [&] {
    if (!FLAGS_far_field_start.empty()) {
      Progress("far field: " + FLAGS_far_field_start + " predicts the tracks");
      Calibration start = ReadCalibration(FLAGS_far_field_start);
      if (start.unit.EyeCount() != dataset.manifest.shell.EyeCount()) {
        throw FormatError(FLAGS_far_field_start + ": a calibration of " +
                          std::to_string(start.unit.EyeCount()) +
                          " eyes, expected the dataset's " +
                          std::to_string(dataset.manifest.shell.EyeCount()));
      }
      return start;
    }
    Progress("far field: a first solve on the corners predicts the tracks");
    nlohmann::json first = options.ToJson();
    first["solve"]["covariance"] = false;
    return strategy.Calibrate(
        dataset,
        *strategy.OptionsFromJson(JsonNode::Root(first, "the first solve")),
        run);
  }();
  FarFieldOptions matching;
  matching.threads = run.threads;
  FarFieldStats stats;
  Progress("far field: matching adjacent eyes in " + FLAGS_far_field);
  const std::vector<FarFieldTrack> tracks =
      MatchFarField(first, raw, FLAGS_far_field, flat, FLAGS_far_field_flat,
                    matching, &stats);
  char line[200];
  std::snprintf(line, sizeof(line),
                "far field: %d tracks, %d views of %d candidates (median "
                "sigma %.3f px) in %.1f s",
                stats.tracks, stats.matched + stats.tracks, stats.candidates,
                stats.median_sigma_px, stats.seconds);
  Progress(line);
  if (tracks.empty()) {
    throw std::runtime_error(
        FLAGS_far_field +
        ": no far-field track between adjacent eyes (expected a textured "
        "scene at infinity filling the discs)");
  }
  run.far_field = tracks;
  run.far_field_source = FarFieldSource{FLAGS_far_field, FLAGS_far_field_flat,
                                        FLAGS_far_field_start, matching, stats};
  return strategy.Calibrate(dataset, options, run);
}

// Pair extrinsics (zhang-pairs): where the chained rig starts and which
// eyes it does not reach.
std::string RigLine(const Calibration& calibration) {
  if (calibration.extrinsics != ExtrinsicsKind::kPairs) return "";
  std::string line =
      "  rig                  " + calibration.rig_frame.description + "\n";
  const size_t unreached = calibration.rig_frame.eyes_without_pose.size();
  if (unreached > 0) {
    line += "                       " + std::to_string(unreached) +
            " eyes not reached keep their nominal pose "
            "(rig_frame.eyes_without_pose)\n";
  }
  return line;
}

int RunCalibrate(const std::vector<std::string>&) {
  RequireFlag("dataset", FLAGS_dataset);
  RequireFlag("out", FLAGS_out);
  const auto start = std::chrono::steady_clock::now();
  Progress("reading " + FLAGS_dataset);
  const Dataset dataset = ReadDataset(FLAGS_dataset);
  // Everything that can fail without solving fails now.
  std::vector<std::string> inputs = dataset.InputFiles();
  for (const std::string& file :
       {FLAGS_far_field, FLAGS_far_field_flat, FLAGS_far_field_start}) {
    if (!file.empty()) inputs.push_back(file);
  }
  CheckOutputAgainstInputs(FLAGS_out, inputs);
  if (FLAGS_far_field.empty()) {
    if (!FLAGS_far_field_flat.empty()) {
      throw std::invalid_argument("--far_field_flat needs --far_field");
    }
    if (!FLAGS_far_field_start.empty()) {
      throw std::invalid_argument("--far_field_start needs --far_field");
    }
  }
  CheckOutputFile(FLAGS_out, OmmaFileKind("omma.calibration"));
  const Strategy& strategy = StrategyFromFlag();
  const std::unique_ptr<StrategyOptions> options =
      OptionsFromFlags(strategy, dataset);
  if (!FLAGS_far_field.empty() && !strategy.CanUseFarField()) {
    throw std::invalid_argument("--far_field: the " + strategy.name() +
                                " strategy does not solve far-field tracks");
  }
  const CalibrationCoverage coverage = strategy.Coverage(dataset, *options);
  CheckCoverage(coverage);
  StrategyRun run;
  run.threads = ThreadsFromFlag();
  run.progress = Progress;
  run.verbose = FLAGS_solver_progress;
  const Calibration calibration =
      FLAGS_far_field.empty()
          ? strategy.Calibrate(dataset, *options, run)
          : CalibrateWithFarField(strategy, dataset, *options, run);

  const int missing = ReportMissing(calibration, coverage);
  if (missing > coverage.GapCount() && !FLAGS_allow_missing) {
    throw std::runtime_error(
        std::to_string(missing) +
        " eyes or pairs could not be calibrated (listed above); "
        "--allow-missing writes the calibration anyway");
  }
  WriteCalibration(FLAGS_out, calibration);

  std::vector<double> rotation, translation;
  for (const LoopClosure& loop : TriangleLoopClosures(calibration)) {
    rotation.push_back(loop.rotation_rad);
    translation.push_back(loop.translation_mm);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  std::printf(
      "calibration %s (method %s)\n"
      "  eyes calibrated      %d / %d\n"
      "  pairs calibrated     %d / %zu\n"
      "  reprojection RMS     %.4f px (per coordinate)\n"
      "  loop closure         rotation %s deg; translation %s mm "
      "(%zu triangles)\n"
      "%s"
      "  time                 %.1f s\n",
      FLAGS_out.c_str(), calibration.method.c_str(),
      calibration.CalibratedEyeCount(), calibration.unit.EyeCount(),
      calibration.CalibratedPairCount(), calibration.pairs.size(),
      calibration.ReprojectionRms(), Quantiles(rotation, 180.0 / M_PI).c_str(),
      Quantiles(translation, 1.0).c_str(), rotation.size(),
      RigLine(calibration).c_str(), seconds);
  return 0;
}

std::string SelectedMethod(const std::vector<std::string>&) {
  return gflags::GetCommandLineFlagInfoOrDie("method").is_default
             ? ""
             : FLAGS_method;
}

}  // namespace

Command CalibrateCommand() {
  Command command;
  command.name = "calibrate";
  command.summary = "calibrate every eye and adjacent pair from a dataset";
  const std::string common =
      "Reads DIR/manifest.json, board.json and observations.csv and writes\n"
      "one calibration (format omma.calibration, docs/formats.md): per-eye\n"
      "intrinsics and eye_from_rig with statistics, per-pair extrinsics\n"
      "with statistics, and solver information.\n" +
      LensModelHelp();
  const std::string global =
      "global (default): one sparse Ceres problem over all intrinsics,\n"
      "every eye_from_rig and every exposure's rig_from_board, robust\n"
      "loss and an outlier pass, the board's warp, and a prior tying each\n"
      "eye to its nominal place on the shell (which fixes the gauge);\n"
      "pair extrinsics are derived from the rig, so loops close.\n"
      "--far_field sky.png (with --far_field_flat flat.png) adds one\n"
      "photograph of a scene at infinity: a first solve (or the calibration\n"
      "--far_field_start names) predicts where adjacent eyes see each\n"
      "direction, the matches are refined, and\n"
      "their directions are solved beside the corners, which pins the\n"
      "pairs' disparity at long range (docs/calibration.md).\n";
  const std::string zhang =
      "zhang-pairs: cv::calibrateCamera per eye (opencv5: k1 k2 p1 p2 k3 as\n"
      "the paper; a richer model's terms by their flags; cv::fisheye for a\n"
      "fisheye model) on the\n"
      "exposures where it sees >= --min_markers whole markers, then\n"
      "cv::stereoCalibrate per adjacent pair on exposures with >=\n"
      "--min_common_corners common corners; the rig chains pairs outward\n"
      "from the centre eye (or the calibrated eye nearest it, named in the\n"
      "summary) along a maximum spanning tree, and the loop closure of\n"
      "every triangle of adjacent eyes is reported.\n";
  const std::string missing =
      "Eyes or pairs the data cannot determine are listed with the reason\n"
      "before any solve, and the run fails unless --allow_missing is given\n"
      "(nothing at all determined fails either way).";
  std::string strategies = "--method, the registered strategies:\n";
  for (const Strategy* s : Strategies()) {
    char line[200];
    std::snprintf(line, sizeof(line), "  %-12s %s\n", s->name().c_str(),
                  s->summary().c_str());
    strategies += line;
  }
  command.usage =
      "omma calibrate --dataset DIR --out calib.json [--method "
      "global|zhang-pairs]\n"
      "               [--lens_model opencv5]\n\n" +
      common + strategies + global + zhang + missing;
  command.flags = {
      "dataset",        "out",         "method",        "lens_model",
      "fix_distortion", "min_markers", "allow_missing", "threads"};
  command.modes = {
      {"global",
       "--method global",
       "omma calibrate --dataset DIR --out calib.json [--method global]\n\n" +
           common + global + missing,
       {"variant", "board_warp", "estimate_shell_radius", "init_intrinsics",
        "position_sigma_mm", "axis_sigma_deg", "estimate_prior_scale",
        "noise_sigma_px", "huber_sigmas", "outlier_sigmas", "max_iterations",
        "function_tolerance", "solver_progress", "trust_region", "covariance",
        "far_field", "far_field_flat", "far_field_start"}},
      {"zhang-pairs",
       "--method zhang-pairs",
       "omma calibrate --dataset DIR --out calib.json --method zhang-pairs"
       "\n\n" +
           common + zhang + missing,
       {"min_common_corners", "refine_pair_intrinsics"}}};
  command.selected_mode = SelectedMethod;
  command.default_mode = "global";
  command.mode_key = "--method";
  command.run = RunCalibrate;
  return command;
}

}  // namespace omma::cli
