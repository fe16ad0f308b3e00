#include "cli/flags.h"

#include <stdexcept>
#include <string>

DEFINE_string(config, "", "Configuration file (JSON).");
DEFINE_string(out, "",
              "Output path; written under a temporary name and "
              "renamed, so a failed run leaves nothing behind.");
DEFINE_string(dataset, "",
              "Dataset folder (manifest.json, board.json, "
              "observations.csv, truth.json).");
DEFINE_int64(seed, -1, "Random seed; -1 keeps the seed of the config.");

namespace omma::cli {

void RequireFlag(const char* name, const std::string& value) {
  if (value.empty()) {
    throw std::invalid_argument(std::string("--") + name + " is required");
  }
}

}  // namespace omma::cli
