#include "eval/detection_errors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

namespace omma {
namespace {

using CornerKey = std::tuple<int, int, int, int>;  // exposure, eye, row, col

CornerKey KeyOf(const Observation& o) {
  return {o.exposure, o.eye, o.grid_row, o.grid_col};
}

}  // namespace

DetectionErrors CompareDetections(const std::vector<Observation>& detected,
                                  const std::vector<Observation>& truth,
                                  const std::vector<Observation>& decodable,
                                  const DetectionErrorOptions& options) {
  std::map<CornerKey, Eigen::Vector2d> true_position;
  for (const Observation& o : truth) true_position[KeyOf(o)] = o.pixel;
  std::map<CornerKey, bool> is_decodable;
  for (const Observation& o : decodable) is_decodable[KeyOf(o)] = true;

  DetectionErrors e;
  e.true_corners = static_cast<int>(truth.size());
  e.decodable = static_cast<int>(decodable.size());
  e.detected = static_cast<int>(detected.size());
  std::map<int, EyeDetectionErrors> eyes;
  std::map<int, double> eye_squares;
  for (const Observation& o : decodable) {
    eyes[o.eye].eye = o.eye;
    ++eyes[o.eye].decodable;
  }
  double squares = 0.0;
  int right = 0;
  for (const Observation& o : detected) {
    EyeDetectionErrors& eye = eyes[o.eye];
    eye.eye = o.eye;
    ++eye.detected;
    const auto it = true_position.find(KeyOf(o));
    const double error = it == true_position.end()
                             ? std::numeric_limits<double>::infinity()
                             : (o.pixel - it->second).norm();
    if (!(error <= options.wrong_id_px)) {
      ++e.wrong;
      ++eye.wrong;
      e.wrong_detections.push_back(o);
      continue;
    }
    squares += error * error;
    eye_squares[o.eye] += error * error;
    ++right;
    e.max_error_px = std::max(e.max_error_px, error);
    if (is_decodable.count(KeyOf(o)) > 0) {
      ++e.detected_decodable;
      ++eye.detected_decodable;
    } else {
      ++e.detected_other;
    }
  }
  e.recall = e.decodable > 0
                 ? static_cast<double>(e.detected_decodable) / e.decodable
                 : 0.0;
  e.rms_px = right > 0 ? std::sqrt(squares / (2.0 * right)) : 0.0;
  for (auto& [id, eye] : eyes) {
    const int eye_right = eye.detected - eye.wrong;
    eye.rms_px =
        eye_right > 0 ? std::sqrt(eye_squares[id] / (2.0 * eye_right)) : 0.0;
    e.eyes.push_back(eye);
  }
  return e;
}

nlohmann::json DetectionErrorsToJson(const DetectionErrors& e) {
  nlohmann::json eyes = nlohmann::json::array();
  for (const EyeDetectionErrors& eye : e.eyes) {
    eyes.push_back({{"eye", eye.eye},
                    {"decodable", eye.decodable},
                    {"detected_decodable", eye.detected_decodable},
                    {"detected", eye.detected},
                    {"wrong", eye.wrong},
                    {"rms_px", eye.rms_px}});
  }
  nlohmann::json wrong = nlohmann::json::array();
  for (const Observation& o : e.wrong_detections) {
    wrong.push_back({{"exposure", o.exposure},
                     {"eye", o.eye},
                     {"grid_row", o.grid_row},
                     {"grid_col", o.grid_col},
                     {"x_px", o.pixel.x()},
                     {"y_px", o.pixel.y()}});
  }
  return {{"format", "omma.detection_errors"},
          {"version", 1},
          {"true_corners", e.true_corners},
          {"decodable", e.decodable},
          {"detected", e.detected},
          {"detected_decodable", e.detected_decodable},
          {"detected_other", e.detected_other},
          {"wrong", e.wrong},
          {"recall", e.recall},
          {"rms_px", e.rms_px},
          {"max_error_px", e.max_error_px},
          {"eyes", eyes},
          {"wrong_detections", wrong}};
}

}  // namespace omma
