// Flags shared by several subcommands (gflags names are global).
#ifndef OMMA_CLI_FLAGS_H_
#define OMMA_CLI_FLAGS_H_

#include <gflags/gflags.h>

DECLARE_string(config);
DECLARE_string(out);
DECLARE_string(dataset);
DECLARE_int64(seed);

namespace omma::cli {
// Throws std::invalid_argument "--NAME is required" when `value` is empty.
void RequireFlag(const char* name, const std::string& value);
}  // namespace omma::cli

#endif  // OMMA_CLI_FLAGS_H_
