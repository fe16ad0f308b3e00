// omma eval distance: the paper's laser experiment against the truth.
#include <gflags/gflags.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "cli/command.h"
#include "cli/eval_inputs.h"
#include "cli/flags.h"
#include "datasets-synthetic/synthetic_dataset.h"
#include "eval/calibration_errors.h"
#include "eval/comparison.h"
#include "eval/distance_experiment.h"
#include "model/file_io.h"

DEFINE_string(eyes, "",
              "eval distance: eyes whose field is measured, comma-separated; "
              "default: the paper's centre 127, middle 25 and marginal 71 on "
              "a 6-ring unit, on another the centre eye and eyes of its "
              "middle and last-but-one rings; \"all\": every eye with a "
              "complete measurement unit (a consistency study of the "
              "predicted errors).");
DEFINE_double(first_m, 0.8, "eval distance: first distance, m.");
DEFINE_double(last_m, 4.0, "eval distance: last distance, m.");
DEFINE_double(step_m, 0.4, "eval distance: distance step, m.");
DEFINE_int32(repeats, 5, "eval distance: repeats per distance (new noise).");
OMMA_FLAG_RANGE(first_m,
                omma::NumberRange::AboveAtMost(
                    0.0, omma::DistanceExperimentConfig::kMaxDistanceM));
OMMA_FLAG_RANGE(last_m,
                omma::NumberRange::AboveAtMost(
                    0.0, omma::DistanceExperimentConfig::kMaxDistanceM));
OMMA_FLAG_RANGE(step_m,
                omma::NumberRange::AboveAtMost(
                    0.0, omma::DistanceExperimentConfig::kMaxDistanceM));
OMMA_FLAG_RANGE(repeats, omma::NumberRange::In(
                             1, omma::DistanceExperimentConfig::kMaxRepeats));

namespace omma::cli {

int RunEvalDistance(const std::vector<std::string>& files) {
  const TruthStudyInputs in = ReadTruthStudyInputs(files);
  const CameraUnit& truth = in.truth;
  const std::string& truth_path = in.truth_path;
  const std::vector<NamedCalibration>& calibrations = in.calibrations;
  DistanceExperimentConfig config;
  config.eyes.clear();
  if (FLAGS_eyes.empty()) {
    config.eyes = DefaultExperimentEyes(truth);
  } else if (FLAGS_eyes == "all") {
    config.eyes = EyesWithCompleteUnits(truth);
  } else {
    for (const std::string& eye : SplitCommas(FLAGS_eyes)) {
      config.eyes.push_back(ParseInt("--eyes", eye));
      if (config.eyes.back() < 1 || config.eyes.back() > truth.EyeCount()) {
        throw std::invalid_argument(
            "--eyes: eye " + eye + " is not in " + truth_path + "'s unit (" +
            std::to_string(truth.EyeCount()) + " eyes, 1.." +
            std::to_string(truth.EyeCount()) + ")");
      }
    }
  }
  config.first_m = FLAGS_first_m;
  config.last_m = FLAGS_last_m;
  config.step_m = FLAGS_step_m;
  config.repeats = FLAGS_repeats;
  config.offset_deg = FLAGS_offset_deg;
  config.threads = ThreadsFromFlag();
  if (FLAGS_seed >= 0) config.seed = static_cast<uint64_t>(FLAGS_seed);
  try {
    config.Check();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(
        std::string("--eyes, --first_m, --last_m, --step_m, --repeats: ") +
        e.what());
  }
  AtomicDirectory out(FLAGS_out, "distance study", FLAGS_force, in.input_files);
  const std::vector<DistanceRow> rows =
      RunDistanceExperiment(truth, calibrations, config, Progress);
  WriteJsonFile(out.FilePath("distance.json"),
                DistanceRowsToJson(rows, config));
  WriteFileAtomically(out.FilePath("distance.csv"), DistanceRowsToCsv(rows));
  out.Commit();

  std::printf("%-4s %-6s %-14s %-22s %9s %9s %9s %9s\n", "eye", "d (m)",
              "method", "calibration", "error %", "limit %", "pred. %",
              "pixels %");
  for (const DistanceRow& r : rows) {
    if (r.repeats == 0) {
      std::printf("%-4d %-6.1f %-14s %-22s  %s\n", r.eye, r.distance_m,
                  r.method.c_str(), r.calibration.c_str(), r.failure.c_str());
      continue;
    }
    std::printf("%-4d %-6.1f %-14s %-22s %9.3f %9.3f %9.3f %9.3f\n", r.eye,
                r.distance_m, r.method.c_str(), r.calibration.c_str(),
                r.mean_error_pct, r.limit_error_pct, r.predicted_error_pct,
                r.predicted_pixel_error_pct);
  }
  std::printf(
      "\nprediction consistency (z = signed error / predicted sigma, over "
      "eyes and repeats; 1 when honest):\n%-6s %-14s %-22s %5s %7s\n",
      "d (m)", "method", "calibration", "eyes", "z_rms");
  for (const ConsistencyRow& c : PredictionConsistency(rows)) {
    std::printf("%-6.1f %-14s %-22s %5d %7.2f\n", c.distance_m,
                c.method.c_str(), c.calibration.c_str(), c.eyes, c.z_rms);
  }
  std::printf(
      "limit error: 3 sigma of the %d repeats; predicted: 1 sigma "
      "from the propagated covariance\nwritten %s/distance.json and "
      "distance.csv\n",
      config.repeats, FLAGS_out.c_str());
  return 0;
}

}  // namespace omma::cli
