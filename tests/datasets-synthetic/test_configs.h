// Shared helpers of the simulator tests: the shipped configs.
#ifndef OMMA_TESTS_DATASETS_SYNTHETIC_TEST_CONFIGS_H_
#define OMMA_TESTS_DATASETS_SYNTHETIC_TEST_CONFIGS_H_

#include <string>

#include "datasets-synthetic/synthetic_config.h"

namespace omma::testing {

inline std::string ConfigPath(const std::string& name) {
  return std::string(OMMA_CONFIG_DIR) + "/" + name + ".json";
}

inline SyntheticConfig SmallConfig() {
  return ReadSyntheticConfig(ConfigPath("small"));
}

inline SyntheticConfig PaperDefaultConfig() {
  return ReadSyntheticConfig(ConfigPath("paper-default"));
}

}  // namespace omma::testing

#endif  // OMMA_TESTS_DATASETS_SYNTHETIC_TEST_CONFIGS_H_
