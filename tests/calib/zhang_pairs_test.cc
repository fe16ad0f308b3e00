#include "calib/zhang_pairs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "eval/calibration_errors.h"
#include "model/file_io.h"
#include "tests/calib/simulated_case.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

using testing::Simulate;
using testing::SimulatedCase;
using testing::SmallConfig;

ZhangPairsOptions TestOptions() {
  ZhangPairsOptions options;
  options.threads = 2;
  return options;
}

// Noise-free corners (passed to OpenCV as float32, about 1e-5 px). The
// five distortion coefficients are nearly degenerate over a 7 degree half
// field (k1, k2, k3 and f trade off; k3 wanders by ~100 while the
// projection stays put), so exactness is asserted on projections and
// poses, not on coefficients, at OpenCV's convergence floor in that valley
// (measured: 0.022 px, 0.0012 deg, 0.044 mm), two orders below the errors
// with 0.25 px noise (about 6 px, 0.4 deg and 8 mm).
constexpr double kExactProjectionPx = 0.05;
constexpr double kExactPairRotationDeg = 5e-3;
constexpr double kExactPairTranslationMm = 0.1;
constexpr double kExactRmsPx = 2e-3;

// For every registered lens model: true eyes of that model, calibrated in
// it (a model OpenCV cannot calibrate is refused by name).
class ZhangPairsLensModelTest : public ::testing::TestWithParam<LensModelId> {};

TEST_P(ZhangPairsLensModelTest, NoiseFreeCornersGiveTheTruth) {
  SyntheticConfig config = testing::SmallConfigWithTrueLens(GetParam());
  config.observations.noise_px = 0.0;
  const SimulatedCase c = Simulate(config);
  ZhangPairsOptions options = TestOptions();
  options.lens_model = GetParam();
  const Calibration calibration = CalibrateZhangPairs(c.dataset, options);
  ASSERT_EQ(calibration.CalibratedEyeCount(), 19);
  ASSERT_EQ(calibration.CalibratedPairCount(), 42);
  EXPECT_EQ(RecordedZhangPairsOptions(calibration).lens_model, GetParam());
  const CalibrationErrors errors =
      EvaluateCalibration(c.simulated.truth.unit, calibration);
  for (const EyeError& eye : errors.eyes) {
    EXPECT_LT(eye.projection_error_px, kExactProjectionPx) << "eye " << eye.id;
    EXPECT_LT(eye.rms_px, kExactRmsPx) << "eye " << eye.id;
  }
  for (const PairError& pair : errors.pairs) {
    EXPECT_LT(pair.rotation_error_deg, kExactPairRotationDeg)
        << pair.first << "-" << pair.second;
    EXPECT_LT(pair.translation_error_mm, kExactPairTranslationMm)
        << pair.first << "-" << pair.second;
  }
}

// Only opencv5: OpenCV's own calibrations of the richer models do not
// recover noise-free truth over the 7 degree half field (measured on this
// unit: opencv8 pair translations off by up to 578 mm, opencv12 eye
// projections by up to 5 px, cv::fisheye::calibrate's eyes by up to 3 px),
// because they have no way to hold the undetermined terms; the global
// method (GlobalBaLensModelTest) covers every model.
INSTANTIATE_TEST_SUITE_P(OpenCv5, ZhangPairsLensModelTest,
                         ::testing::Values(LensModelId::Of<OpenCv5Lens>()),
                         testing::LensModelTestName());

// cv::fisheye::stereoCalibrate needs the same number of points in every
// view; the pairs' common corners differ from view to view, and before the
// views were equalised every pair of a kb4 calibration failed. Noise-free,
// every pair now calibrates, its rotation within kFisheyePairRotationDeg
// (measured: median 0.038, max 0.069 deg; the eyes' own fisheye fits limit
// it, see above).
constexpr double kFisheyePairRotationDeg = 0.15;

TEST(ZhangPairsTest, FisheyePairsCalibrateOnViewsOfDifferentSizes) {
  const LensModelId kb4 = LensModelId::Of<Kb4Lens>();
  SyntheticConfig config = testing::SmallConfigWithTrueLens(kb4);
  config.observations.noise_px = 0.0;
  const SimulatedCase c = Simulate(config);
  ZhangPairsOptions options = TestOptions();
  options.lens_model = kb4;
  const Calibration calibration = CalibrateZhangPairs(c.dataset, options);
  ASSERT_EQ(calibration.CalibratedEyeCount(), 19);
  ASSERT_EQ(calibration.CalibratedPairCount(), 42);
  const CalibrationErrors errors =
      EvaluateCalibration(c.simulated.truth.unit, calibration);
  for (const PairError& pair : errors.pairs) {
    EXPECT_LT(pair.rotation_error_deg, kFisheyePairRotationDeg)
        << pair.first << "-" << pair.second;
  }
}

// Tolerances from the Monte Carlo of docs/validation.md
// (scripts/monte-carlo-calibrate datasets-synthetic/configs/small.json
// zhang-pairs 20): the largest per-run median and per-run maximum over 20
// seeds, plus 10 %. The test runs the config's own seed.
constexpr double kProjectionMedianPx = 11.0;   // MC: 10.02
constexpr double kProjectionMaxPx = 31.0;      // MC: 28.18
constexpr double kFxMedianRelative = 5.8e-3;   // MC: 5.24e-3
constexpr double kFxMaxRelative = 2.4e-2;      // MC: 2.16e-2
constexpr double kRotationMedianDeg = 0.57;    // MC: 0.515
constexpr double kRotationMaxDeg = 1.45;       // MC: 1.31
constexpr double kTranslationMedianMm = 13.5;  // MC: 12.3
constexpr double kTranslationMaxMm = 60.0;     // MC: 53.9
// The paper: inner eyes mostly below 0.25 px, outer about 0.3 px; issue 3:
// every eye between 0.2 and 0.3 px at 0.25 px noise (MC: 0.233-0.257).
constexpr double kMinEyeRmsPx = 0.2;
constexpr double kMaxEyeRmsPx = 0.3;

TEST(ZhangPairsTest, RecoversTheTruthWithinTheMonteCarloSpread) {
  const SimulatedCase c = Simulate(SmallConfig());
  const Calibration calibration = CalibrateZhangPairs(c.dataset, TestOptions());
  ASSERT_EQ(calibration.CalibratedEyeCount(), 19);
  ASSERT_EQ(calibration.CalibratedPairCount(), 42);
  const CalibrationErrors errors = EvaluateCalibration(c.truth(), calibration);
  for (const EyeError& eye : errors.eyes) {
    EXPECT_GE(eye.rms_px, kMinEyeRmsPx) << "eye " << eye.id;
    EXPECT_LE(eye.rms_px, kMaxEyeRmsPx) << "eye " << eye.id;
  }
  EXPECT_LE(errors.projection_error_px.median, kProjectionMedianPx);
  EXPECT_LE(errors.projection_error_px.max, kProjectionMaxPx);
  EXPECT_LE(errors.fx_relative_error.median, kFxMedianRelative);
  EXPECT_LE(errors.fx_relative_error.max, kFxMaxRelative);
  EXPECT_LE(errors.pair_rotation_error_deg.median, kRotationMedianDeg);
  EXPECT_LE(errors.pair_rotation_error_deg.max, kRotationMaxDeg);
  EXPECT_LE(errors.pair_translation_error_mm.median, kTranslationMedianMm);
  EXPECT_LE(errors.pair_translation_error_mm.max, kTranslationMaxMm);
}

TEST(ZhangPairsTest, AnEyeWithTooFewViewsIsNamed) {
  SimulatedCase c = Simulate(SmallConfig());
  // Keep eye 5's observations in two exposures only.
  std::vector<int> kept_exposures;
  std::vector<Observation> observations;
  for (const Observation& o : c.dataset.observations) {
    if (o.eye == 5) {
      if (std::find(kept_exposures.begin(), kept_exposures.end(), o.exposure) ==
          kept_exposures.end()) {
        if (kept_exposures.size() == 2) continue;
        kept_exposures.push_back(o.exposure);
      }
    }
    observations.push_back(o);
  }
  c.dataset.observations = observations;
  const Calibration calibration = CalibrateZhangPairs(c.dataset, TestOptions());
  EXPECT_FALSE(calibration.eye(5).calibrated);
  EXPECT_NE(calibration.eye(5).failure.find("views with >= 50 whole markers"),
            std::string::npos)
      << calibration.eye(5).failure;
  EXPECT_EQ(calibration.CalibratedEyeCount(), 18);
  // Its pairs cannot be calibrated either, and say why.
  for (int neighbour : calibration.unit.Layout().Eye(5).neighbours) {
    const PairCalibration* pair = calibration.FindPair(5, neighbour);
    ASSERT_NE(pair, nullptr);
    EXPECT_FALSE(pair->calibrated);
    EXPECT_NE(pair->failure.find("eye 5 is not calibrated"), std::string::npos);
  }
}

TEST(ZhangPairsTest, APairWithoutCommonViewsIsNamed) {
  SimulatedCase c = Simulate(SmallConfig());
  // Remove eye 2's corners from every exposure in which eye 1 has some.
  std::vector<char> seen_by_1(c.dataset.manifest.exposures, 0);
  for (const Observation& o : c.dataset.observations) {
    if (o.eye == 1) seen_by_1[o.exposure] = 1;
  }
  std::vector<Observation> observations;
  for (const Observation& o : c.dataset.observations) {
    if (o.eye == 2 && seen_by_1[o.exposure]) continue;
    observations.push_back(o);
  }
  c.dataset.observations = observations;
  const Calibration calibration = CalibrateZhangPairs(c.dataset, TestOptions());
  const PairCalibration* pair = calibration.FindPair(1, 2);
  ASSERT_NE(pair, nullptr);
  if (calibration.eye(2).calibrated) {
    EXPECT_FALSE(pair->calibrated);
    EXPECT_NE(pair->failure.find("no exposure in which both eyes see"),
              std::string::npos)
        << pair->failure;
  } else {
    EXPECT_FALSE(pair->calibrated);
  }
}

// Held terms are OpenCV's CALIB_FIX_* flags from a zero start: exactly
// zero in every eye.
TEST(ZhangPairsTest, HeldDistortionTermsStayZero) {
  const SimulatedCase c = Simulate(SmallConfig());
  ZhangPairsOptions options = TestOptions();
  options.lens_model = LensModelId::Of<OpenCv8Lens>();
  options.fixed_distortion = {"k4", "k6", "k5"};
  const Calibration calibration = CalibrateZhangPairs(c.dataset, options);
  ASSERT_EQ(calibration.CalibratedEyeCount(), 19);
  for (int id = 1; id <= 19; ++id) {
    const EyeIntrinsics& eye = calibration.unit.eye(id).intrinsics;
    for (int k = kK4; k <= kK6; ++k) EXPECT_EQ(eye.parameters()[k], 0.0) << id;
    EXPECT_NE(eye.parameters()[kK1], 0.0) << id;
  }
  EXPECT_EQ(calibration.CalibratedPairCount(), 42);
  EXPECT_EQ(RecordedZhangPairsOptions(calibration).fixed_distortion.size(), 3u);
}

TEST(ZhangPairsTest, BadOptionsAreRejected) {
  ZhangPairsOptions options;
  options.min_views_per_eye = 2;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  // Held terms: the model's, and subsets OpenCV can hold.
  const auto message = [](ZhangPairsOptions o) -> std::string {
    try {
      o.Check();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  ZhangPairsOptions held;
  held.fixed_distortion = {"k4"};  // opencv5 has no k4
  EXPECT_TRUE(Contains(message(held), "fixed_distortion")) << message(held);
  EXPECT_TRUE(Contains(message(held), "k1 k2 p1 p2 k3")) << message(held);
  held.fixed_distortion = {"p1"};
  EXPECT_TRUE(Contains(message(held), "CALIB_FIX_TANGENT_DIST"))
      << message(held);
  held.fixed_distortion = {"p2", "p1", "k3"};
  EXPECT_EQ(message(held), "");
}

}  // namespace
}  // namespace omma
