// Shared helpers of the eval tests: a small true unit and its perfect
// calibration.
#ifndef OMMA_TESTS_EVAL_EVAL_TEST_UTIL_H_
#define OMMA_TESTS_EVAL_EVAL_TEST_UTIL_H_

#include <string>

#include "datasets-synthetic/synthetic_config.h"
#include "datasets-synthetic/unit_generator.h"
#include "model/calibration.h"
#include "model/camera_unit.h"
#include "model/shell_layout.h"

namespace omma::testing {

// The 19-eye unit of datasets-synthetic/configs/small.json (2 rings, with
// manufacturing spread and distortion).
inline CameraUnit SmallTrueUnit() {
  return GenerateTrueUnit(
             ReadSyntheticConfig(std::string(OMMA_CONFIG_DIR) + "/small.json"))
      .unit;
}

// The calibration that is the truth (CalibrationFromUnit), with made-up
// statistics (views, corners) so that reports have something to show.
inline Calibration PerfectCalibration(const CameraUnit& truth) {
  Calibration c = CalibrationFromUnit(truth, "perfect");
  c.dataset = "small";
  for (EyeCalibration& e : c.eyes) {
    e.views_used = 6;
    e.corners_used = 1000;
    e.rms_px = 0.0;
  }
  for (PairCalibration& p : c.pairs) {
    p.views_used = 6;
    p.common_corners = 500;
  }
  return c;
}

}  // namespace omma::testing

#endif  // OMMA_TESTS_EVAL_EVAL_TEST_UTIL_H_
