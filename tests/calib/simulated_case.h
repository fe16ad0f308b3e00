// A simulated small dataset in memory, as ReadDataset would give it, with
// its truth: the fixture of the calibration tests.
#ifndef OMMA_TESTS_CALIB_SIMULATED_CASE_H_
#define OMMA_TESTS_CALIB_SIMULATED_CASE_H_

#include <string>

#include "datasets-synthetic/synthetic_dataset.h"
#include "model/dataset.h"

namespace omma::testing {

inline SyntheticConfig SmallConfig() {
  return ReadSyntheticConfig(std::string(OMMA_CONFIG_DIR) + "/small.json");
}

struct SimulatedCase {
  SyntheticDataset simulated;
  Dataset dataset;
  const CameraUnit& truth() const { return simulated.truth.unit; }
};

inline SimulatedCase Simulate(const SyntheticConfig& config) {
  SimulatedCase c;
  c.simulated = SimulateDataset(config);
  c.dataset.folder = "(in memory)";
  c.dataset.manifest = c.simulated.manifest;
  c.dataset.design = c.simulated.design;
  c.dataset.board = c.simulated.board;
  c.dataset.observations = c.simulated.simulated.observations;
  return c;
}

}  // namespace omma::testing

#endif  // OMMA_TESTS_CALIB_SIMULATED_CASE_H_
