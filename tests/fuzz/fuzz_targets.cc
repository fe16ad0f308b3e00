#include "tests/fuzz/fuzz_targets.h"

#include <algorithm>
#include <opencv2/core.hpp>

#include "datasets-synthetic/spot_renderer.h"
#include "datasets-synthetic/synthetic_config.h"
#include "datasets-synthetic/synthetic_dataset.h"
#include "detect/caltag_detector.h"
#include "eval/calibration_report.h"
#include "eval/comparison.h"
#include "image/raw_image.h"
#include "measure/correspondences.h"
#include "model/board.h"
#include "model/calibration.h"
#include "model/camera_unit.h"
#include "model/dataset.h"
#include "model/file_io.h"
#include "model/observations.h"

namespace omma::fuzz {
namespace {

// A JSON loader: the bytes parsed as one document named `file`, then read.
FuzzTarget JsonTarget(const std::string& name, const std::string& file,
                      std::function<void(const JsonNode&)> load) {
  return {name, [file, load](const std::string& bytes) {
            const nlohmann::json json = ParseJson(bytes, file);
            load(JsonNode::Root(json, file));
          }};
}

// The detector on an image made of the bytes: the first two give its width
// and height (8 to 263 px), the rest its grey values (repeated to fill it),
// and the third the board (2 to 5 x 2 to 5 markers).
void DetectInBytes(const std::string& bytes) {
  if (bytes.size() < 4) return;
  const int width = 8 + static_cast<uint8_t>(bytes[0]);
  const int height = 8 + static_cast<uint8_t>(bytes[1]);
  const int rows = 2 + (static_cast<uint8_t>(bytes[2]) & 3);
  const int cols = 2 + ((static_cast<uint8_t>(bytes[2]) >> 2) & 3);
  cv::Mat image(height, width, CV_8UC1);
  const size_t pixels = bytes.size() - 3;
  for (int i = 0; i < width * height; ++i) {
    image.data[i] = static_cast<uint8_t>(bytes[3 + i % pixels]);
  }
  DetectCaltag(image, Board(rows, cols, 10.0));
}

// A decodable image small enough for the detector, with the board of the
// real photograph (8 x 4 markers).
void DetectInImageFile(const std::string& bytes) {
  const cv::Mat image = DecodeRawImage(bytes, "image.png");
  if (image.total() > 1 << 20) return;
  DetectCaltag(image, Board(8, 4, 10.0));
}

}  // namespace

// One line per loader; a new loader (design, scene) is one more line.
const std::vector<FuzzTarget>& FuzzTargets() {
  static const std::vector<FuzzTarget> targets = {
      JsonTarget("config", "config.json",
                 [](const JsonNode& n) {
                   SyntheticConfigFromJson(n.Raw(), n.file());
                 }),
      JsonTarget("manifest", "manifest.json",
                 [](const JsonNode& n) { ManifestFromJson(n); }),
      JsonTarget("board", "board.json",
                 [](const JsonNode& n) { BoardFromJson(n); }),
      JsonTarget("camera_unit", "unit.json",
                 [](const JsonNode& n) { CameraUnitFromJson(n); }),
      JsonTarget("calibration", "calib.json",
                 [](const JsonNode& n) { CalibrationFromJson(n); }),
      JsonTarget("truth", "truth.json",
                 [](const JsonNode& n) { TruthFromJson(n); }),
      JsonTarget("spot_truth", "spot.truth.json",
                 [](const JsonNode& n) { SpotTruthFromJson(n); }),
      JsonTarget("calibration_report", "report.json",
                 [](const JsonNode& n) { CalibrationErrorsFromJson(n); }),
      JsonTarget("comparison", "compare.json",
                 [](const JsonNode& n) { ComparisonFromJson(n); }),
      {"observations",
       [](const std::string& b) { ParseObservations(b, "observations.csv"); }},
      {"correspondences",
       [](const std::string& b) { ParseCorrespondences(b, "points.csv"); }},
      {"image", [](const std::string& b) { DecodeRawImage(b, "image.png"); }},
      {"caltag", DetectInBytes},
      {"caltag_image", DetectInImageFile},
  };
  return targets;
}

const FuzzTarget* FindFuzzTarget(const std::string& name) {
  for (const FuzzTarget& t : FuzzTargets()) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::string RunFuzzTarget(const FuzzTarget& target, const std::string& bytes) {
  try {
    target.run(bytes);
  } catch (const FormatError& e) {
    const std::string message = e.what();
    if (message.find('\n') != std::string::npos || message.empty()) {
      return "a FormatError of more than one line: " + message;
    }
  } catch (const std::exception& e) {
    return std::string("an exception other than FormatError: ") + e.what();
  } catch (...) {
    return "an exception that is not a std::exception";
  }
  return "";
}

}  // namespace omma::fuzz
