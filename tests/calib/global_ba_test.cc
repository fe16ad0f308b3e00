#include "calib/global_ba.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <random>
#include <string>

#include "calib/views.h"
#include "eval/calibration_errors.h"
#include "measure/pair_disparity.h"
#include "model/far_field.h"
#include "model/statistics.h"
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

// The truth-based tests run for every registered lens model: the true
// eyes are of that model (realism.true_lens_model) and the solve estimates
// it.
class GlobalBaLensModelTest : public ::testing::TestWithParam<LensModelId> {};

// Every model from the defaults: no term held by hand. The terms the
// 7 degree half field does not determine (OpenCV's rational k4..k6) are
// the staged solve's to hold (docs/calibration.md, "Staged solves").
GlobalConfig ConfigFor(LensModelId model) {
  GlobalConfig config;
  config.lens_model = model;
  return config;
}

// The noise-free solve's iteration limit (see below).
constexpr int kNoiseFreeIterations = 500;

// Noise-free corners are solved by Levenberg-Marquardt. Over the 7 degree
// half field opencv12's s1..s4 nearly repeat the decentring terms and the
// principal point (x: p2 (r^2 + 2 x^2) + s1 r^2 + s2 r^4, y alike), a
// direction below the 1e-8 relative regularisation of Ceres' dogleg: with
// it the noise-free cost creeps (2.6e-4 after 500 iterations, each step
// lowering it by 1e-7) and never meets the relative function tolerance,
// while LM's damping shrinks away (opencv12 converges in about 6 s). With
// noise the dogleg converges too (the noise-floor test below).
TEST_P(GlobalBaLensModelTest, NoiseFreeCornersGiveTheTruthAndTheWarp) {
  SyntheticConfig config = testing::SmallConfigWithTrueLens(GetParam());
  config.observations.noise_px = 0.0;
  config.realism.board_warp = {1.5, -0.8};
  const SimulatedCase c = Simulate(config);
  GlobalConfig global = ConfigFor(GetParam());
  global.shell_prior = false;
  GlobalSolverOptions options = FastOptions();
  options.max_iterations = kNoiseFreeIterations;
  options.dogleg = false;
  const Calibration calibration = CalibrateGlobal(c.dataset, global, options);
  EXPECT_EQ(RecordedGlobalOptions(calibration).problem.lens_model, GetParam());
  EXPECT_EQ(calibration.unit.eye(1).intrinsics.model(), GetParam());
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
  EXPECT_NEAR(calibration.board_warp.sag_x_mm, 1.5, kExactWarpMm);
  EXPECT_NEAR(calibration.board_warp.sag_y_mm, -0.8, kExactWarpMm);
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

// Final reprojection RMS against the noise floor
// sigma * sqrt(1 - parameters / residuals) (issue 4: within 2 %).
constexpr double kNoiseFloorTolerance = 0.02;

TEST_P(GlobalBaLensModelTest, ReprojectionRmsIsAtTheNoiseFloor) {
  const SimulatedCase c =
      Simulate(testing::SmallConfigWithTrueLens(GetParam()));
  const GlobalConfig global = ConfigFor(GetParam());
  const Calibration calibration =
      CalibrateGlobal(c.dataset, global, FastOptions());
  const GlobalSummary summary = RecordedGlobalSummary(calibration);
  const double residuals = summary.corner_residuals;
  const double parameters = summary.parameters;
  const double floor = c.simulated.config.observations.noise_px *
                       std::sqrt(1.0 - parameters / residuals);
  EXPECT_NEAR(calibration.ReprojectionRms() / floor, 1.0, kNoiseFloorTolerance);
}

INSTANTIATE_TEST_SUITE_P(EveryLensModel, GlobalBaLensModelTest,
                         ::testing::ValuesIn(LensModelId::All()),
                         testing::LensModelTestName());

// The richer-model case (docs/calibration.md, "Choosing a lens model"):
// true eyes with thin-prism terms of 1 sigma `kThinPrismSigma`. opencv5
// cannot absorb them over the 7 degree half field: its RMS stays above the
// noise floor by more than kUnmodelledRmsExcess (measured 1.08 x), and its
// pairs carry a systematic disparity error; opencv12 (its thin prism; the
// rational terms held at zero by the staged solve) reaches the floor
// within kNoiseFloorTolerance and removes most of the disparity error
// (measured: median at 5 m 0.23 -> 0.08 px, scripts/lens-model-study).
constexpr double kThinPrismSigma = 0.05;
constexpr double kUnmodelledRmsExcess = 0.04;
constexpr double kDisparityBiasReduction = 0.6;

double NoiseFloorRatio(const SimulatedCase& c, const Calibration& calibration) {
  const GlobalSummary summary = RecordedGlobalSummary(calibration);
  const double residuals = summary.corner_residuals;
  const double parameters = summary.parameters;
  return calibration.ReprojectionRms() /
         (c.simulated.config.observations.noise_px *
          std::sqrt(1.0 - parameters / residuals));
}

TEST(GlobalBaTest, ThinPrismDistortionNeedsOpenCv12) {
  SyntheticConfig config = SmallConfig();
  config.realism.thin_prism_sigma = kThinPrismSigma;
  const SimulatedCase c = Simulate(config);
  // Both from the defaults: opencv12's rational terms, which the 7 degree
  // half field does not determine, are held by the staged solve.
  const Calibration five = CalibrateGlobal(
      c.dataset, ConfigFor(LensModelId::Of<OpenCv5Lens>()), FastOptions());
  const Calibration twelve = CalibrateGlobal(
      c.dataset, ConfigFor(LensModelId::Of<OpenCv12Lens>()), FastOptions());
  EXPECT_EQ(RecordedGlobalSummary(twelve).held_distortion,
            std::vector<std::string>({"k4", "k5", "k6"}));
  EXPECT_GT(NoiseFloorRatio(c, five), 1.0 + kUnmodelledRmsExcess);
  EXPECT_NEAR(NoiseFloorRatio(c, twelve), 1.0, kNoiseFloorTolerance);
  const double five_disparity =
      EvaluateCalibration(c.truth(), five).pair_disparity_error_5m_px.median;
  const double twelve_disparity =
      EvaluateCalibration(c.truth(), twelve).pair_disparity_error_5m_px.median;
  EXPECT_LT(twelve_disparity, kDisparityBiasReduction * five_disparity);
}

// A registered model that needs a hidden flag is not registered: every
// model calibrates the thin-prism unit from the default options (before
// the staged solve opencv8 and opencv12 stopped at the iteration limit),
// and to its own optimum: the RMS of a solve with the rational terms held
// by hand (the staged solve's choice here) within kDefaultsToOptimum, and
// for opencv12, which nests the true eyes, the noise floor.
constexpr double kDefaultsToOptimum = 0.02;

TEST(GlobalBaTest, EveryLensModelCalibratesFromTheDefaults) {
  SyntheticConfig config = SmallConfig();
  config.shell.rings = 1;
  config.realism.thin_prism_sigma = kThinPrismSigma;
  const SimulatedCase c = Simulate(config);
  for (const LensModelId& model : LensModelId::All()) {
    Calibration calibration;
    ASSERT_NO_THROW(calibration = CalibrateGlobal(c.dataset, ConfigFor(model),
                                                  FastOptions()))
        << model.name();
    GlobalConfig by_hand = ConfigFor(model);
    for (int k : model.RationalIndices()) {
      by_hand.fixed_distortion.push_back(model.parameter_name(k));
    }
    GlobalSolverOptions patient = FastOptions();
    patient.max_iterations = kNoiseFreeIterations;
    const Calibration optimum = CalibrateGlobal(c.dataset, by_hand, patient);
    EXPECT_NEAR(calibration.ReprojectionRms() / optimum.ReprojectionRms(), 1.0,
                kDefaultsToOptimum)
        << model.name();
    if (model == LensModelId::Of<OpenCv12Lens>()) {
      EXPECT_NEAR(NoiseFloorRatio(c, calibration), 1.0, kDefaultsToOptimum);
    }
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

// The cross-covariances carry what the eyes' own covariances cannot: the
// relative pose of two neighbours. For the relative rotation w_b - w_a and
// the relative position c_b - c_a of every adjacent pair of the small unit,
// the errors against the truth divided by the sigma predicted from the
// joint covariance, Var(x_b - x_a) = C_aa + C_bb - C_ab - C_ba, have an RMS
// near 1 (42 pairs x 3 axes each, correlated: a wide band). Taking the eyes
// as independent overstates the relative-rotation sigma several times (the
// shared boards tie neighbouring eyes' orientations together).
constexpr double kMinRelativeZRms = 0.6;
constexpr double kMaxRelativeZRms = 1.6;
constexpr double kMinRotationIndependenceOverstatement = 2.0;

// Rotation vector (rig frame) that carries the true rig_from_eye to the
// estimate: the convention of EyeUncertainty's rotation.
Eigen::Vector3d RigRotationError(const Eye& estimate, const Eye& truth) {
  const Eigen::AngleAxisd d(estimate.eye_from_rig.Inverse().rotation() *
                            truth.eye_from_rig.Inverse().rotation().inverse());
  return d.angle() * d.axis();
}

struct RelativeZ {
  double z_rms = 0.0;
  double independence_overstatement = 0.0;  // mean sigma_own / sigma_joint
};

RelativeZ RelativeErrorZ(const Calibration& calibration,
                         const CameraUnit& truth, int first_parameter) {
  double z_squares = 0.0, overstatement_sum = 0.0;
  int components = 0;
  for (const auto& [a, b] : calibration.unit.Layout().AdjacentPairs()) {
    const Eye& ea = calibration.unit.eye(a);
    const Eye& eb = calibration.unit.eye(b);
    const Eigen::Vector3d error =
        first_parameter == 9
            ? Eigen::Vector3d(RigRotationError(eb, truth.eye(b)) -
                              RigRotationError(ea, truth.eye(a)))
            : Eigen::Vector3d((eb.eye_from_rig.InverseTranslation() -
                               ea.eye_from_rig.InverseTranslation()) -
                              (truth.eye(b).eye_from_rig.InverseTranslation() -
                               truth.eye(a).eye_from_rig.InverseTranslation()));
    for (int k = 0; k < 3; ++k) {
      const int i = first_parameter + k;
      const double own = *calibration.ParameterCovariance(a, i, a, i) +
                         *calibration.ParameterCovariance(b, i, b, i);
      const double joint =
          own - 2.0 * *calibration.ParameterCovariance(a, i, b, i);
      EXPECT_GT(joint, 0.0) << a << "-" << b;
      z_squares += error[k] * error[k] / joint;
      overstatement_sum += std::sqrt(own / joint);
      ++components;
    }
  }
  return {std::sqrt(z_squares / components), overstatement_sum / components};
}

TEST(GlobalBaTest, CrossCovariancesPredictRelativePoseErrors) {
  const SimulatedCase c = Simulate(SmallConfig());
  GlobalSolverOptions options = FastOptions();
  options.covariance = true;
  const Calibration calibration =
      CalibrateGlobal(c.dataset, GlobalConfig{}, options);
  ASSERT_EQ(calibration.cross_covariances.size(),
            calibration.unit.Layout().UnitPairs().size());
  const RelativeZ rotation = RelativeErrorZ(calibration, c.truth(), 9);
  const RelativeZ position = RelativeErrorZ(calibration, c.truth(), 12);
  std::printf(
      "relative rotation z RMS %.3f (independence overstates %.2fx), "
      "position %.3f (%.2fx)\n",
      rotation.z_rms, rotation.independence_overstatement, position.z_rms,
      position.independence_overstatement);
  EXPECT_GT(rotation.z_rms, kMinRelativeZRms);
  EXPECT_LT(rotation.z_rms, kMaxRelativeZRms);
  EXPECT_GT(position.z_rms, kMinRelativeZRms);
  EXPECT_LT(position.z_rms, kMaxRelativeZRms);
  EXPECT_GT(rotation.independence_overstatement,
            kMinRotationIndependenceOverstatement);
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
  const int rejected = RecordedGlobalSummary(b).corners_rejected;
  EXPECT_GE(rejected, injected * 95 / 100);
  EXPECT_LE(rejected, injected * 105 / 100 + 10);
  const CalibrationErrors ea =
      EvaluateCalibration(clean.simulated.truth.unit, a);
  const CalibrationErrors eb =
      EvaluateCalibration(dirty.simulated.truth.unit, b);
  EXPECT_LE(UpperMedian(PairRotationErrors(eb)),
            kOutlierErrorGrowth * UpperMedian(PairRotationErrors(ea)));
  EXPECT_LE(UpperMedian(PairTranslationErrors(eb)),
            kOutlierErrorGrowth * UpperMedian(PairTranslationErrors(ea)));
}

// The shell prior's spread is estimated from its residuals (variance
// components). On a unit built with 3 times the stated spread, the estimate
// is the unit's own spread (the RMS over eyes and axes of its true
// deviations from the nominal shell) within kSpreadTolerance: 19 eyes give
// 57 position and 38 axis residuals, a sampling error of about 10-12 %.
constexpr double kSpreadFactor = 3.0;
constexpr double kSpreadTolerance = 0.3;

TEST(GlobalBaTest, TheShellPriorSpreadIsEstimatedFromTheData) {
  SyntheticConfig config = SmallConfig();
  config.manufacturing.position_sigma_mm *= kSpreadFactor;
  config.manufacturing.axis_tilt_sigma_deg *= kSpreadFactor;
  const SimulatedCase c = Simulate(config);
  const Calibration calibration =
      CalibrateGlobal(c.dataset, GlobalConfig{}, FastOptions());
  const std::optional<GlobalSummary::PriorScale> scale =
      RecordedGlobalSummary(calibration).shell_prior_scale;
  ASSERT_TRUE(scale.has_value());
  // The unit's true spread about the nominal shell (its rig frame is the
  // shell frame).
  const ShellLayout& layout = c.truth().Layout();
  double position2 = 0.0, axis2 = 0.0;
  for (const Eye& eye : c.truth().eyes()) {
    const NominalEye& nominal = layout.Eye(eye.id);
    const Eigen::Vector3d centre = eye.eye_from_rig.InverseTranslation();
    position2 += (centre - nominal.position_mm).squaredNorm();
    const Eigen::Vector3d axis =
        eye.eye_from_rig.Inverse().rotation() * Eigen::Vector3d::UnitZ();
    const Eigen::Matrix3d rig_from_nominal =
        nominal.eye_from_rig.RotationMatrix().transpose();
    axis2 += std::pow(axis.dot(rig_from_nominal.col(0)), 2) +
             std::pow(axis.dot(rig_from_nominal.col(1)), 2);
  }
  const double eyes = c.truth().EyeCount();
  const double true_position_mm = std::sqrt(position2 / (3 * eyes));
  const double true_axis_deg = RadToDeg(std::sqrt(axis2 / (2 * eyes)));
  const double position_mm = scale->estimated_position_sigma_mm;
  const double axis_deg = scale->estimated_axis_sigma_deg;
  EXPECT_NEAR(position_mm / true_position_mm, 1.0, kSpreadTolerance)
      << position_mm << " mm against " << true_position_mm;
  EXPECT_NEAR(axis_deg / true_axis_deg, 1.0, kSpreadTolerance)
      << axis_deg << " deg against " << true_axis_deg;
  // The stated spread is reported as given, and the solve's weights moved
  // towards the estimate.
  EXPECT_EQ(scale->stated_position_sigma_mm, 0.2);
  EXPECT_GT(scale->solve_position_sigma_mm, 0.2);
  // Trusting the stated spread gives no estimate.
  GlobalConfig stated;
  stated.estimate_prior_scale = false;
  EXPECT_FALSE(
      RecordedGlobalSummary(CalibrateGlobal(c.dataset, stated, FastOptions()))
          .shell_prior_scale.has_value());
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
  const EyeZhangResult eye7 =
      CalibrateEyeZhang(index, c.dataset.NominalUnit().eye(7), zhang);
  EXPECT_EQ(calibration.unit.eye(7).intrinsics.parameters(),
            eye7.intrinsics.parameters());
}

// Terms held at zero are zero from Zhang's start too (before, Zhang fitted
// them and the solve held them at Zhang's values).
TEST(GlobalBaTest, HeldDistortionTermsStayZeroFromZhangsStart) {
  const SimulatedCase c = Simulate(SmallConfig());
  GlobalConfig global;
  global.lens_model = LensModelId::Of<OpenCv8Lens>();
  global.fixed_distortion = {"k4", "k5", "k6"};
  global.init_intrinsics_from_zhang = true;
  const Calibration calibration =
      CalibrateGlobal(c.dataset, global, FastOptions());
  ASSERT_EQ(calibration.CalibratedEyeCount(), 19);
  for (int id = 1; id <= 19; ++id) {
    const EyeIntrinsics& eye = calibration.unit.eye(id).intrinsics;
    for (int k = kK4; k <= kK6; ++k) EXPECT_EQ(eye.parameters()[k], 0.0) << id;
  }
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

// Far-field tracks (model/far_field.h) pin what the boards within a few
// metres leave loose: where a pair maps a point at infinity. Tracks from
// the true unit, every adjacent eye of a 16 px grid over each disc, with
// kFarFieldNoisePx per coordinate, are solved beside the small dataset's
// corners; the pairs' disparity error at infinity must fall by
// kFarFieldGain (median over the pairs), and the covariance must follow
// it (the predicted sigma within kFarFieldPredictionRatio of the error).
constexpr double kFarFieldNoisePx = 0.02;
constexpr double kFarFieldGain = 3.0;
constexpr double kFarFieldPredictionRatio = 2.0;

std::vector<FarFieldTrack> TrueFarFieldTracks(const CameraUnit& truth,
                                              double noise_px) {
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, noise_px);
  std::vector<FarFieldTrack> tracks;
  for (const Eye& a : truth.eyes()) {
    for (const Eigen::Vector2d& u : DiscGrid(a, 16.0)) {
      const std::optional<Eigen::Vector3d> ray = a.intrinsics.Unproject(u);
      if (!ray) continue;
      const Eigen::Vector3d d =
          a.eye_from_rig.RotationMatrix().transpose() * *ray;
      FarFieldTrack track;
      track.views.push_back({a.id, u, noise_px});
      for (int b : truth.Layout().Eye(a.id).neighbours) {
        const Eye& eye_b = truth.eye(b);
        const std::optional<Eigen::Vector2d> p =
            ProjectInDisc(eye_b, eye_b.eye_from_rig.RotationMatrix() * d);
        if (p) track.views.push_back({b, *p, noise_px});
      }
      if (track.views.size() < 2) continue;
      for (FarFieldView& v : track.views) {
        v.pixel += Eigen::Vector2d(noise(random), noise(random));
      }
      tracks.push_back(std::move(track));
    }
  }
  return tracks;
}

struct InfinityErrors {
  double median_error_px = 0.0;
  double median_predicted_px = 0.0;
};

InfinityErrors PairErrorsAtInfinity(const Calibration& c,
                                    const CameraUnit& truth) {
  const Calibration exact = CalibrationFromUnit(truth, "truth");
  std::vector<double> errors, predicted;
  for (const auto& [a, b] : truth.Layout().AdjacentPairs()) {
    const std::optional<PairDisparityDifference> d = ComparePairDisparity(
        c, exact, a, b, std::numeric_limits<double>::infinity());
    if (!d) continue;
    errors.push_back(d->rms_px);
    predicted.push_back(d->predicted_px);
  }
  return {UpperMedian(errors), UpperMedian(predicted)};
}

TEST(GlobalBaTest, FarFieldTracksPinTheInfinityMap) {
  const SimulatedCase c = Simulate(SmallConfig());
  GlobalSolverOptions options = FastOptions();
  options.covariance = true;
  const Calibration boards =
      CalibrateGlobal(c.dataset, GlobalConfig{}, options);
  const std::vector<FarFieldTrack> tracks =
      TrueFarFieldTracks(c.truth(), kFarFieldNoisePx);
  const Calibration far =
      CalibrateGlobal(c.dataset, GlobalConfig{}, options, nullptr, tracks);
  const InfinityErrors before = PairErrorsAtInfinity(boards, c.truth());
  const InfinityErrors after = PairErrorsAtInfinity(far, c.truth());
  std::printf(
      "%zu tracks; pairs' disparity error at infinity, median: %.4f px "
      "(predicted %.4f) with boards only, %.4f px (predicted %.4f) with "
      "the far field\n",
      tracks.size(), before.median_error_px, before.median_predicted_px,
      after.median_error_px, after.median_predicted_px);
  const std::optional<GlobalSummary::FarField> far_summary =
      RecordedGlobalSummary(far).far_field;
  ASSERT_TRUE(far_summary.has_value());
  EXPECT_EQ(static_cast<size_t>(far_summary->tracks_used), tracks.size());
  EXPECT_LT(after.median_error_px, before.median_error_px / kFarFieldGain);
  EXPECT_LT(after.median_predicted_px,
            kFarFieldPredictionRatio * after.median_error_px);
  EXPECT_GT(after.median_predicted_px,
            after.median_error_px / kFarFieldPredictionRatio);
}

TEST(GlobalBaTest, BadFarFieldTracksAreRejectedBeforeSolving) {
  const SimulatedCase c = Simulate(SmallConfig());
  const auto error_of = [&](const FarFieldView& bad) {
    FarFieldTrack track;
    track.views = {{1, Eigen::Vector2d(190, 190), 0.02}, bad};
    try {
      CalibrateGlobal(c.dataset, GlobalConfig{}, FastOptions(), nullptr,
                      {track});
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of({0, Eigen::Vector2d(190, 190), 0.02})
                .find("track 0, view 1: eye 0 is not an eye of the unit"),
            std::string::npos);
  EXPECT_NE(error_of({2, Eigen::Vector2d(190, 190), 0.0}).find("sigma_px > 0"),
            std::string::npos);
  EXPECT_NE(
      error_of({2, Eigen::Vector2d(std::nan(""), 190), 0.02}).find("finite"),
      std::string::npos);
}
}  // namespace
}  // namespace omma
