#include "calib/global_ba.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "calib/views.h"
#include "eval/calibration_errors.h"
#include "tests/calib/simulated_case.h"

namespace omma {
namespace {

using testing::Simulate;
using testing::SimulatedCase;
using testing::SmallConfig;

GlobalSolverOptions FastOptions() {
  GlobalSolverOptions options;
  options.threads = 2;
  options.covariance = false;
  return options;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::vector<double> PairRotationErrors(const CalibrationErrors& e) {
  std::vector<double> v;
  for (const PairError& p : e.pairs) v.push_back(p.rotation_error_deg);
  return v;
}

std::vector<double> PairTranslationErrors(const CalibrationErrors& e) {
  std::vector<double> v;
  for (const PairError& p : e.pairs) v.push_back(p.translation_error_mm);
  return v;
}

// Without noise and without the prior's pull (the gauge held by the centre
// eye instead), the solution is the truth up to the solver's tolerances.
constexpr double kExactProjectionPx = 1e-3;
constexpr double kExactPairRotationDeg = 1e-5;
constexpr double kExactPairTranslationMm = 1e-4;
constexpr double kExactWarpMm = 1e-4;

TEST(GlobalBaTest, NoiseFreeCornersGiveTheTruthAndTheWarp) {
  SyntheticConfig config = SmallConfig();
  config.observations.noise_px = 0.0;
  config.realism.board_warp = {1.5, -0.8};
  const SimulatedCase c = Simulate(config);
  GlobalConfig global;
  global.shell_prior = false;
  const Calibration calibration =
      CalibrateGlobal(c.dataset, global, FastOptions());
  const CalibrationErrors errors =
      EvaluateCalibration(c.simulated.truth.unit, calibration);
  ASSERT_EQ(errors.eyes_calibrated, 19);
  for (const EyeError& eye : errors.eyes) {
    EXPECT_LT(eye.projection_error_px, kExactProjectionPx) << eye.id;
  }
  for (const PairError& pair : errors.pairs) {
    EXPECT_LT(pair.rotation_error_deg, kExactPairRotationDeg);
    EXPECT_LT(pair.translation_error_mm, kExactPairTranslationMm);
  }
  const auto& warp = calibration.solver["board_warp_mm"];
  EXPECT_NEAR(warp[0].get<double>(), 1.5, kExactWarpMm);
  EXPECT_NEAR(warp[1].get<double>(), -0.8, kExactWarpMm);
  // The gauge of this variant: the centre eye keeps its nominal pose.
  const PoseDifference centre =
      ComparePoses(calibration.unit.Layout().Eye(19).eye_from_rig,
                   calibration.unit.eye(19).eye_from_rig);
  EXPECT_EQ(centre.rotation_rad, 0.0);
  EXPECT_EQ(centre.translation_mm, 0.0);
  // Every loop of pairs closes: the pairs come from one rig.
  for (const LoopError& loop : errors.loops) {
    EXPECT_LT(loop.translation_closure_mm, 1e-9);
  }
}

// The shell prior fixes the gauge: the data are invariant under a rigid
// motion of the whole rig (eyes and boards), so at the optimum the prior's
// gradient along those motions vanishes. For translations that is
//   sum_i (c_i - R n_i) / sigma_p^2 = 0.
constexpr double kGaugeStationarityMm = 1e-6;

TEST(GlobalBaTest, TheShellPriorFixesTheGauge) {
  const SimulatedCase c = Simulate(SmallConfig());
  GlobalSolverOptions options = FastOptions();
  options.covariance = true;
  const Calibration calibration =
      CalibrateGlobal(c.dataset, GlobalConfig{}, options);
  const ShellLayout& layout = calibration.unit.Layout();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eye& eye : calibration.unit.eyes()) {
    sum +=
        eye.eye_from_rig.InverseTranslation() - layout.Eye(eye.id).position_mm;
  }
  EXPECT_LT((sum / calibration.unit.EyeCount()).norm(), kGaugeStationarityMm);
  // Full rank: every eye has finite standard deviations, its position
  // within the prior's 0.2 mm.
  for (const EyeCalibration& eye : calibration.eyes) {
    ASSERT_TRUE(eye.uncertainty.has_value()) << eye.id;
    for (double s : eye.uncertainty->position_mm) {
      EXPECT_GT(s, 0.0);
      EXPECT_LE(s, 0.2 + 1e-9);
    }
    EXPECT_GT(eye.uncertainty->intrinsics[kFx], 0.0);
  }
}

// Final reprojection RMS against the noise floor
// sigma * sqrt(1 - parameters / residuals) (issue 4: within 2 %).
constexpr double kNoiseFloorTolerance = 0.02;

TEST(GlobalBaTest, ReprojectionRmsIsAtTheNoiseFloor) {
  const SimulatedCase c = Simulate(SmallConfig());
  const Calibration calibration =
      CalibrateGlobal(c.dataset, GlobalConfig{}, FastOptions());
  const double residuals = calibration.solver["corner_residuals"].get<double>();
  const double parameters = calibration.solver["parameters"].get<double>();
  const double floor = c.simulated.config.observations.noise_px *
                       std::sqrt(1.0 - parameters / residuals);
  EXPECT_NEAR(calibration.ReprojectionRms() / floor, 1.0, kNoiseFloorTolerance);
}

// Gross outliers (2 % of the corners, 3 to 20 px) are rejected and barely
// change the result (issue 4: errors grow by at most 10 %).
constexpr double kOutlierErrorGrowth = 1.10;

TEST(GlobalBaTest, GrossOutliersAreRejected) {
  SyntheticConfig config = SmallConfig();
  const SimulatedCase clean = Simulate(config);
  config.observations.outlier_fraction = 0.02;
  const SimulatedCase dirty = Simulate(config);
  const Calibration a =
      CalibrateGlobal(clean.dataset, GlobalConfig{}, FastOptions());
  const Calibration b =
      CalibrateGlobal(dirty.dataset, GlobalConfig{}, FastOptions());
  const int injected =
      static_cast<int>(dirty.simulated.simulated.outlier_rows.size());
  const int rejected = b.solver["corners_rejected"].get<int>();
  EXPECT_GE(rejected, injected * 95 / 100);
  EXPECT_LE(rejected, injected * 105 / 100 + 10);
  const CalibrationErrors ea =
      EvaluateCalibration(clean.simulated.truth.unit, a);
  const CalibrationErrors eb =
      EvaluateCalibration(dirty.simulated.truth.unit, b);
  EXPECT_LE(Median(PairRotationErrors(eb)),
            kOutlierErrorGrowth * Median(PairRotationErrors(ea)));
  EXPECT_LE(Median(PairTranslationErrors(eb)),
            kOutlierErrorGrowth * Median(PairTranslationErrors(ea)));
}

TEST(GlobalBaTest, FixedIntrinsicsKeepZhangsValues) {
  const SimulatedCase c = Simulate(SmallConfig());
  GlobalConfig global;
  global.fix_intrinsics = true;
  global.init_intrinsics_from_zhang = true;
  const Calibration calibration =
      CalibrateGlobal(c.dataset, global, FastOptions());
  EXPECT_EQ(calibration.method, "global/fixed-intrinsics");
  ZhangPairsOptions zhang;
  const ViewIndex index(c.dataset.board, c.dataset.observations, 19);
  const EyeZhangResult eye7 = CalibrateEyeZhang(
      index,
      CameraUnit::Nominal(
          c.dataset.manifest.shell, c.dataset.manifest.sensor,
          NominalFocalPx(c.dataset.manifest.shell, c.dataset.manifest.sensor))
          .eye(7),
      zhang);
  EXPECT_EQ(calibration.unit.eye(7).intrinsics.parameters(),
            eye7.intrinsics.parameters());
}

TEST(GlobalBaTest, AnUnconvergedSolveIsAnErrorThatSaysWhy) {
  const SimulatedCase c = Simulate(SmallConfig());
  GlobalSolverOptions options = FastOptions();
  options.max_iterations = 1;
  try {
    CalibrateGlobal(c.dataset, GlobalConfig{}, options);
    FAIL() << "one iteration converged";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("did not converge"), std::string::npos)
        << e.what();
  }
}

TEST(GlobalBaTest, BadConfigIsRejected) {
  GlobalConfig config;
  config.position_sigma_mm = 0.0;
  EXPECT_THROW(config.Check(), std::invalid_argument);
  GlobalSolverOptions options;
  options.threads = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace omma
