#include "eval/distance_experiment.h"

#include <gtest/gtest.h>

#include <algorithm>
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
// Issue 6: measured and predicted errors agree within a factor 1.5. Over
// 2 eyes x 12 repeats per distance and method the pooled z_rms (signed
// error / predicted sigma) is 1 within its sampling spread (about 15 %).
constexpr double kAgreementFactor = 1.5;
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
  for (const ConsistencyRow& c : PredictionConsistency(rows)) {
    EXPECT_EQ(c.measurements, 24);
    EXPECT_TRUE(c.Agrees(kAgreementFactor))
        << c.method << " at " << c.distance_m << " m: z_rms " << c.z_rms;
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

// The consistency statistic itself: signed errors of exactly +-2 predicted
// sigmas give z_rms = 2; rows without a prediction are left out.
TEST(DistanceExperimentTest, ConsistencyPoolsSignedErrorsOverPredictedSigmas) {
  std::vector<DistanceRow> rows(3);
  for (int k = 0; k < 3; ++k) {
    rows[k].eye = k + 1;
    rows[k].distance_m = 3.2;
    rows[k].method = "nview";
    rows[k].calibration = "global";
    rows[k].predicted_error_pct = 0.1 * (k + 1);
    rows[k].signed_errors_pct = {0.2 * (k + 1), -0.2 * (k + 1)};
  }
  rows[2].predicted_error_pct = 0.0;  // no prediction: not counted
  const std::vector<ConsistencyRow> consistency = PredictionConsistency(rows);
  ASSERT_EQ(consistency.size(), 1u);
  EXPECT_EQ(consistency[0].eyes, 2);
  EXPECT_EQ(consistency[0].measurements, 4);
  EXPECT_NEAR(consistency[0].z_rms, 2.0, 1e-12);
  EXPECT_FALSE(consistency[0].Agrees(1.5));
}

TEST(DistanceExperimentTest, EyesWithCompleteUnitsHaveTheirRhombus) {
  const CameraUnit truth = SmallTrueUnit();
  const std::vector<int> eyes = EyesWithCompleteUnits(truth);
  EXPECT_FALSE(eyes.empty());
  // The small unit's centre and inner ring always have one.
  for (int id = 1; id <= 6; ++id) {
    EXPECT_NE(std::find(eyes.begin(), eyes.end(), id), eyes.end()) << id;
  }
  EXPECT_NE(std::find(eyes.begin(), eyes.end(), 19), eyes.end());
  for (int id : eyes) {
    // The spot of each lies inside four discs: the experiment runs.
    DistanceExperimentConfig config = ShortConfig();
    config.eyes = {id};
    config.repeats = 1;
    config.step_m = 10.0;  // 0.8 m only
    const std::vector<DistanceRow> rows = RunDistanceExperiment(
        truth, {{"truth", CalibrationFromUnit(truth, "truth")}}, config);
    for (const DistanceRow& r : rows) {
      EXPECT_EQ(r.repeats, 1) << "eye " << id << ": " << r.failure;
    }
  }
}

// The (eye, distance) items are seeded by themselves: the rows, their order
// and every figure are the same on one worker and on three.
TEST(DistanceExperimentTest, RowsDoNotDependOnTheThreadCount) {
  const CameraUnit truth = SmallTrueUnit();
  const std::vector<NamedCalibration> calibrations = {
      {"truth", CalibrationFromUnit(truth, "truth")}};
  DistanceExperimentConfig config = ShortConfig();
  config.repeats = 2;
  config.threads = 1;
  const std::vector<DistanceRow> one =
      RunDistanceExperiment(truth, calibrations, config);
  config.threads = 3;
  const std::vector<DistanceRow> three =
      RunDistanceExperiment(truth, calibrations, config);
  ASSERT_EQ(one.size(), three.size());
  for (size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].eye, three[i].eye) << i;
    EXPECT_EQ(one[i].distance_m, three[i].distance_m) << i;
    EXPECT_EQ(one[i].method, three[i].method) << i;
    EXPECT_EQ(one[i].signed_errors_pct, three[i].signed_errors_pct) << i;
    EXPECT_EQ(one[i].predicted_error_pct, three[i].predicted_error_pct) << i;
  }
}

}  // namespace
}  // namespace omma
