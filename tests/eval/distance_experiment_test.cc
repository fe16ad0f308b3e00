#include "eval/distance_experiment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/eval/eval_test_util.h"

namespace omma {
namespace {

using testing::SmallTrueUnit;

DistanceExperimentConfig ShortConfig() {
  DistanceExperimentConfig config;
  config.eyes = {19, 7};  // the small unit's centre and a ring-2 eye
  config.first_m = 0.8;
  config.last_m = 3.2;
  config.step_m = 2.4;
  config.repeats = 12;
  return config;
}

const DistanceRow& Row(const std::vector<DistanceRow>& rows, int eye,
                       double distance_m, const std::string& method,
                       const std::string& calibration) {
  for (const DistanceRow& r : rows) {
    if (r.eye == eye && std::abs(r.distance_m - distance_m) < 1e-9 &&
        r.method == method && r.calibration == calibration) {
      return r;
    }
  }
  throw std::runtime_error("no such row");
}

// With the true calibration the error is the spot detector's noise only:
// far below the paper's per cent level, and predicted by the propagated
// covariance (3 sigma of 12 repeats has a spread of about 20 %, hence the
// wide band).
constexpr double kFloorErrorPct = 0.5;
constexpr double kPredictionBandLow = 0.4;
constexpr double kPredictionBandHigh = 2.5;

TEST(DistanceExperimentTest, TheTrueCalibrationIsTheFloorAndIsPredicted) {
  const CameraUnit truth = SmallTrueUnit();
  const std::vector<NamedCalibration> calibrations = {
      {"truth", CalibrationFromUnit(truth, "truth")}};
  const std::vector<DistanceRow> rows =
      RunDistanceExperiment(truth, calibrations, ShortConfig());
  ASSERT_EQ(rows.size(), 2u * 2u * 3u);
  for (const DistanceRow& r : rows) {
    SCOPED_TRACE(r.method + " eye " + std::to_string(r.eye) + " at " +
                 std::to_string(r.distance_m) + " m: " + r.failure);
    ASSERT_EQ(r.repeats, 12);
    EXPECT_LT(r.mean_error_pct, kFloorErrorPct);
    // limit error = 3 sigma of the repeats; predicted = 1 sigma.
    const double ratio = r.limit_error_pct / (3.0 * r.predicted_error_pct);
    EXPECT_GT(ratio, kPredictionBandLow);
    EXPECT_LT(ratio, kPredictionBandHigh);
  }
  // Errors grow with distance (parallax falls as 1/d).
  EXPECT_GT(Row(rows, 19, 3.2, "binocular", "truth").limit_error_pct,
            Row(rows, 19, 0.8, "binocular", "truth").limit_error_pct);
}

TEST(DistanceExperimentTest, AWrongCalibrationShowsASystematicError) {
  const CameraUnit truth = SmallTrueUnit();
  CameraUnit wrong = truth;
  // Shrink every eye's focal length by 0.5 %: every ray bends away from
  // the axis, the pairs' parallax reads differently, and the distance
  // carries a systematic error far above the repeats' spread.
  for (const Eye& eye : truth.eyes()) {
    wrong.mutable_eye(eye.id).intrinsics.mutable_parameters()[kFx] *= 0.995;
    wrong.mutable_eye(eye.id).intrinsics.mutable_parameters()[kFy] *= 0.995;
  }
  const std::vector<NamedCalibration> calibrations = {
      {"truth", CalibrationFromUnit(truth, "truth")},
      {"wrong", CalibrationFromUnit(wrong, "global")}};
  DistanceExperimentConfig config = ShortConfig();
  config.eyes = {19};
  const std::vector<DistanceRow> rows =
      RunDistanceExperiment(truth, calibrations, config);
  const DistanceRow& good = Row(rows, 19, 3.2, "nview", "truth");
  const DistanceRow& bad = Row(rows, 19, 3.2, "nview", "wrong");
  EXPECT_GT(bad.mean_error_pct, 5 * good.mean_error_pct);
  // Systematic: the mean error exceeds three sigma of the repeats.
  EXPECT_GT(bad.mean_error_pct, bad.limit_error_pct);
}

}  // namespace
}  // namespace omma
