#include "cli/flags.h"

#include <algorithm>
#include <charconv>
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
DEFINE_string(truth, "",
              "The true unit: a dataset's truth.json (\"omma.truth\") or an "
              "\"omma.camera_unit\" file.");
DEFINE_string(calib, "",
              "Calibration file (\"omma.calibration\"); for eval compare and "
              "eval distance a comma-separated list of them (more may follow "
              "as arguments).");

DEFINE_int32(threads, 0, "Worker threads; 0 uses every core.");
DEFINE_int32(first_code, 0,
             "board, detect: the code-table entry of the board's bottom-left "
             "marker; markers take consecutive codes row by row from the "
             "bottom.");
DEFINE_string(image, "",
              "Image file (PNG, 8 or 16 bit; colour is converted to grey): "
              "for measure a raw compound image with one laser spot, for "
              "detect an image of a CALTag board.");

DEFINE_string(triangulation, "nview",
              "binocular (n2 with n3; measure only), avg-binocular (the "
              "paper: n2 with n1, n3, n4, averaged) or nview (every eye that "
              "sees the point).");

DEFINE_double(offset_deg, 2.5,
              "Laser spot: its angle off the eye's axis towards n3, so that "
              "the four eyes of the unit see it whole (0: on the axis, "
              "where it sits on the neighbours' disc edges).");

namespace omma::cli {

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

}  // namespace omma::cli
