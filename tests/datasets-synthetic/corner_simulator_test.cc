#include "datasets-synthetic/corner_simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <tuple>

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

// k4 = -30 (k5 = k6 = 0): the denominator 1 + k4 r^2 passes zero at
// r^2 = 1/30 (10.5 degrees off the axis), and points beyond it come back
// into the disc on the other side. None of them may be seen.
TEST(CornerSimulatorTest, AFoldedLensShowsNoGhostCorners) {
  SyntheticConfig config = testing::SmallConfig();
  config.realism.rational_k4_mean = -30.0;
  config.exposures.min_markers_per_view = 25;  // magnified markers
  const GeneratedUnit generated = GenerateTrueUnit(config);
  const Board board = config.MakeBoard();
  const double obliquity = DegToRad(config.observations.max_obliquity_deg);
  const ExposurePlan plan =
      PlanExposures(generated.unit, board, config.realism.board_warp,
                    config.exposures, obliquity);
  int seen = 0;
  for (const PlannedExposure& exposure : plan.exposures) {
    const PlacedBoard placed(board, config.realism.board_warp,
                             exposure.rig_from_board);
    for (const Eye& eye : generated.unit.eyes()) {
      const double k4 = eye.intrinsics.parameters()[kK4];
      ASSERT_EQ(k4, -30.0);
      const EyeView view = ViewFromEye(eye, placed, obliquity);
      for (int id = 0; id < board.CornerCount(); ++id) {
        if (!view.visible[id]) continue;
        const Eigen::Vector3d x = eye.eye_from_rig * placed.corners_in_rig[id];
        const double r2 = (x.x() * x.x() + x.y() * x.y()) / (x.z() * x.z());
        EXPECT_GT(1.0 + k4 * r2, 0.0) << "eye " << eye.id << " corner " << id;
        ++seen;
      }
    }
  }
  EXPECT_GT(seen, 10000);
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

// Wrong ids (observations.wrong_id_fraction): a chosen corner takes a grid
// neighbour's id, swapping with it when that one is seen. The pixels stay
// where they were; only the listed rows change, each to a neighbour's id,
// and no (exposure, eye, corner) repeats.
TEST(CornerSimulatorTest, WrongIdsSwapNeighbourIdsOfTheListedRowsOnly) {
  Fixture f;
  const SimulatedObservations right = f.Simulate();
  EXPECT_TRUE(right.wrong_id_rows.empty());
  f.config.observations.wrong_id_fraction = 0.05;
  const SimulatedObservations wrong = f.Simulate();
  ASSERT_EQ(wrong.observations.size(), right.observations.size());
  // Per (exposure, eye, pixel): the true corner of that pixel.
  std::map<std::tuple<int, int, double, double>, std::pair<int, int>> truth;
  for (const Observation& o : right.observations) {
    truth[{o.exposure, o.eye, o.pixel.x(), o.pixel.y()}] = {o.grid_row,
                                                            o.grid_col};
  }
  std::set<size_t> listed(wrong.wrong_id_rows.begin(),
                          wrong.wrong_id_rows.end());
  std::set<std::tuple<int, int, int, int>> keys;
  for (size_t i = 0; i < wrong.observations.size(); ++i) {
    const Observation& o = wrong.observations[i];
    EXPECT_TRUE(keys.insert({o.exposure, o.eye, o.grid_row, o.grid_col}).second)
        << "row " << i << " repeats a corner";
    const auto it = truth.find({o.exposure, o.eye, o.pixel.x(), o.pixel.y()});
    ASSERT_NE(it, truth.end()) << "row " << i << ": a pixel moved";
    const int rows = std::abs(it->second.first - o.grid_row);
    const int cols = std::abs(it->second.second - o.grid_col);
    if (listed.count(i)) {
      EXPECT_EQ(rows + cols, 1) << "row " << i << ": not a neighbour's id";
    } else {
      EXPECT_EQ(rows + cols, 0) << "row " << i << ": changed but not listed";
    }
  }
  // Each chosen corner (5 %) that finds a neighbour on the board changes
  // one row, or two when it swaps.
  const double fraction =
      static_cast<double>(listed.size()) / wrong.observations.size();
  EXPECT_GT(fraction, 0.04);
  EXPECT_LT(fraction, 0.11);
  // The other draws are untouched: noise, outliers and dropouts as before.
  EXPECT_EQ(wrong.outlier_rows.size(), right.outlier_rows.size());
}
}  // namespace
}  // namespace omma
