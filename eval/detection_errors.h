// Detected corners against the simulator's true corners (issue 7): how many
// of the corners that could be detected were, whether any id is wrong, and
// how far the detected positions are from the truth.
//
// Inputs are observations (model/observations.h) in upright sub-image
// pixels: the detected ones, the true projections of every corner inside a
// disc (images/corners_truth.csv) and the subset with a decodable marker
// beside it (images/corners_decodable.csv), the detector's target.
//   recall = detected decodable corners / decodable corners;
//   a detection is wrong when its (exposure, eye, grid corner) is not among
//   the true corners of that view, or lies farther than wrong_id_px from
//   that corner's true position (a wrong id is a pitch, 30 px or more, off);
//   rms_px = sqrt(mean |detected - true|^2 / 2) over the right detections,
//   per coordinate like every RMS in omma.
#ifndef OMMA_EVAL_DETECTION_ERRORS_H_
#define OMMA_EVAL_DETECTION_ERRORS_H_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model/observations.h"

namespace omma {

struct DetectionErrorOptions {
  double wrong_id_px = 3.0;
};

struct EyeDetectionErrors {
  int eye = 0;
  int decodable = 0;
  int detected_decodable = 0;
  int detected = 0;
  int wrong = 0;
  double rms_px = 0.0;
};

struct DetectionErrors {
  int true_corners = 0;  // inside a disc
  int decodable = 0;     // with a decodable marker beside them
  int detected = 0;      // every detection
  int detected_decodable = 0;
  int detected_other = 0;  // right, but not in the decodable list
  int wrong = 0;
  double recall = 0.0;  // detected_decodable / decodable
  double rms_px = 0.0;
  double max_error_px = 0.0;  // largest |detected - true| of the right ones
  std::vector<EyeDetectionErrors> eyes;  // by eye id, eyes with corners
  std::vector<Observation> wrong_detections;
};

DetectionErrors CompareDetections(const std::vector<Observation>& detected,
                                  const std::vector<Observation>& truth,
                                  const std::vector<Observation>& decodable,
                                  const DetectionErrorOptions& options = {});

// Format "omma.detection_errors" v1 (docs/formats.md).
nlohmann::json DetectionErrorsToJson(const DetectionErrors& errors);

}  // namespace omma

#endif  // OMMA_EVAL_DETECTION_ERRORS_H_
