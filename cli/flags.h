// Flags shared by several subcommands (gflags names are global).
#ifndef OMMA_CLI_FLAGS_H_
#define OMMA_CLI_FLAGS_H_

#include <gflags/gflags.h>

#include <string>
#include <vector>

DECLARE_string(config);
DECLARE_string(out);
DECLARE_string(dataset);
DECLARE_int32(first_code);
DECLARE_int32(threads);
DECLARE_int64(seed);
DECLARE_string(truth);
DECLARE_string(calib);
DECLARE_double(offset_deg);
DECLARE_string(image);
DECLARE_string(triangulation);

namespace omma::cli {
// Throws std::invalid_argument "--NAME is required" when `value` is empty.
void RequireFlag(const char* name, const std::string& value);
// "a,b,,c" -> {"a", "b", "c"}: empty items are dropped.
std::vector<std::string> SplitCommas(const std::string& list);
// The whole of `text` as an integer; otherwise std::invalid_argument
// naming the flag and the text.
int ParseInt(const std::string& flag, const std::string& text);
// The eval modes that live in their own files.
int RunEvalDistance(const std::vector<std::string>& calibration_files);
int RunEvalDepth(const std::vector<std::string>& calibration_files);
}  // namespace omma::cli

#endif  // OMMA_CLI_FLAGS_H_
