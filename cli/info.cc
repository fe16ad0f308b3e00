// omma info: what a dataset folder holds, and how long it takes to load.
#include <chrono>
#include <cstdio>
#include <map>
#include <string>

#include "cli/command.h"
#include "cli/flags.h"
#include "model/dataset.h"

namespace omma::cli {
namespace {

int RunInfo(const std::vector<std::string>&) {
  RequireFlag("dataset", FLAGS_dataset);
  const auto start = std::chrono::steady_clock::now();
  const Dataset dataset = ReadDataset(FLAGS_dataset);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  const DatasetManifest& m = dataset.manifest;
  const ShellLayout layout(m.shell, m.sensor);
  std::map<int, long> per_ring;
  for (const Observation& o : dataset.observations) {
    ++per_ring[layout.Eye(o.eye).ring];
  }
  std::printf(
      "dataset %s (\"%s\", seed %llu)\n"
      "  eyes %d (%d rings), adjacent pairs %d, exposures %d\n"
      "  board %d x %d markers of %.1f mm\n"
      "  observations %zu, loaded and checked in %.3f s\n"
      "  qualifying exposures per eye: min %d, median %.1f\n"
      "  truth: %s\n",
      FLAGS_dataset.c_str(), m.name.c_str(),
      static_cast<unsigned long long>(m.seed), m.eyes, m.shell.rings, m.pairs,
      m.exposures, dataset.board.rows(), dataset.board.cols(),
      dataset.board.pitch_mm(), dataset.observations.size(), seconds,
      m.min_qualifying_exposures_per_eye, m.median_qualifying_exposures_per_eye,
      m.truth_file.empty() ? "none"
      : dataset.HasTruth()
          ? dataset.TruthPath().c_str()
          : (dataset.TruthPath() + " (named by the manifest, missing)")
                .c_str());
  std::printf("  observations per ring:");
  for (const auto& [ring, count] : per_ring) {
    std::printf(" %d: %ld", ring, count);
  }
  std::printf("\n");
  return 0;
}

}  // namespace

Command InfoCommand() {
  Command command;
  command.name = "info";
  command.summary = "summarise a dataset folder (and time its loading)";
  command.usage =
      "omma info --dataset DIR\n\n"
      "Reads and cross-checks DIR/manifest.json, board.json and\n"
      "observations.csv as `omma calibrate` does, then prints the counts\n"
      "and the time the loading took.";
  command.flags = {"dataset"};
  command.run = RunInfo;
  return command;
}

}  // namespace omma::cli
