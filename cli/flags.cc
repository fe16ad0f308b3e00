#include "cli/flags.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "model/parallel.h"
#include "model/unit_design.h"

DEFINE_string(config, "", "Configuration file (JSON).");
DEFINE_string(out, "",
              "Output path; written under a temporary name and "
              "renamed, so a failed run leaves nothing behind. Never an "
              "input of the command.");
DEFINE_bool(force, false,
            "Replace an existing output folder (only one that omma wrote: "
            "it holds the marker file .omma-output).");
DEFINE_string(dataset, "",
              "Dataset folder (manifest.json, board.json, "
              "observations.csv, truth.json).");
DEFINE_int64(seed, -1,
             "Random seed (>= 0); -1 takes the default: simulate the "
             "config's seed, render-spot and render-scene 1, eval distance "
             "the experiment's seed 1, eval depth the scenes' noise seed 1.");
DEFINE_string(truth, "",
              "The true unit: a dataset's truth.json (\"omma.truth\") or an "
              "\"omma.camera_unit\" file.");
DEFINE_string(calib, "",
              "Calibration file (\"omma.calibration\"); for eval compare, "
              "eval distance and eval depth a comma-separated list of them "
              "(more may follow as arguments).");

DEFINE_int32(threads, 0, "Worker threads; 0 uses every core.");
DEFINE_int32(first_code, 0,
             "board, detect: the code-table entry of the board's bottom-left "
             "marker; markers take consecutive codes row by row from the "
             "bottom.");
DEFINE_string(image, "",
              "Image file (PNG, 8 or 16 bit; colour is converted to grey): "
              "for measure a raw compound image with one laser spot, for "
              "detect an image of a CALTag board.");

DEFINE_string(flat, "",
              "A flat-field image of the unit (the raw image of a uniformly "
              "lit white target through every eye, e.g. render-scene's "
              "raw.flat.png or simulate --render's images/flat_field.png), "
              "divided out for the vignetting. detect --images: before "
              "detection; reconstruct: before matching (without it the "
              "vignetting biases the matches, docs/depth.md).");
DEFINE_string(triangulation, "nview",
              "binocular (n2 with n3; measure only), avg-binocular (the "
              "paper: n2 with n1, n3, n4, averaged) or nview (every eye that "
              "sees the point).");
DEFINE_double(position_sigma_mm, omma::ShellTolerances{}.position_sigma_mm,
              "Manufacturing spread of eye positions about the shell (mm, 1 "
              "sigma per axis). design: the tolerance written; calibrate "
              "(global): the shell prior's, by default the dataset design's "
              "tolerance (this default without a design).");
DEFINE_double(axis_sigma_deg, omma::ShellTolerances{}.axis_sigma_deg,
              "Manufacturing spread of eye axes (deg, 1 sigma per tilt "
              "axis). design: the tolerance written; calibrate (global): the "
              "shell prior's, by default the dataset design's tolerance "
              "(this default without a design).");

DEFINE_string(lens_model, "opencv5",
              "Lens model of every eye (the registered models are listed "
              "under --help). calibrate: the model calibrated, both methods "
              "(zhang-pairs needs one that OpenCV calibrates); plan: the "
              "model the unit will be calibrated in, the planner's nominal "
              "eyes taking it without distortion.");

DEFINE_double(offset_deg, 2.5,
              "Laser spot: its angle off the eye's axis towards n3, so that "
              "the four eyes of the unit see it whole (0: on the axis, "
              "where it sits on the neighbours' disc edges).");

namespace omma::cli {
namespace {

// Far beyond any machine's cores; a typo otherwise starts a million
// threads.
constexpr int kMaxThreads = 1024;

std::map<std::string, NumberRange>& FlagRanges() {
  static std::map<std::string, NumberRange> ranges;
  return ranges;
}

}  // namespace

bool RegisterFlagRange(const char* name, const NumberRange& range) {
  FlagRanges()[name] = range;
  return true;
}

void CheckFlagValues(const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    gflags::CommandLineFlagInfo info;
    if (!gflags::GetCommandLineFlagInfo(name.c_str(), &info)) continue;
    const bool real = info.type == "double";
    const bool integer = info.type == "int32" || info.type == "int64" ||
                         info.type == "uint32" || info.type == "uint64";
    if (!real && !integer) continue;
    const auto it = FlagRanges().find(name);
    const NumberRange range =
        it != FlagRanges().end() ? it->second : NumberRange::Any();
    const double value = std::strtod(info.current_value.c_str(), nullptr);
    if (!range.Contains(value)) {
      throw std::invalid_argument(
          "--" + name + ": expected " +
          range.Describe(real ? "a number" : "an integer") + ", got " +
          (real ? FormatNumber(value) : info.current_value));
    }
  }
}

namespace {

// Whether `text` is a value gflags accepts for a flag of type `type`.
bool ParsesAsFlagType(const std::string& type, const std::string& text) {
  if (type == "string") return true;
  if (type == "bool") {
    std::string lower = text;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    for (const char* word :
         {"true", "false", "yes", "no", "t", "f", "y", "n", "1", "0"}) {
      if (lower == word) return true;
    }
    return false;
  }
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  if (type == "double") {
    std::strtod(text.c_str(), &end);  // inf and nan: the range checks
    return errno == 0 && *end == '\0';
  }
  if (type == "uint32" || type == "uint64") {
    if (text.find('-') != std::string::npos) return false;
    const unsigned long long value = std::strtoull(text.c_str(), &end, 0);
    return errno == 0 && *end == '\0' &&
           (type == "uint64" || value <= 0xffffffffULL);
  }
  const long long value = std::strtoll(text.c_str(), &end, 0);
  if (errno != 0 || *end != '\0') return false;
  return type == "int64" || (value >= std::numeric_limits<int32_t>::min() &&
                             value <= std::numeric_limits<int32_t>::max());
}

std::string ExpectedForFlagType(const std::string& type) {
  if (type == "bool") return "true or false";
  // gflags reads doubles with strtod and refuses what underflows (below
  // DBL_MIN, 2.2250738585072014e-308) or overflows (above DBL_MAX).
  if (type == "double") {
    return "a number (0, or of magnitude 2.3e-308 to 1.7e308)";
  }
  if (type == "int32") return "an integer from -2147483648 to 2147483647";
  if (type == "uint32") return "an integer from 0 to 4294967295";
  if (type == "uint64") return "a non-negative integer";
  return "an integer";
}

}  // namespace

void CheckFlagSyntax(const std::vector<std::string>& args) {
  // gflags keeps the last of repeated flags; a command line that sets one
  // twice (a pasted --out after another) is refused instead.
  std::set<std::string> seen;
  const auto once = [&](const std::string& name) {
    if (!seen.insert(name).second) {
      throw std::invalid_argument("--" + name +
                                  " is given twice (give each flag once)");
    }
  };
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--") return;  // gflags: the rest is positional
    if (arg.size() < 2 || arg[0] != '-') continue;
    const size_t dashes = arg[1] == '-' ? 2 : 1;
    const size_t equals = arg.find('=');
    const std::string name =
        arg.substr(dashes, equals == std::string::npos ? std::string::npos
                                                       : equals - dashes);
    gflags::CommandLineFlagInfo info;
    if (!gflags::GetCommandLineFlagInfo(name.c_str(), &info)) {
      gflags::CommandLineFlagInfo negated;  // --noNAME: a bool set false
      if (equals == std::string::npos && name.rfind("no", 0) == 0 &&
          gflags::GetCommandLineFlagInfo(name.substr(2).c_str(), &negated) &&
          negated.type == "bool") {
        once(name.substr(2));
        continue;
      }
      throw std::invalid_argument("unknown flag --" + name + " (see --help)");
    }
    once(name);
    std::string value;
    if (equals != std::string::npos) {
      value = arg.substr(equals + 1);
    } else if (info.type == "bool") {
      continue;
    } else if (i + 1 < args.size()) {
      value = args[++i];
    } else {
      throw std::invalid_argument("--" + name + " needs a value");
    }
    if (!ParsesAsFlagType(info.type, value)) {
      throw std::invalid_argument("--" + name + ": expected " +
                                  ExpectedForFlagType(info.type) + ", got \"" +
                                  value + "\"");
    }
  }
}

void RequireFlag(const char* name, const std::string& value) {
  if (value.empty()) {
    throw std::invalid_argument(std::string("--") + name + " is required");
  }
}

std::vector<std::string> SplitCommas(const std::string& list) {
  std::vector<std::string> items;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t comma = std::min(list.find(',', start), list.size());
    if (comma > start) items.push_back(list.substr(start, comma - start));
    start = comma + 1;
  }
  return items;
}

int ParseInt(const std::string& flag, const std::string& text) {
  int value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, error] = std::from_chars(text.data(), end, value);
  if (error != std::errc() || ptr != end) {
    throw std::invalid_argument(flag + ": expected an integer, got \"" + text +
                                "\"");
  }
  return value;
}

TriangulationMethod TriangulationFromFlag() {
  try {
    return ParseTriangulationMethod(FLAGS_triangulation);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--triangulation: ") + e.what());
  }
}

LensModelId LensModelFromFlag() {
  try {
    return LensModelId::Parse(FLAGS_lens_model);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--lens_model: ") + e.what());
  }
}

std::string LensModelHelp() {
  std::string text =
      "--lens_model, every eye's (docs/calibration.md, \"Lens models\"):\n";
  for (const LensModelId& model : LensModelId::All()) {
    char line[200];
    std::snprintf(line, sizeof(line), "  %-9s %s\n", model.name(),
                  model.description());
    text += line;
  }
  return text;
}

int ThreadsFromFlag() {
  return FLAGS_threads > 0 ? FLAGS_threads : HardwareThreads();
}

OMMA_FLAG_RANGE(threads, NumberRange::In(0, kMaxThreads));
OMMA_FLAG_RANGE(first_code, NumberRange::AtLeast(0));
OMMA_FLAG_RANGE(seed, NumberRange::AtLeast(-1));
OMMA_FLAG_RANGE(offset_deg, NumberRange::In(0.0, 7.0));

}  // namespace omma::cli
