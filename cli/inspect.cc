// omma inspect: judge a calibration without truth (docs/inspect.md).
#include <gflags/gflags.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <thread>

#include "cli/command.h"
#include "cli/flags.h"
#include "inspect/inspection.h"
#include "inspect/inspection_page.h"
#include "model/calibration.h"
#include "model/dataset.h"
#include "model/file_io.h"

DEFINE_bool(cross_validation, true,
            "inspect: calibrate the even and the odd exposures separately "
            "(same method) and compare every pair's disparity at 3 and 10 m "
            "against the difference the covariances predict.");
DEFINE_double(predicted_centroid_sigma_px, 0.003,
              "inspect, plan: centroid sigma (px) of the measured spot in the "
              "predicted 3D error (0.003: the spot detector's estimate on "
              "the simulator's laser-spot images; set a real spot's).");
DEFINE_int32(min_exposures, 6,
             "inspect: an eye with fewer exposures of >= 20 corners gets "
             "the verdict few-exposures.");
DEFINE_double(min_coverage, 0.75,
              "inspect: an eye whose disc is covered below this fraction "
              "(area within 10 % of the radius of a used corner) gets "
              "poor-coverage.");

namespace omma::cli {
namespace {

int RunInspect(const std::vector<std::string>&) {
  RequireFlag("dataset", FLAGS_dataset);
  RequireFlag("calib", FLAGS_calib);
  RequireFlag("out", FLAGS_out);
  const Dataset dataset = ReadDataset(FLAGS_dataset);
  std::vector<std::string> inputs = dataset.InputFiles();
  inputs.push_back(FLAGS_calib);
  AtomicDirectory out(FLAGS_out, "inspection", FLAGS_force, inputs);
  const Calibration calibration = ReadCalibration(FLAGS_calib);
  InspectionOptions options;
  options.cross_validation = FLAGS_cross_validation;
  options.spot_sigma_px = FLAGS_predicted_centroid_sigma_px;
  options.min_exposures = FLAGS_min_exposures;
  options.min_coverage = FLAGS_min_coverage;
  options.threads =
      FLAGS_threads > 0
          ? FLAGS_threads
          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const Inspection inspection =
      InspectCalibration(dataset, calibration, options, Progress);
  Progress("inspect: writing the report");
  WriteInspectionReport(out, inspection, calibration, options, FLAGS_calib);
  out.Commit();
  std::printf("inspection of %s (%s) on %s\n  eyes ok   %d / %zu\n",
              FLAGS_calib.c_str(), calibration.method.c_str(),
              FLAGS_dataset.c_str(), inspection.OkCount(),
              inspection.eyes.size());
  for (const EyeInspection& e : inspection.eyes) {
    if (e.verdict == "ok") continue;
    std::string reasons;
    for (const std::string& r : e.reasons) reasons += " " + r;
    std::printf("  eye %-4d%s\n", e.eye, reasons.c_str());
  }
  if (inspection.shell_prior.available) {
    std::printf(
        "  shell prior: position spread %.3f mm estimated (stated %.3f), "
        "axis %.3f deg (stated %.3f)\n",
        inspection.shell_prior.estimated_position_sigma_mm,
        inspection.shell_prior.stated_position_sigma_mm,
        inspection.shell_prior.estimated_axis_sigma_deg,
        inspection.shell_prior.stated_axis_sigma_deg);
  }
  const CrossValidation& cv = inspection.cross_validation;
  for (size_t k = 0; k < cv.z_rms.size(); ++k) {
    std::printf(
        "  cross-validation at %.0f m: measured / predicted RMS %.2f, "
        "median difference %.4f px\n",
        cv.distances_mm[k] / 1000.0, cv.z_rms[k], cv.median_difference_px[k]);
  }
  const auto distance = [](const std::optional<double>& d) {
    if (!d) return std::string("beyond the studied range");
    char text[32];
    std::snprintf(text, sizeof(text), "%.1f m", *d);
    return std::string(text);
  };
  for (const PooledErrorCurve& p : inspection.pooled_error) {
    std::printf(
        "  predicted %s error (median over eyes) reaches 1 %% at %s, "
        "5 %% at %s\n",
        p.method.c_str(), distance(p.distance_at_1pct_m).c_str(),
        distance(p.distance_at_5pct_m).c_str());
  }
  std::printf(
      "  time      %.1f s (cross-validation halves %.1f + %.1f s)\n"
      "written %s/index.html, inspect.json, figures/\n",
      inspection.seconds, cv.half_seconds[0], cv.half_seconds[1],
      FLAGS_out.c_str());
  return 0;
}

}  // namespace

Command InspectCommand() {
  Command command;
  command.name = "inspect";
  command.summary =
      "judge a calibration without truth: verdicts per eye, "
      "an HTML report";
  command.usage =
      "omma inspect --dataset DIR --calib calib.json --out REPORT\n"
      "\n"
      "Reads the dataset's observations and the calibration (never a\n"
      "truth) and writes REPORT/index.html (a self-contained page, its\n"
      "figures in REPORT/figures/) and REPORT/inspect.json (format\n"
      "omma.inspection, docs/formats.md). Per eye: the corners and\n"
      "exposures used, the residual RMS, the outliers by exposure and\n"
      "corner, the coverage of its disc, the predicted 1-sigma errors of\n"
      "fx, the principal point and the pose, the projection uncertainty at\n"
      "2 m, 10 m and infinity, the predicted distance error from 0.5 to\n"
      "20 m (n-view and averaged binocular) and where it reaches 1 % and\n"
      "5 %; a verdict (ok, few-exposures, poor-coverage, high-residual,\n"
      "cross-validation) and capture advice. Over the unit: the shell\n"
      "prior's spread estimated from the data against the stated one, and\n"
      "a cross-validation of two half calibrations. docs/inspect.md\n"
      "describes every figure and threshold.";
  command.flags = {"dataset",
                   "calib",
                   "out",
                   "force",
                   "threads",
                   "cross_validation",
                   "predicted_centroid_sigma_px",
                   "min_exposures",
                   "min_coverage"};
  command.run = RunInspect;
  return command;
}

}  // namespace omma::cli
