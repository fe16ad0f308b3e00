// omma plan on the small unit: the predicted information agrees with the
// global calibration's own covariance, a planned set beats the default set
// of the same size (predicted and measured against truth), and plan files
// round-trip into the simulator.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "calib/global_ba.h"
#include "datasets-synthetic/capture_plan.h"
#include "eval/distance_experiment.h"
#include "eval/inspection.h"
#include "plan/calibration_planner.h"
#include "plan/capture_sheet.h"
#include "tests/calib/simulated_case.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

using testing::Simulate;
using testing::SimulatedCase;
using testing::SmallConfig;

constexpr double kTargetM = 10.0;
// The plan's prediction against the calibration's own covariance (both
// first-order propagations of the same normal matrix, at the nominal unit
// and at the solution): they differ by the linearisation point, the
// variance factor and the estimated prior scale.
constexpr double kPredictionAgreement = 1.3;
// A planned set must be clearly better than the default one.
constexpr double kPredictedGain = 1.5;

const SimulatedCase& Default() {
  static const SimulatedCase c = Simulate(SmallConfig());
  return c;
}

Calibration Calibrate(const Dataset& dataset) {
  GlobalSolverOptions options;
  options.threads = 2;
  return CalibrateGlobal(dataset, GlobalConfig{}, options);
}

PlannerOptions SmallOptions(int exposures) {
  PlannerOptions options;
  options.target_m = kTargetM;
  options.max_exposures = exposures;
  options.curve_distances_m = {1.0, 3.2, 10.0, 20.0};
  return options;
}

int DistanceIndex(const PredictedRange& range, double m) {
  for (size_t k = 0; k < range.distances_m.size(); ++k) {
    if (std::abs(range.distances_m[k] - m) < 1e-9) return static_cast<int>(k);
  }
  return -1;
}

// Pooled RMS (%) of the n-view signed errors at `m` over every eye.
double MeasuredRms(const CameraUnit& truth, const Calibration& calibration,
                   double m) {
  DistanceExperimentConfig config;
  config.eyes = EyesWithCompleteUnits(truth);
  config.first_m = m;
  config.last_m = m;
  config.step_m = 1.0;
  config.repeats = 1;
  const std::vector<DistanceRow> rows =
      RunDistanceExperiment(truth, {{"c", calibration}}, config);
  double sum = 0.0;
  int count = 0;
  for (const DistanceRow& r : rows) {
    if (r.method != "nview" || r.signed_errors_pct.empty()) continue;
    sum += r.signed_errors_pct[0] * r.signed_errors_pct[0];
    ++count;
  }
  EXPECT_GT(count, 0);
  return std::sqrt(sum / count);
}

std::vector<Pose> Poses(const std::vector<PlannedExposure>& exposures) {
  std::vector<Pose> poses;
  for (const PlannedExposure& e : exposures) poses.push_back(e.rig_from_board);
  return poses;
}

TEST(PlanTest, PredictionAgreesWithTheCalibrationsCovariance) {
  const SimulatedCase& c = Default();
  const UnitDesign& design = c.simulated.design;
  const PredictedRange predicted = PredictRange(
      design, c.simulated.board, Poses(c.simulated.truth.exposures),
      SmallOptions(1), "default");
  InspectionOptions inspect;
  inspect.cross_validation = false;
  inspect.error_distances_m = predicted.distances_m;
  const Inspection inspection =
      InspectCalibration(c.dataset, Calibrate(c.dataset), inspect);
  const PooledErrorCurve* nview = nullptr;
  for (const PooledErrorCurve& p : inspection.pooled_error) {
    if (p.method == "nview") nview = &p;
  }
  ASSERT_NE(nview, nullptr);
  for (double m : {3.2, 10.0}) {
    const int k = DistanceIndex(predicted, m);
    const double ratio = predicted.median_pct[k] / nview->median_error_pct[k];
    std::printf("at %.1f m: plan's prediction %.3f %%, calibration's %.3f %%\n",
                m, predicted.median_pct[k], nview->median_error_pct[k]);
    EXPECT_LT(ratio, kPredictionAgreement) << m << " m";
    EXPECT_GT(ratio, 1.0 / kPredictionAgreement) << m << " m";
  }
}

TEST(PlanTest, APlannedSetBeatsTheDefaultSetOfTheSameSize) {
  const SimulatedCase& c = Default();
  const std::vector<PlannedExposure>& default_set = c.simulated.truth.exposures;
  const int exposures = static_cast<int>(default_set.size());
  const PlannerResult result =
      PlanCalibration(c.simulated.design, c.simulated.board,
                      SmallOptions(exposures), &default_set, "default");
  ASSERT_EQ(static_cast<int>(result.plan.poses.size()), exposures);
  ASSERT_TRUE(result.compared);
  const int k = DistanceIndex(result.planned, kTargetM);
  const double planned = result.planned.rms_pct[k];
  const double compared = result.compared->rms_pct[k];
  EXPECT_LT(kPredictedGain * planned, compared);

  // Measured against truth: the same unit and noise, the planned poses.
  const ScopedTestDir folder;
  const std::string file = folder.File("plan.json");
  WriteCapturePlan(file, result.plan);
  const CapturePlan read = ReadCapturePlan(file);
  ASSERT_EQ(read.poses.size(), result.plan.poses.size());
  SimulatedCase planned_case;
  planned_case.simulated = SimulateDataset(SmallConfig(), nullptr, &read, file);
  planned_case.dataset = Default().dataset;
  planned_case.dataset.manifest = planned_case.simulated.manifest;
  planned_case.dataset.observations =
      planned_case.simulated.simulated.observations;
  ASSERT_EQ(planned_case.simulated.truth.exposures.size(),
            result.plan.poses.size());
  // Same config: the same true unit.
  EXPECT_EQ(planned_case.truth().eye(1).intrinsics.parameters(),
            c.truth().eye(1).intrinsics.parameters());
  const double measured_default =
      MeasuredRms(c.truth(), Calibrate(c.dataset), kTargetM);
  const double measured_planned =
      MeasuredRms(c.truth(), Calibrate(planned_case.dataset), kTargetM);
  std::printf(
      "at %.0f m, %d exposures: predicted RMS %.3f %% (planned) against "
      "%.3f %% (default), measured %.3f %% against %.3f %%\n",
      kTargetM, exposures, planned, compared, measured_planned,
      measured_default);
  EXPECT_LT(measured_planned, measured_default)
      << "predicted " << planned << " against " << compared << " %";
  const std::string sheet = CaptureSheetHtml(
      result, c.simulated.design, c.simulated.board, SmallOptions(exposures));
  EXPECT_NE(sheet.find("<svg"), std::string::npos);
}

TEST(PlanTest, APlanForAnotherBoardIsRefusedByName) {
  CapturePlan plan;
  plan.board_rows = 10;
  plan.board_cols = 10;
  plan.board_pitch_mm = 30.0;
  CapturePose pose;
  pose.order = 1;
  plan.poses.push_back(pose);
  try {
    SimulateDataset(SmallConfig(), nullptr, &plan, "other.json");
    FAIL() << "expected a FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("other.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("board"), std::string::npos);
  }
}

}  // namespace
}  // namespace omma
