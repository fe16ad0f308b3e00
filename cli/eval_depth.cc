// omma eval depth: depth maps of the standard scenes against the truth.
#include <gflags/gflags.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "cli/command.h"
#include "cli/eval_inputs.h"
#include "cli/flags.h"
#include "datasets-synthetic/synthetic_dataset.h"
#include "eval/calibration_errors.h"
#include "eval/depth_evaluation.h"
#include "image/raw_image.h"
#include "model/file_io.h"
#include "model/parallel.h"

DEFINE_string(scenes, "",
              "eval depth: comma-separated scene files (\"omma.scene\"); "
              "default: every scene in the source tree's "
              "datasets-synthetic/scenes/.");

namespace omma::cli {

int RunEvalDepth(const std::vector<std::string>& files) {
  const std::vector<std::string> scene_flags = SplitCommas(FLAGS_scenes);
  const TruthStudyInputs in = ReadTruthStudyInputs(files, scene_flags);
  DepthEvaluationConfig config;
  config.scene_files = scene_flags;
  if (config.scene_files.empty()) {
    for (const auto& entry :
         std::filesystem::directory_iterator(OMMA_STANDARD_SCENES_DIR)) {
      if (entry.path().extension() == ".json") {
        config.scene_files.push_back(entry.path().string());
      }
    }
    std::sort(config.scene_files.begin(), config.scene_files.end(),
              NaturalLess);
  }
  if (FLAGS_seed >= 0) config.seed = static_cast<uint64_t>(FLAGS_seed);
  config.matching.threads =
      FLAGS_threads > 0 ? FLAGS_threads : HardwareThreads();
  AtomicDirectory out(FLAGS_out, "depth study", FLAGS_force, in.input_files);
  const std::string figure_dir =
      std::filesystem::path(out.FilePath("depth.json")).parent_path().string();
  const std::vector<DepthRow> rows = RunDepthEvaluation(
      in.truth, in.calibrations, config, figure_dir, Progress);
  WriteJsonFile(out.FilePath("depth.json"), DepthRowsToJson(rows, config));
  out.Commit();
  std::fputs(FormatDepthTable(rows).c_str(), stdout);
  std::printf(
      "med/p90: |range / true range - 1| over pixels with a depth; 1-10m: "
      "the median where the truth is 1-10 m; compl.: eligible pixels with a "
      "depth; wrong: > 10 %% off; blocky: median jump across units minus "
      "inside (%%); s: seconds of the depth map\n");
  std::printf("wrong (%%) by true range (m):\n");
  std::fputs(FormatWrongByRangeTable(rows).c_str(), stdout);
  std::printf("written %s/depth.json and depth-<scene>.png\n",
              FLAGS_out.c_str());
  return 0;
}

}  // namespace omma::cli
