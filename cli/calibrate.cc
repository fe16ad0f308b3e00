// omma calibrate: a calibration from a dataset's observations.
#include <gflags/gflags.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "calib/global_ba.h"
#include "calib/zhang_pairs.h"
#include "cli/command.h"
#include "cli/flags.h"
#include "model/calibration.h"
#include "model/dataset.h"
#include "model/parallel.h"

DEFINE_string(method, "global",
              "Calibration strategy: global (one bundle adjustment over all "
              "eyes, anchored on the shell) or zhang-pairs (the paper's "
              "baseline: Zhang per eye, stereo per adjacent pair).");
DEFINE_string(variant, "",
              "global: \"\" (full), no-shell-prior (gauge fixed by the "
              "centre eye instead) or fixed-intrinsics (intrinsics held at "
              "per-eye Zhang values).");
DEFINE_bool(board_warp, true,
            "global: estimate the board's non-flatness (two sags).");
DEFINE_bool(estimate_shell_radius, false,
            "global: estimate the shell radius with the rig.");
DEFINE_string(init_intrinsics, "nominal",
              "global: initial intrinsics, nominal (pinhole from the "
              "design) or zhang (per eye); the variant fixed-intrinsics "
              "always starts from, and keeps, Zhang's.");
DEFINE_double(position_sigma_mm, 0.2,
              "global: manufacturing spread of eye positions (shell prior).");
DEFINE_double(axis_sigma_deg, 0.3,
              "global: manufacturing spread of eye axes (shell prior).");
DEFINE_bool(estimate_prior_scale, true,
            "global: estimate the shell prior's true spread from its "
            "residuals (variance components) and reweight the prior, at "
            "most 4 re-solves; false trusts --position_sigma_mm and "
            "--axis_sigma_deg as stated.");
DEFINE_double(noise_sigma_px, 0.25,
              "global: a priori corner noise (px, per coordinate); weighs "
              "corners against the prior and scales the robust loss.");
DEFINE_double(huber_sigmas, 3.0,
              "global: Huber loss scale in noise sigmas (0: plain least "
              "squares).");
DEFINE_double(outlier_sigmas, 5.0,
              "global: after the first solve, corners with a residual beyond "
              "this many robust sigmas are rejected and the problem solved "
              "again.");
DEFINE_int32(max_iterations, 100, "global: solver iteration limit.");
DEFINE_double(function_tolerance, 1e-7,
              "global: stop when an iteration lowers the cost by less than "
              "this fraction (the first, coarse solve uses 1000 times "
              "more).");
DEFINE_bool(solver_progress, false,
            "global: print Ceres' per-iteration progress (cost, gradient, "
            "step, trust region radius, times) to stdout.");
DEFINE_string(trust_region, "dogleg",
              "global: trust-region strategy, dogleg (Powell) or lm "
              "(Levenberg-Marquardt).");
DEFINE_bool(covariance, true,
            "global: standard deviations of every eye's parameters.");
DEFINE_int32(min_markers, 50,
             "An eye's view is used when it shows at least this many whole "
             "markers (the paper's rule).");
DEFINE_int32(min_common_corners, 20,
             "zhang-pairs: a pair's view is used when both eyes see at least "
             "this many common corners.");
DEFINE_bool(refine_pair_intrinsics, false,
            "zhang-pairs: let cv::stereoCalibrate refine both eyes' "
            "intrinsics (default: CALIB_FIX_INTRINSIC).");
DEFINE_bool(allow_missing, false,
            "Write the calibration even when eyes or pairs could not be "
            "calibrated (they are listed with the reason either way).");

namespace omma::cli {
namespace {

std::string Quantiles(std::vector<double> values, double scale) {
  if (values.empty()) return "n/a";
  std::sort(values.begin(), values.end());
  char text[96];
  std::snprintf(text, sizeof(text), "median %.4g, max %.4g",
                scale * values[values.size() / 2], scale * values.back());
  return text;
}

// Lists what could not be calibrated; returns how many.
int ReportMissing(const Calibration& calibration) {
  int missing = 0;
  for (const EyeCalibration& e : calibration.eyes) {
    if (e.calibrated) continue;
    std::fprintf(stderr, "  eye %d (ring %d): %s\n", e.id,
                 calibration.unit.eye(e.id).ring, e.failure.c_str());
    ++missing;
  }
  for (const PairCalibration& p : calibration.pairs) {
    if (p.calibrated) continue;
    std::fprintf(stderr, "  pair %d-%d: %s\n", p.first, p.second,
                 p.failure.c_str());
    ++missing;
  }
  return missing;
}

int RunCalibrate(const std::vector<std::string>&) {
  RequireFlag("dataset", FLAGS_dataset);
  RequireFlag("out", FLAGS_out);
  const auto start = std::chrono::steady_clock::now();
  Progress("reading " + FLAGS_dataset);
  const Dataset dataset = ReadDataset(FLAGS_dataset);
  const int threads = FLAGS_threads > 0 ? FLAGS_threads : HardwareThreads();
  Calibration calibration;
  if (FLAGS_method == "zhang-pairs") {
    ZhangPairsOptions options;
    options.min_markers_per_view = FLAGS_min_markers;
    options.min_common_corners = FLAGS_min_common_corners;
    options.refine_pair_intrinsics = FLAGS_refine_pair_intrinsics;
    options.threads = threads;
    calibration = CalibrateZhangPairs(dataset, options, Progress);
  } else if (FLAGS_method == "global") {
    GlobalConfig config;
    if (FLAGS_variant == "no-shell-prior") {
      config.shell_prior = false;
    } else if (FLAGS_variant == "fixed-intrinsics") {
      config.fix_intrinsics = true;
    } else if (!FLAGS_variant.empty()) {
      throw std::invalid_argument(
          "--variant: expected no-shell-prior or fixed-intrinsics, got \"" +
          FLAGS_variant + "\"");
    }
    if (FLAGS_init_intrinsics != "zhang" &&
        FLAGS_init_intrinsics != "nominal") {
      throw std::invalid_argument(
          "--init_intrinsics: expected zhang or nominal");
    }
    config.init_intrinsics_from_zhang =
        FLAGS_init_intrinsics == "zhang" || config.fix_intrinsics;
    config.estimate_board_warp = FLAGS_board_warp;
    config.estimate_shell_radius = FLAGS_estimate_shell_radius;
    config.position_sigma_mm = FLAGS_position_sigma_mm;
    config.axis_sigma_deg = FLAGS_axis_sigma_deg;
    config.estimate_prior_scale = FLAGS_estimate_prior_scale;
    config.min_markers_per_view = FLAGS_min_markers;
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
    options.threads = threads;
    calibration = CalibrateGlobal(dataset, config, options, Progress);
  } else {
    throw std::invalid_argument(
        "--method: expected global or zhang-pairs, got \"" + FLAGS_method +
        "\"");
  }

  const int missing = ReportMissing(calibration);
  if (missing > 0 && !FLAGS_allow_missing) {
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
      "  time                 %.1f s\n",
      FLAGS_out.c_str(), calibration.method.c_str(),
      calibration.CalibratedEyeCount(), calibration.unit.EyeCount(),
      calibration.CalibratedPairCount(), calibration.pairs.size(),
      calibration.ReprojectionRms(), Quantiles(rotation, 180.0 / M_PI).c_str(),
      Quantiles(translation, 1.0).c_str(), rotation.size(), seconds);
  return 0;
}

}  // namespace

Command CalibrateCommand() {
  Command command;
  command.name = "calibrate";
  command.summary = "calibrate every eye and adjacent pair from a dataset";
  command.usage =
      "omma calibrate --dataset DIR --out calib.json [--method "
      "global|zhang-pairs]\n"
      "\n"
      "Reads DIR/manifest.json, board.json and observations.csv and writes\n"
      "one calibration (format omma.calibration, docs/formats.md): per-eye\n"
      "intrinsics and eye_from_rig with statistics, per-pair extrinsics\n"
      "with statistics, and solver information.\n"
      "global (default): one sparse Ceres problem over all intrinsics,\n"
      "every eye_from_rig and every exposure's rig_from_board, robust\n"
      "loss and an outlier pass, the board's warp, and a prior tying each\n"
      "eye to its nominal place on the shell (which fixes the gauge);\n"
      "pair extrinsics are derived from the rig, so loops close.\n"
      "zhang-pairs: cv::calibrateCamera per eye (k1 k2 p1 p2 k3) on the\n"
      "exposures where it sees >= --min_markers whole markers, then\n"
      "cv::stereoCalibrate per adjacent pair on exposures with >=\n"
      "--min_common_corners common corners; the rig chains pairs outward\n"
      "from the centre eye along a maximum spanning tree, and the loop\n"
      "closure of every triangle of adjacent eyes is reported.\n"
      "Eyes or pairs that cannot be calibrated are listed with the reason\n"
      "and the run fails unless --allow_missing is given.";
  command.flags = {"dataset",
                   "out",
                   "method",
                   "min_markers",
                   "min_common_corners",
                   "refine_pair_intrinsics",
                   "variant",
                   "board_warp",
                   "estimate_shell_radius",
                   "init_intrinsics",
                   "position_sigma_mm",
                   "axis_sigma_deg",
                   "estimate_prior_scale",
                   "noise_sigma_px",
                   "huber_sigmas",
                   "outlier_sigmas",
                   "max_iterations",
                   "function_tolerance",
                   "solver_progress",
                   "trust_region",
                   "covariance",
                   "allow_missing",
                   "threads"};
  command.run = RunCalibrate;
  return command;
}

}  // namespace omma::cli
