#include "datasets-synthetic/corner_simulator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "datasets-synthetic/unit_generator.h"
#include "datasets-synthetic/visibility.h"
#include "tests/datasets-synthetic/test_configs.h"

namespace omma {
namespace {

// Exact projections are written with 6 decimals.
constexpr double kNoiseFreeTolerancePx = 1e-9;
// The sample standard deviation over > 10^4 residuals is within 3 % of
// sigma with overwhelming probability (relative standard error < 0.7 %).
constexpr double kNoiseSigmaRelativeTolerance = 0.03;
// Observed fractions over > 10^4 corners: binomial standard error < 0.3 %.
constexpr double kFractionTolerance = 0.01;

struct Fixture {
  SyntheticConfig config = testing::SmallConfig();
  GeneratedUnit generated = GenerateTrueUnit(config);
  Board board = config.MakeBoard();
  ExposurePlan plan = PlanExposures(
      generated.unit, board, config.realism.board_warp, config.exposures,
      DegToRad(config.observations.max_obliquity_deg));

  SimulatedObservations Simulate() const {
    return SimulateCorners(generated.unit, generated.detection_bias_px, board,
                           config.realism.board_warp, plan.exposures,
                           config.observations, config.seed);
  }
  // The true pixel of an observation, recomputed from the truth.
  Eigen::Vector2d TruePixel(const Observation& o) const {
    const Eye& eye = generated.unit.eye(o.eye);
    const Eigen::Vector3d point =
        plan.exposures[o.exposure].rig_from_board *
        board.WarpedCornerPoint(board.CornerId(o.grid_row, o.grid_col),
                                config.realism.board_warp);
    return *eye.intrinsics.Project(eye.eye_from_rig * point);
  }
};

TEST(CornerSimulatorTest, NoiseFreeCornersAreTheTrueProjections) {
  Fixture f;
  f.config.observations.noise_px = 0.0;
  f.config.realism.board_warp = {1.5, -0.8};
  const SimulatedObservations sim = f.Simulate();
  ASSERT_GT(sim.observations.size(), 1000u);
  for (const Observation& o : sim.observations) {
    ASSERT_NEAR((o.pixel - f.TruePixel(o)).norm(), 0.0, kNoiseFreeTolerancePx);
    const Eye& eye = f.generated.unit.eye(o.eye);
    EXPECT_TRUE(eye.sub_image.ContainsUpright(o.pixel));
  }
  EXPECT_TRUE(std::is_sorted(sim.observations.begin(), sim.observations.end(),
                             ObservationLess));
}

TEST(CornerSimulatorTest, NoiseHasTheConfiguredSigma) {
  Fixture f;
  const SimulatedObservations sim = f.Simulate();
  double sum2 = 0.0;
  for (const Observation& o : sim.observations) {
    sum2 += (o.pixel - f.TruePixel(o)).squaredNorm();
  }
  const double sigma = std::sqrt(sum2 / (2.0 * sim.observations.size()));
  EXPECT_NEAR(sigma / f.config.observations.noise_px, 1.0,
              kNoiseSigmaRelativeTolerance);
}

TEST(CornerSimulatorTest, EveryCornerBelongsToAWholeVisibleMarker) {
  Fixture f;
  const SimulatedObservations sim = f.Simulate();
  const double obliquity = DegToRad(f.config.observations.max_obliquity_deg);
  for (size_t i = 0; i < sim.observations.size(); i += 97) {
    const Observation& o = sim.observations[i];
    const PlacedBoard placed(f.board, f.config.realism.board_warp,
                             f.plan.exposures[o.exposure].rig_from_board);
    const EyeView view =
        ViewFromEye(f.generated.unit.eye(o.eye), placed, obliquity);
    EXPECT_TRUE(
        view.Detectable(f.board, f.board.CornerId(o.grid_row, o.grid_col)));
  }
}

TEST(CornerSimulatorTest, OutliersAndDropoutsHaveTheirFractions) {
  Fixture f;
  const size_t clean = f.Simulate().observations.size();
  f.config.observations.outlier_fraction = 0.05;
  f.config.observations.dropout_fraction = 0.1;
  const SimulatedObservations sim = f.Simulate();
  EXPECT_NEAR(static_cast<double>(sim.observations.size()) / clean, 0.9,
              kFractionTolerance);
  EXPECT_NEAR(
      static_cast<double>(sim.outlier_rows.size()) / sim.observations.size(),
      0.05, kFractionTolerance);
  for (size_t row : sim.outlier_rows) {
    const Observation& o = sim.observations[row];
    EXPECT_GE((o.pixel - f.TruePixel(o)).norm(),
              f.config.observations.outlier_min_px -
                  6 * f.config.observations.noise_px);
  }
}

TEST(CornerSimulatorTest, DetectionBiasShiftsEveryCornerOfAnEye) {
  Fixture f;
  f.config.observations.noise_px = 0.0;
  f.config.realism.detection_bias_sigma_px = 0.5;
  f.generated = GenerateTrueUnit(f.config);
  const SimulatedObservations sim = f.Simulate();
  for (size_t i = 0; i < sim.observations.size(); i += 53) {
    const Observation& o = sim.observations[i];
    EXPECT_NEAR(
        (o.pixel - f.TruePixel(o) - f.generated.detection_bias_px[o.eye - 1])
            .norm(),
        0.0, kNoiseFreeTolerancePx);
  }
}

}  // namespace
}  // namespace omma
