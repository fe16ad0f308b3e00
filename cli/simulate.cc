// omma simulate: a synthetic calibration dataset with its truth.
#include <gflags/gflags.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>

#include "cli/command.h"
#include "cli/flags.h"
#include "datasets-synthetic/capture_plan.h"
#include "datasets-synthetic/synthetic_dataset.h"
#include "model/file_io.h"

DEFINE_bool(render, false,
            "simulate: also render each exposure's raw sensor image, a flat "
            "field and the true corners into DIR/images (config key "
            "\"render\", docs/simulator.md).");
DEFINE_int32(render_limit, 0,
             "simulate --render: render only the first N exposures (0: all).");

DEFINE_string(plan, "",
              "simulate: a capture plan (omma.capture_plan, `omma plan`): its "
              "poses, in its order, are the exposures instead of the "
              "config's pose sets.");

OMMA_FLAG_RANGE(render_limit, omma::NumberRange::AtLeast(0));

namespace omma::cli {
namespace {

int RunSimulate(const std::vector<std::string>&) {
  RequireFlag("config", FLAGS_config);
  RequireFlag("out", FLAGS_out);
  SyntheticConfig config = ReadSyntheticConfig(FLAGS_config);
  if (FLAGS_seed >= 0) config.seed = static_cast<uint64_t>(FLAGS_seed);
  const auto start = std::chrono::steady_clock::now();
  if (FLAGS_render_limit > 0 && !FLAGS_render) {
    throw std::invalid_argument("--render_limit needs --render");
  }
  ImageRendering rendering;
  rendering.enabled = FLAGS_render;
  rendering.max_exposures = FLAGS_render_limit;
  std::vector<std::string> inputs = {FLAGS_config};
  std::optional<CapturePlan> plan;
  if (!FLAGS_plan.empty()) {
    inputs.push_back(FLAGS_plan);
    plan = ReadCapturePlan(FLAGS_plan);
  }
  AtomicDirectory out(FLAGS_out, "dataset", FLAGS_force, inputs);
  const SyntheticDataset dataset =
      SimulateDataset(config, Progress, plan ? &*plan : nullptr, FLAGS_plan);
  Progress("writing " + FLAGS_out);
  const DatasetManifest m =
      WriteSyntheticDataset(out, dataset, rendering, Progress);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  std::printf(
      "dataset %s (config \"%s\", seed %llu)\n"
      "  eyes                              %d\n"
      "  adjacent pairs                    %d\n"
      "  exposures                         %d in %zu pose sets\n"
      "  observations                      %d (%zu gross outliers, %zu "
      "wrong ids)\n"
      "  qualifying exposures per eye      min %d, median %.1f "
      "(>= %d whole markers)\n"
      "  time                              %.1f s\n",
      FLAGS_out.c_str(), m.name.c_str(),
      static_cast<unsigned long long>(m.seed), m.eyes, m.pairs, m.exposures,
      plan ? plan->poses.size() : config.exposures.pose_sets.size(),
      m.observations, dataset.simulated.outlier_rows.size(),
      dataset.simulated.wrong_id_rows.size(),
      m.min_qualifying_exposures_per_eye, m.median_qualifying_exposures_per_eye,
      config.exposures.min_markers_per_view, seconds);
  if (rendering.enabled) {
    std::printf(
        "  raw images                        %d exposures + flat field in "
        "%s/images\n",
        static_cast<int>(m.images.exposures.size()), FLAGS_out.c_str());
  }
  return 0;
}

}  // namespace

Command SimulateCommand() {
  Command command;
  command.name = "simulate";
  command.summary = "simulate a camera unit and its CALTag calibration dataset";
  command.usage =
      "omma simulate --config FILE --out DIR [--seed N] [--force]\n"
      "              [--plan plan.json] [--render [--render_limit N]]\n\n"
      "Generates a true camera unit from the config (nominal shell plus\n"
      "manufacturing and intrinsic spread), plans the paper's exposure\n"
      "procedure (pose sets swept over the field until every eye has\n"
      "enough qualifying views) and simulates the corner observations.\n"
      "Writes DIR/manifest.json, board.json, truth.json,\n"
      "observations.csv and coverage.csv (docs/formats.md). The same\n"
      "config and seed give byte-identical files.\n"
      "--plan simulates the poses of a capture plan (omma plan) instead of\n"
      "the config's pose sets (in the summary each pose is its own set).\n"
      "The rest of the config (unit, noise, realism) applies; the plan's\n"
      "board must be the config's.\n"
      "--render also writes DIR/images: exposure_NNNN.png (raw sensor\n"
      "images, the sheet traced through every true eye), flat_field.png\n"
      "and the true corners (corners_truth.csv, corners_decodable.csv),\n"
      "with each image's time on stderr.\n"
      "Configs: datasets-synthetic/configs/paper-default.json (127\n"
      "eyes, about 200 exposures) and small.json (for tests).\n"
      "An existing DIR is replaced only when omma wrote it (it holds\n"
      ".omma-output) and --force is given.";
  command.flags = {"config", "out",    "force",       "seed",
                   "plan",   "render", "render_limit"};
  command.run = RunSimulate;
  return command;
}

}  // namespace omma::cli
