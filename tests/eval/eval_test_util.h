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

// The calibration that is the truth: its unit, every eye calibrated (rms_px
// and corners_used made up), every adjacent pair at the true b_from_a.
inline Calibration PerfectCalibration(const CameraUnit& truth) {
  Calibration c;
  c.method = "perfect";
  c.dataset = "small";
  c.unit = truth;
  for (const Eye& eye : truth.eyes()) {
    EyeCalibration e;
    e.id = eye.id;
    e.calibrated = true;
    e.views_used = 6;
    e.corners_used = 1000;
    e.rms_px = 0.0;
    c.eyes.push_back(e);
  }
  const ShellLayout layout = truth.Layout();
  for (const auto& [first, second] : layout.AdjacentPairs()) {
    PairCalibration p;
    p.first = first;
    p.second = second;
    p.calibrated = true;
    p.second_from_first = truth.EyeBFromEyeA(first, second);
    p.views_used = 6;
    p.common_corners = 500;
    c.pairs.push_back(p);
  }
  return c;
}

}  // namespace omma::testing

#endif  // OMMA_TESTS_EVAL_EVAL_TEST_UTIL_H_
