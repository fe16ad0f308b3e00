// omma plan: the board poses to shoot for a target working distance
// (docs/plan.md).
#include <gflags/gflags.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "cli/command.h"
#include "cli/flags.h"
#include "datasets-synthetic/capture_plan.h"
#include "datasets-synthetic/exposure_planner.h"
#include "datasets-synthetic/synthetic_config.h"
#include "model/board.h"
#include "model/file_io.h"
#include "model/unit_design.h"
#include "plan/calibration_planner.h"
#include "plan/capture_sheet.h"

DECLARE_string(design);
DECLARE_string(board);
DECLARE_double(predicted_centroid_sigma_px);

DEFINE_double(target_m, 10.0,
              "plan: the distance (m) whose predicted error the plan "
              "minimises (--objective).");
DEFINE_string(objective, "distance",
              "plan: what the plan minimises at --target_m: distance (the "
              "pooled n-view error of the laser experiment) or disparity "
              "(the adjacent pairs' disparity error over their discs, the "
              "worst pairs weighed most: for depth maps, omma reconstruct).");
DEFINE_double(disparity_power, 2.0,
              "plan: with --objective disparity, the sum of v^P over the "
              "pairs at both distances is minimised (v a pair's predicted "
              "disparity variance): 1 the pooled variance, larger P the "
              "worst pairs first.");
DEFINE_double(disparity_near_m, 1.0,
              "plan: with --objective disparity, also score the pairs' "
              "disparity at this distance (m; 0: at --target_m only).");
DEFINE_int32(max_exposures, 250, "plan: at most this many exposures.");
DEFINE_double(min_distance_m, 0.5,
              "plan: nearest board (m, rig origin to board centre).");
DEFINE_double(max_distance_m, 5.0, "plan: farthest board (m).");
DEFINE_double(max_tilt_deg, 45.0,
              "plan: largest board tilt (deg) against facing the rig; the "
              "candidates tilt by 2/3 of it about the board's x or y axis.");
DEFINE_double(corner_noise_px, 0.25,
              "plan: corner noise (px, 1 sigma per coordinate) the "
              "prediction assumes (the simulator's and calibrate's "
              "default).");
DEFINE_string(compare_config, "",
              "plan: a synthetic config (e.g. datasets-synthetic/configs/"
              "paper-default.json) whose pose sets, planned by the paper's "
              "procedure on the nominal unit, give the plan the prediction "
              "is compared with; empty: no comparison.");
DEFINE_string(sheet, "",
              "plan: the capture sheet (HTML); default: --out with .html "
              "for .json.");

OMMA_FLAG_RANGE(target_m, omma::NumberRange::AboveAtMost(0.0, 10000.0));
OMMA_FLAG_RANGE(disparity_power, omma::NumberRange::In(1.0, 8.0));
OMMA_FLAG_RANGE(disparity_near_m, omma::NumberRange::In(0.0, 10000.0));
OMMA_FLAG_RANGE(max_exposures, omma::NumberRange::In(1, 100000));
OMMA_FLAG_RANGE(min_distance_m, omma::NumberRange::AboveAtMost(0.0, 100.0));
OMMA_FLAG_RANGE(max_distance_m, omma::NumberRange::AboveAtMost(0.0, 100.0));
OMMA_FLAG_RANGE(max_tilt_deg, omma::NumberRange::In(0.0, 79.0));
OMMA_FLAG_RANGE(corner_noise_px, omma::NumberRange::AboveAtMost(0.0, 100.0));

namespace omma::cli {
namespace {

std::string SheetPath() {
  if (!FLAGS_sheet.empty()) return FLAGS_sheet;
  const std::string& out = FLAGS_out;
  if (out.size() > 5 && out.compare(out.size() - 5, 5, ".json") == 0) {
    return out.substr(0, out.size() - 5) + ".html";
  }
  return out + ".html";
}

std::string Distance(const std::optional<double>& m) {
  if (!m) return "> last";
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f m", *m);
  return text;
}

int RunPlan(const std::vector<std::string>&) {
  RequireFlag("design", FLAGS_design);
  RequireFlag("board", FLAGS_board);
  RequireFlag("out", FLAGS_out);
  std::vector<std::string> inputs = {FLAGS_design, FLAGS_board};
  if (!FLAGS_compare_config.empty()) inputs.push_back(FLAGS_compare_config);
  const std::string sheet = SheetPath();
  CheckOutputAgainstInputs(FLAGS_out, inputs);
  CheckOutputAgainstInputs(sheet, inputs);
  const UnitDesign design = ReadUnitDesign(FLAGS_design);
  const Board board = ReadBoard(FLAGS_board);
  PlannerOptions options;
  options.target_m = FLAGS_target_m;
  try {
    options.objective = ParsePlanObjective(FLAGS_objective);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--") + e.what());
  }
  options.disparity_power = FLAGS_disparity_power;
  options.disparity_near_m = FLAGS_disparity_near_m;
  options.max_exposures = FLAGS_max_exposures;
  options.min_distance_m = FLAGS_min_distance_m;
  options.max_distance_m = FLAGS_max_distance_m;
  options.max_tilt_deg = FLAGS_max_tilt_deg;
  options.noise_px = FLAGS_corner_noise_px;
  options.lens_model = LensModelFromFlag();
  options.spot.spot_sigma_px = FLAGS_predicted_centroid_sigma_px;
  options.threads = ThreadsFromFlag();
  std::vector<PlannedExposure> compare;
  std::string compare_label;
  if (!FLAGS_compare_config.empty()) {
    const SyntheticConfig config = ReadSyntheticConfig(FLAGS_compare_config);
    Progress("plan: the compared plan (" + FLAGS_compare_config + ")");
    compare = PlanExposures(PlanningUnit(design, options.lens_model), board,
                            BoardWarp{}, config.exposures,
                            DegToRad(config.observations.max_obliquity_deg))
                  .exposures;
    compare_label = config.name + " plan";
  }
  const PlannerResult result = PlanCalibration(
      design, board, options, FLAGS_compare_config.empty() ? nullptr : &compare,
      compare_label, Progress);
  WriteCapturePlan(FLAGS_out, result.plan);
  WriteFileAtomically(sheet, CaptureSheetHtml(result, design, board, options));
  std::printf("capture plan %s (sheet %s)\n", FLAGS_out.c_str(), sheet.c_str());
  std::printf("  exposures   %zu (%d covering), from %d candidates, %.1f s\n",
              result.plan.poses.size(), result.covering_exposures,
              result.candidates, result.seconds);
  std::printf("  predicted n-view RMS error over %zu eyes (%%)\n",
              result.planned.eyes.size());
  std::printf("  %-10s %-10s%s\n", "distance", "plan",
              result.compared ? result.compared->label.c_str() : "");
  for (size_t k = 0; k < result.planned.distances_m.size(); ++k) {
    std::printf("  %-10g %-10.3f", result.planned.distances_m[k],
                result.planned.rms_pct[k]);
    if (result.compared) std::printf("%.3f", result.compared->rms_pct[k]);
    std::printf("\n");
  }
  std::printf("  working distance at 1 %% / 5 %%: plan %s / %s",
              Distance(result.planned.rms_at_1pct_m).c_str(),
              Distance(result.planned.rms_at_5pct_m).c_str());
  if (result.compared) {
    std::printf(", %s %s / %s", result.compared->label.c_str(),
                Distance(result.compared->rms_at_1pct_m).c_str(),
                Distance(result.compared->rms_at_5pct_m).c_str());
  }
  std::printf("\n");
  const auto disparity = [](const PredictedDisparity& d) {
    std::printf("%.4f / %.4f / %.4f px", d.median_px, d.p90_px, d.max_px);
  };
  std::printf(
      "  predicted pair disparity at %g m (median / p90 / worst): plan ",
      result.planned_disparity.distance_m);
  disparity(result.planned_disparity);
  if (result.compared_disparity) {
    std::printf(", %s ", result.compared->label.c_str());
    disparity(*result.compared_disparity);
  }
  std::printf("\n");
  return 0;
}

}  // namespace

Command PlanCommand() {
  Command command;
  command.name = "plan";
  command.summary =
      "plan the board poses of a calibration for a target working distance";
  command.usage =
      "omma plan --design unit.json --board board.json --target_m D\n"
      "          --out plan.json [--sheet plan.html] [--max_exposures N]\n"
      "          [--min_distance_m A] [--max_distance_m B] [--max_tilt_deg T]\n"
      "          [--objective distance|disparity] [--disparity_power P]\n"
      "          [--disparity_near_m M] [--lens_model NAME]\n"
      "          [--compare_config CONFIG] [--corner_noise_px S]\n"
      "          [--predicted_centroid_sigma_px S] [--threads N]\n\n"
      "Chooses board poses (distance, tilts, the direction the board\n"
      "stands in) within the lab limits that minimise the predicted pooled\n"
      "n-view error of the laser experiment at distance D after a global\n"
      "calibration. The prediction is the global bundle adjustment's\n"
      "information matrix at the design's nominal unit (the simulator's\n"
      "visibility and corner noise, the shell prior of the design's\n"
      "tolerances), each corner the calibration's own residual for the\n"
      "lens model it will be calibrated in (--lens_model, as omma\n"
      "calibrate takes it; the nominal eyes in it without distortion);\n"
      "no solve, no truth. The search: a covering (every eye 6 views of\n"
      "20 corners), then rounds of the exposures with the largest\n"
      "first-order gain, re-solved after each round (docs/plan.md).\n"
      "--objective disparity minimises instead the adjacent pairs'\n"
      "predicted disparity error at D and at M (1 m) over their whole\n"
      "discs, the worst pairs first: a plan for depth maps (omma\n"
      "reconstruct); about 6 times slower.\n"
      "Writes plan.json (omma.capture_plan, docs/formats.md: the poses in\n"
      "the rig frame, in the order to shoot them, and the predicted error\n"
      "from 0.5 to 20 m) and the capture sheet (HTML: per pose its\n"
      "distance, angles and where the board goes).\n"
      "`omma simulate --config C --plan plan.json` simulates the plan.\n\n" +
      LensModelHelp();
  command.flags = {"design",
                   "board",
                   "target_m",
                   "out",
                   "sheet",
                   "max_exposures",
                   "min_distance_m",
                   "max_distance_m",
                   "max_tilt_deg",
                   "compare_config",
                   "corner_noise_px",
                   "predicted_centroid_sigma_px",
                   "objective",
                   "disparity_power",
                   "disparity_near_m",
                   "lens_model",
                   "threads"};
  command.run = RunPlan;
  return command;
}

}  // namespace omma::cli
