// Flags shared by several subcommands (gflags names are global), and the
// checks every command's flags pass before it runs.
#ifndef OMMA_CLI_FLAGS_H_
#define OMMA_CLI_FLAGS_H_

#include <gflags/gflags.h>

#include <string>
#include <vector>

#include "measure/triangulation.h"
#include "model/file_io.h"
#include "model/lens_models.h"

DECLARE_string(config);
DECLARE_string(out);
DECLARE_bool(force);
DECLARE_string(dataset);
DECLARE_int32(first_code);
DECLARE_int32(threads);
DECLARE_int64(seed);
DECLARE_string(truth);
DECLARE_string(calib);
DECLARE_double(offset_deg);
DECLARE_string(image);
DECLARE_string(flat);
DECLARE_string(triangulation);
DECLARE_double(position_sigma_mm);
DECLARE_double(axis_sigma_deg);
DECLARE_string(lens_model);

namespace omma::cli {

// The admissible values of a numeric flag, registered beside its
// definition:
//   DEFINE_double(pitch_mm, 50.8, "...");
//   OMMA_FLAG_RANGE(pitch_mm, NumberRange::AboveAtMost(0.0, 1000.0));
// Before a command runs, every flag it reads is checked: finite (doubles),
// inside its range, else "--pitch_mm: expected ..., got inf".
bool RegisterFlagRange(const char* name, const NumberRange& range);
#define OMMA_FLAG_RANGE(name, range)                          \
  [[maybe_unused]] static const bool omma_flag_range_##name = \
      ::omma::cli::RegisterFlagRange(#name, range)
// Throws std::invalid_argument for the first flag of `names` whose value is
// not admissible.
void CheckFlagValues(const std::vector<std::string>& names);
// Checks a command line (flag names already spelled with underscores)
// before gflags parses it, which would otherwise answer a malformed flag
// with a line of its own form and exit: every flag exists, has a value
// when its type needs one, and the value parses as that type (gflags'
// rules: integers in C's base-0 notation within the type's range, doubles
// in range, bools as true/false/yes/no/t/f/y/n/1/0). Throws
// std::invalid_argument naming the flag.
void CheckFlagSyntax(const std::vector<std::string>& args);

// Throws std::invalid_argument "--NAME is required" when `value` is empty.
void RequireFlag(const char* name, const std::string& value);
// "a,b,,c" -> {"a", "b", "c"}: empty items are dropped.
std::vector<std::string> SplitCommas(const std::string& list);
// The whole of `text` as an integer; otherwise std::invalid_argument
// naming the flag and the text.
int ParseInt(const std::string& flag, const std::string& text);
// --triangulation's method; std::invalid_argument naming the flag.
TriangulationMethod TriangulationFromFlag();
// --lens_model's model; std::invalid_argument naming the flag and the
// registered models.
LensModelId LensModelFromFlag();
// "--lens_model, every eye's ...:" then a line per registered model (its
// name and description), for --help.
std::string LensModelHelp();
// The worker threads --threads asks for (0: every core).
int ThreadsFromFlag();
// The eval modes that live in their own files.
int RunEvalDistance(const std::vector<std::string>& calibration_files);
int RunEvalDepth(const std::vector<std::string>& calibration_files);
}  // namespace omma::cli

#endif  // OMMA_CLI_FLAGS_H_
