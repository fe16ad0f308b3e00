// omma plan on the small unit: the predicted information is the global
// calibration's own normal matrix at the nominal unit (every lens model's
// corner residual and the shell prior) and agrees with the global
// calibration's own covariance (the spots' distance error and the pairs'
// disparity), a planned set beats the default set of the same size
// (predicted and measured against truth), the disparity objective lowers
// the worst pair's disparity error, and plan files round-trip into the
// simulator.
#include <ceres/crs_matrix.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/product_manifold.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "calib/cost_functions.h"
#include "calib/global_ba.h"
#include "datasets-synthetic/capture_plan.h"
#include "datasets-synthetic/visibility.h"
#include "eval/calibration_errors.h"
#include "eval/distance_experiment.h"
#include "inspect/inspection.h"
#include "measure/pair_disparity.h"
#include "model/eye_parameters.h"
#include "model/lens_models.h"
#include "model/statistics.h"
#include "plan/calibration_planner.h"
#include "plan/capture_sheet.h"
#include "plan/information.h"
#include "plan/range_prediction.h"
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
// The disparity objective against the distance objective, same size: the
// worst pair's predicted disparity sigma at the distances it scores must
// fall by this factor (measured with 48 exposures: 1.76 over 1 and 10 m by
// default, 1.11 at 10 m when it scores 10 m only; 1.25 there on
// paper-default's 250).
constexpr double kWorstPairGain = 1.05;
// The measured pair disparity error of a planned calibration against its
// plan's prediction (RMS over the pairs at the target distance), as
// kPredictionAgreement.
constexpr double kDisparityAgreement = 1.5;
// FirstOrderGain against the dense trace: both are sums of the same
// products in another order.
constexpr double kGainTolerance = 1e-9;
// The planner's information against the calibration's normal matrix built
// from calib's own cost functions: the same J^T J, up to rounding in the
// board poses' Schur complements.
constexpr double kInformationTolerance = 1e-6;
// The exposures of the information test: a handful, each fixing its board.
constexpr int kInformationExposures = 4;
constexpr double kNoisePx = 0.25;
constexpr double kMaxObliquityDeg = 75.0;

const SimulatedCase& Default() {
  static const SimulatedCase c = Simulate(SmallConfig());
  return c;
}

Calibration Calibrate(const Dataset& dataset) {
  GlobalSolverOptions options;
  options.threads = 2;
  return CalibrateGlobal(dataset, GlobalConfig{}, options);
}

const Calibration& DefaultCalibration() {
  static const Calibration c = Calibrate(Default().dataset);
  return c;
}

// The dataset of `plan` simulated on the small config's unit.
SimulatedCase SimulatePlan(const CapturePlan& plan, const ScopedTestDir& dir) {
  const std::string file = dir.File("plan.json");
  WriteCapturePlan(file, plan);
  const CapturePlan read = ReadCapturePlan(file);
  EXPECT_EQ(read.poses.size(), plan.poses.size());
  SimulatedCase planned_case;
  planned_case.simulated = SimulateDataset(SmallConfig(), nullptr, &read, file);
  planned_case.dataset = Default().dataset;
  planned_case.dataset.manifest = planned_case.simulated.manifest;
  planned_case.dataset.observations =
      planned_case.simulated.simulated.observations;
  return planned_case;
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

// The global calibration's Gauss-Newton matrix J^T J at `nominal` from
// calib/cost_functions.h's corner residuals (every detectable corner of
// the simulator's visibility rule, observed where it projects) and shell
// priors on a ceres::Problem with the calibration's manifolds
// (ceres::QuaternionManifold on every quaternion), its board poses
// eliminated by their Schur complement, in the planner's parameters. The
// Jacobian's tangent columns map to them as the calibration maps its
// covariance (GlobalProblem::EyeCovarianceMaps): an eye's (delta, t) to
// (w, c) by EyePoseJacobian with phi = 2 delta, a board's delta to the
// rotation vector 2 delta about the rig origin (the quaternion is
// multiplied on the left).
Eigen::MatrixXd CalibrationNormalMatrix(const CameraUnit& nominal,
                                        const UnitDesign& design,
                                        const Board& board,
                                        const std::vector<Pose>& poses) {
  struct EyeBlocks {
    std::vector<double> intrinsics;
    std::array<double, 4> q;
    std::array<double, 3> t;
  };
  std::vector<EyeBlocks> eyes(nominal.EyeCount());
  std::vector<std::array<double, 7>> boards(poses.size());
  std::array<double, 2> warp = {0.0, 0.0};
  double radius = nominal.shell().radius_mm;
  ceres::Problem problem;
  for (const Eye& eye : nominal.eyes()) {
    EyeBlocks& b = eyes[eye.id - 1];
    b.intrinsics = eye.intrinsics.parameters();
    eye.eye_from_rig.ToArrays(b.q.data(), b.t.data());
    const NominalEye& place = nominal.Layout().Eye(eye.id);
    const Eigen::Matrix3d rig_from_eye =
        place.eye_from_rig.RotationMatrix().transpose();
    problem.AddResidualBlock(
        ShellPriorError::Create(place.axis, rig_from_eye.col(0),
                                rig_from_eye.col(1),
                                design.tolerances.position_sigma_mm,
                                DegToRad(design.tolerances.axis_sigma_deg)),
        nullptr, b.q.data(), b.t.data(), &radius);
  }
  for (size_t e = 0; e < poses.size(); ++e) {
    poses[e].ToArrays(boards[e].data(), boards[e].data() + 4);
    const PlacedBoard placed(board, BoardWarp{}, poses[e]);
    for (const Eye& eye : nominal.eyes()) {
      const EyeView view = ViewFromEye(eye, placed, DegToRad(kMaxObliquityDeg));
      EyeBlocks& b = eyes[eye.id - 1];
      for (int id = 0; id < board.CornerCount(); ++id) {
        if (!view.visible[id] || !view.Detectable(board, id)) continue;
        problem.AddResidualBlock(
            CreateCornerReprojectionError(
                eye.intrinsics.model(), view.pixel[id], board.CornerPoint(id),
                board.width_mm(), board.height_mm(), kNoisePx),
            nullptr, b.intrinsics.data(), b.q.data(), b.t.data(),
            boards[e].data(), warp.data());
      }
    }
  }
  // The evaluated blocks in the planner's order, the boards last (the
  // shell radius is held: not evaluated).
  ceres::Problem::EvaluateOptions evaluate;
  for (EyeBlocks& b : eyes) {
    problem.SetManifold(b.q.data(), new ceres::QuaternionManifold);
    evaluate.parameter_blocks.insert(
        evaluate.parameter_blocks.end(),
        {b.intrinsics.data(), b.q.data(), b.t.data()});
  }
  evaluate.parameter_blocks.push_back(warp.data());
  for (std::array<double, 7>& b : boards) {
    problem.SetManifold(
        b.data(), new ceres::ProductManifold<ceres::QuaternionManifold,
                                             ceres::EuclideanManifold<3>>);
    evaluate.parameter_blocks.push_back(b.data());
  }
  ceres::CRSMatrix crs;
  problem.Evaluate(evaluate, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int i = crs.rows[row]; i < crs.rows[row + 1]; ++i) {
      jacobian(row, crs.cols[i]) = crs.values[i];
    }
  }
  // d(tangent) / d(the planner's parameters), block diagonal.
  const ParameterLayout layout(nominal);
  const int kept = layout.Size();
  const int boards_size = 6 * static_cast<int>(poses.size());
  EXPECT_EQ(crs.num_cols, kept + boards_size);
  if (crs.num_cols != kept + boards_size) return Eigen::MatrixXd();
  Eigen::MatrixXd to_tangent =
      Eigen::MatrixXd::Identity(crs.num_cols, crs.num_cols);
  for (const Eye& eye : nominal.eyes()) {
    Eigen::Matrix<double, 6, 6> to_eye = EyePoseJacobian(eye.eye_from_rig);
    to_eye.leftCols<3>() *= 2.0;  // (w, c) = to_eye (delta, t)
    const int c =
        layout.EyeColumn(eye.id) + layout.EyeLayout(eye.id).rotation();
    to_tangent.block<6, 6>(c, c) = to_eye.inverse();
  }
  for (size_t e = 0; e < poses.size(); ++e) {
    to_tangent.block<3, 3>(kept + 6 * e, kept + 6 * e) *= 0.5;
  }
  const Eigen::MatrixXd j = jacobian * to_tangent;
  const Eigen::MatrixXd h = j.transpose() * j;
  return h.topLeftCorner(kept, kept) -
         h.topRightCorner(kept, boards_size) *
             h.bottomRightCorner(boards_size, boards_size)
                 .ldlt()
                 .solve(h.bottomLeftCorner(boards_size, kept));
}

// The planner's information of the same exposures and prior.
Eigen::MatrixXd PlannerInformation(const CameraUnit& nominal,
                                   const UnitDesign& design, const Board& board,
                                   const std::vector<Pose>& poses) {
  const ParameterLayout layout(nominal);
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(layout.Size(), layout.Size());
  AddShellPriorInformation(nominal, design.tolerances, layout, info);
  for (const Pose& pose : poses) {
    const ExposureInformation exposure = ComputeExposureInformation(
        nominal, board, pose, kNoisePx, DegToRad(kMaxObliquityDeg));
    EXPECT_FALSE(exposure.eyes.empty());
    AddExposureInformation(exposure, layout, info);
  }
  return info;
}

class PlanLensModelTest : public ::testing::TestWithParam<LensModelId> {};

// For every lens model: the planner's information of a handful of the
// small unit's exposures is the calibration's own J^T J at the nominal
// unit in that model.
TEST_P(PlanLensModelTest, TheInformationIsTheCalibrationsNormalMatrix) {
  const SimulatedCase& c = Default();
  const CameraUnit nominal = PlanningUnit(c.simulated.design, GetParam());
  ASSERT_EQ(nominal.eye(1).intrinsics.model(), GetParam());
  std::vector<Pose> poses = Poses(c.simulated.truth.exposures);
  poses.resize(kInformationExposures);
  const Eigen::MatrixXd planned =
      PlannerInformation(nominal, c.simulated.design, c.simulated.board, poses);
  const Eigen::MatrixXd calibration = CalibrationNormalMatrix(
      nominal, c.simulated.design, c.simulated.board, poses);
  ASSERT_EQ(planned.rows(), calibration.rows());
  ASSERT_EQ(planned.rows(),
            nominal.EyeCount() * EyeParameterLayout(GetParam()).dimension() +
                ParameterLayout::kWarpParameters);
  const double difference = (planned - calibration).norm() / calibration.norm();
  std::printf("%s: |planned - calibration's| / |calibration's| = %.3g\n",
              GetParam().name(), difference);
  EXPECT_LT(difference, kInformationTolerance);
}

// The range prediction's central differences have a step for every
// parameter of every registered model (a model registered without one
// would stop omma plan).
TEST_P(PlanLensModelTest, EveryParameterHasADerivativeStep) {
  const EyeParameterLayout layout(GetParam());
  for (int k = 0; k < layout.dimension(); ++k) {
    EXPECT_GT(DerivativeStep(GetParam(), k), 0.0) << k;
  }
  EXPECT_THROW(DerivativeStep(GetParam(), layout.dimension()),
               std::out_of_range);
}

INSTANTIATE_TEST_SUITE_P(EveryLensModel, PlanLensModelTest,
                         ::testing::ValuesIn(LensModelId::All()),
                         testing::LensModelTestName());

// The plan's prediction for the poses of `c` against omma inspect's
// predicted median error from the global calibration `calibration` of
// them, both in `lens_model`.
void ExpectPredictionAgreesWithTheCalibration(const SimulatedCase& c,
                                              const Calibration& calibration,
                                              LensModelId lens_model) {
  PlannerOptions options = SmallOptions(1);
  options.lens_model = lens_model;
  const PredictedRange predicted =
      PredictRange(c.simulated.design, c.simulated.board,
                   Poses(c.simulated.truth.exposures), options, "default");
  InspectionOptions inspect;
  inspect.cross_validation = false;
  inspect.error_distances_m = predicted.distances_m;
  const Inspection inspection =
      InspectCalibration(c.dataset, calibration, inspect);
  const PooledErrorCurve* nview = nullptr;
  for (const PooledErrorCurve& p : inspection.pooled_error) {
    if (p.method == "nview") nview = &p;
  }
  ASSERT_NE(nview, nullptr);
  for (double m : {3.2, 10.0}) {
    const int k = DistanceIndex(predicted, m);
    const double ratio = predicted.median_pct[k] / nview->median_error_pct[k];
    std::printf(
        "%s at %.1f m: plan's prediction %.3f %%, calibration's %.3f %%\n",
        lens_model.name(), m, predicted.median_pct[k],
        nview->median_error_pct[k]);
    EXPECT_LT(ratio, kPredictionAgreement) << m << " m";
    EXPECT_GT(ratio, 1.0 / kPredictionAgreement) << m << " m";
  }
}

TEST(PlanTest, PredictionAgreesWithTheCalibrationsCovariance) {
  ExpectPredictionAgreesWithTheCalibration(Default(), DefaultCalibration(),
                                           LensModelId());
}

// A unit of fisheye (kb4) eyes calibrated in kb4: the plan for kb4
// predicts that calibration's covariance as well.
TEST(PlanTest, PredictionForAFisheyeUnitAgreesWithItsCalibration) {
  const LensModelId kb4 = LensModelId::Of<Kb4Lens>();
  const SimulatedCase c = Simulate(testing::SmallConfigWithTrueLens(kb4));
  GlobalConfig config;
  config.lens_model = kb4;
  GlobalSolverOptions solver;
  solver.threads = 2;
  ExpectPredictionAgreesWithTheCalibration(
      c, CalibrateGlobal(c.dataset, config, solver), kb4);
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
  const SimulatedCase planned_case = SimulatePlan(result.plan, folder);
  ASSERT_EQ(planned_case.simulated.truth.exposures.size(),
            result.plan.poses.size());
  // Same config: the same true unit.
  EXPECT_EQ(planned_case.truth().eye(1).intrinsics.parameters(),
            c.truth().eye(1).intrinsics.parameters());
  const double measured_default =
      MeasuredRms(c.truth(), DefaultCalibration(), kTargetM);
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

TEST(PlanTest, PairDisparityPredictionAgreesWithTheCalibrationsCovariance) {
  const SimulatedCase& c = Default();
  const PredictedDisparity predicted = PredictDisparity(
      c.simulated.design, c.simulated.board, Poses(c.simulated.truth.exposures),
      SmallOptions(1), "default");
  const Calibration& calibration = DefaultCalibration();
  ASSERT_FALSE(predicted.pairs.empty());
  std::vector<double> ratios;
  for (size_t k = 0; k < predicted.pairs.size(); ++k) {
    const auto [a, b] = predicted.pairs[k];
    const double own = PredictedDisparitySigma(
        calibration, a, b, 1000.0 * kTargetM,
        DiscGrid(calibration.unit.eye(a), PairDisparityOptions{}.grid_step_px));
    ASSERT_GT(own, 0.0) << a << "-" << b;
    ratios.push_back(predicted.sigma_px[k] / own);
  }
  const double median = Median(ratios);
  std::printf(
      "pair disparity at %.0f m over %zu pairs: the plan's prediction / the "
      "calibration's: median %.3f, from %.3f to %.3f\n",
      kTargetM, ratios.size(), median,
      *std::min_element(ratios.begin(), ratios.end()),
      *std::max_element(ratios.begin(), ratios.end()));
  EXPECT_LT(median, kPredictionAgreement);
  EXPECT_GT(median, 1.0 / kPredictionAgreement);
}

TEST(PlanTest, TheDisparityObjectiveLowersTheWorstPair) {
  const SimulatedCase& c = Default();
  // Twice the default set: the default set's 24 leave two greedy rounds
  // after the covering, too coarse a step to move the worst pair.
  const int exposures =
      2 * static_cast<int>(c.simulated.truth.exposures.size());
  PlannerOptions options = SmallOptions(exposures);
  const PlannerResult for_distance = PlanCalibration(
      c.simulated.design, c.simulated.board, options, nullptr, "");
  options.objective = PlanObjective::kDisparity;
  const PlannerResult for_disparity = PlanCalibration(
      c.simulated.design, c.simulated.board, options, nullptr, "");
  ASSERT_EQ(static_cast<int>(for_disparity.plan.poses.size()), exposures);
  // The worst pair's predicted sigma of a plan at distance m.
  const auto worst_at = [&](const PlannerResult& r, double m) {
    PlannerOptions at = options;
    at.target_m = m;
    std::vector<Pose> poses;
    for (const CapturePose& p : r.plan.poses) poses.push_back(p.rig_from_board);
    return PredictDisparity(c.simulated.design, c.simulated.board, poses, at,
                            "plan")
        .max_px;
  };
  // By default it scores the pairs at the target and at 1 m: the worst
  // pair over both.
  const double near_m = options.disparity_near_m;
  const double scored_worst = std::max(worst_at(for_disparity, near_m),
                                       worst_at(for_disparity, kTargetM));
  const double distance_worst = std::max(worst_at(for_distance, near_m),
                                         worst_at(for_distance, kTargetM));
  std::printf(
      "predicted worst pair disparity at %.0f and %.0f m, %d exposures: "
      "%.4f px (disparity objective) against %.4f px (distance objective)\n",
      near_m, kTargetM, exposures, scored_worst, distance_worst);
  EXPECT_LT(kWorstPairGain * scored_worst, distance_worst);
  // Scoring the target only: its worst pair.
  options.disparity_near_m = 0.0;
  const PlannerResult at_target = PlanCalibration(
      c.simulated.design, c.simulated.board, options, nullptr, "");
  const PredictedDisparity& worse = for_distance.planned_disparity;
  const PredictedDisparity& better = at_target.planned_disparity;
  std::printf(
      "predicted pair disparity at %.0f m, %d exposures: worst pair %.4f px "
      "(disparity objective) against %.4f px (distance objective); RMS "
      "%.4f against %.4f px\n",
      kTargetM, exposures, better.max_px, worse.max_px, better.rms_px,
      worse.rms_px);
  EXPECT_LT(kWorstPairGain * better.max_px, worse.max_px);

  // Measured against truth: eval calib's disparity error is the length of
  // the mapped pixel's error, sqrt(2) times the per-coordinate sigma.
  const ScopedTestDir folder;
  const SimulatedCase planned = SimulatePlan(for_disparity.plan, folder);
  const CalibrationErrors errors =
      EvaluateCalibration(planned.truth(), Calibrate(planned.dataset));
  const int k10 = kDisparityDistanceCount - 1;
  ASSERT_DOUBLE_EQ(kDisparityDistancesMm[k10], 1000.0 * kTargetM);
  double sum = 0.0;
  int count = 0;
  for (const PairError& p : errors.pairs) {
    if (!std::isfinite(p.disparity_error_px[k10])) continue;
    sum += p.disparity_error_px[k10] * p.disparity_error_px[k10];
    ++count;
  }
  ASSERT_GT(count, 0);
  const double measured = std::sqrt(sum / count);
  const double predicted =
      std::sqrt(2.0) * for_disparity.planned_disparity.rms_px;
  std::printf(
      "measured pair disparity RMS at %.0f m %.4f px, predicted %.4f "
      "px\n",
      kTargetM, measured, predicted);
  EXPECT_LT(measured, kDisparityAgreement * predicted);
  EXPECT_GT(measured, predicted / kDisparityAgreement);
}

// FirstOrderGain against trace(W^T S W) with S formed densely by
// AddExposureInformation, with few columns (Z formed from W) and with
// many (from the Gram matrix W W^T).
TEST(PlanTest, TheFirstOrderGainIsTheTraceOfTheExposuresInformation) {
  const SimulatedCase& c = Default();
  const CameraUnit nominal = c.simulated.design.NominalUnit();
  const ParameterLayout layout(nominal);
  const ExposureInformation exposure = ComputeExposureInformation(
      nominal, c.simulated.board, c.simulated.truth.exposures[0].rig_from_board,
      0.25, DegToRad(75.0));
  ASSERT_GE(exposure.eyes.size(), 2u);
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(layout.Size(), layout.Size());
  AddExposureInformation(exposure, layout, s);
  std::mt19937 random(3);
  std::normal_distribution<double> normal;
  for (int columns : {7, FirstOrderGain::kGramColumns + 5}) {
    Eigen::MatrixXd w(layout.Size(), columns);
    for (int i = 0; i < w.size(); ++i) w.data()[i] = 1e-3 * normal(random);
    const double dense = (w.transpose() * s * w).trace();
    const double gain = FirstOrderGain(layout, w)(exposure);
    EXPECT_NEAR(gain, dense, kGainTolerance * std::abs(dense)) << columns;
  }
}

// opencv8 at zero distortion: k4 acts as -k1 (and k5, k6 as -k2, -k3), so
// no exposures determine them; the error names the terms and the model.
TEST(PlanTest, AModelTheNominalUnitCannotDetermineIsNamed) {
  const SimulatedCase& c = Default();
  PlannerOptions options = SmallOptions(1);
  options.lens_model = LensModelId::Of<OpenCv8Lens>();
  try {
    PredictRange(c.simulated.design, c.simulated.board,
                 Poses(c.simulated.truth.exposures), options, "default");
    FAIL() << "expected a singular information";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("singular"), std::string::npos) << message;
    EXPECT_NE(message.find("k4"), std::string::npos) << message;
    EXPECT_NE(message.find("(opencv8)"), std::string::npos) << message;
  }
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

// Names from data (the design's name, the compared plan's label) reach the
// capture sheet escaped: a label that would run a script shows as text.
TEST(CaptureSheetTest, NamesFromDataAreEscaped) {
  const std::string hostile = "<script>alert('x')</script> & co";
  const std::string escaped =
      "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; co";
  UnitDesign design;  // the paper's unit
  design.name = hostile;
  const Board board = Board::PaperA0();
  PlannerResult result;
  CapturePose pose;
  pose.order = 1;
  pose.distance_mm = 2000.0;
  pose.rig_from_board =
      Pose(Eigen::Quaterniond::Identity(),
           Eigen::Vector3d(-board.width_mm() / 2, -board.height_mm() / 2,
                           pose.distance_mm));
  result.plan.poses.push_back(pose);
  result.planned.distances_m = {1.0, 3.0, 10.0};
  result.planned.rms_pct = {0.2, 0.8, 4.0};
  result.planned.eyes = {1, 2};
  result.compared = result.planned;
  result.compared->label = hostile;
  result.planned_disparity.distance_m = 3.0;
  result.compared_disparity = result.planned_disparity;
  const std::string sheet =
      CaptureSheetHtml(result, design, board, PlannerOptions{});
  EXPECT_EQ(sheet.find("<script"), std::string::npos);
  EXPECT_EQ(sheet.find("& co"), std::string::npos);
  // The heading, the legend, the table's header, the working distances and
  // the disparities name them.
  size_t count = 0;
  for (size_t at = sheet.find(escaped); at != std::string::npos;
       at = sheet.find(escaped, at + 1)) {
    ++count;
  }
  EXPECT_EQ(count, 5u) << sheet;
  EXPECT_NE(sheet.find("<svg"), std::string::npos);
}

}  // namespace
}  // namespace omma
