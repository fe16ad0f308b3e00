#include "datasets-synthetic/exposure_planner.h"

#include <gtest/gtest.h>

#include "datasets-synthetic/unit_generator.h"
#include "datasets-synthetic/visibility.h"
#include "tests/datasets-synthetic/test_configs.h"

namespace omma {
namespace {

ExposurePlan Plan(const SyntheticConfig& config, const CameraUnit& unit) {
  return PlanExposures(unit, config.MakeBoard(), config.realism.board_warp,
                       config.exposures,
                       DegToRad(config.observations.max_obliquity_deg));
}

TEST(ExposurePlannerTest, BoardFacesTheRigAtTheSetDistance) {
  const Board board = Board::PaperA0();
  PoseSet set;
  set.distance_mm = 2000.0;
  const Eigen::Vector3d aim = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  const PlacedBoard placed(board, BoardWarp{},
                           BoardPoseForAim(board, aim, set));
  EXPECT_NEAR((placed.centre_in_rig - 2000.0 * aim).norm(), 0.0, 1e-9);
  EXPECT_NEAR(placed.normal_in_rig.dot(-aim), 1.0, 1e-12);
}

TEST(ExposurePlannerTest, PaperDefaultCoversEveryEyeWithinTheBudget) {
  const SyntheticConfig config = testing::PaperDefaultConfig();
  const CameraUnit unit = GenerateTrueUnit(config).unit;
  const ExposurePlan plan = Plan(config, unit);
  ASSERT_EQ(plan.qualifying_per_eye.size(), 127u);
  EXPECT_GE(plan.MinQualifying(), 15);
  EXPECT_LE(plan.exposures.size(), 240u);
  // Every exposure of the paper's procedure shows about ten sub-images
  // with >= 50 whole markers.
  size_t qualifying_views = 0;
  for (const PlannedExposure& e : plan.exposures) {
    qualifying_views += e.qualifying_eyes.size();
  }
  const double per_exposure =
      static_cast<double>(qualifying_views) / plan.exposures.size();
  EXPECT_GT(per_exposure, 7.0);
  EXPECT_LT(per_exposure, 13.0);
}

TEST(ExposurePlannerTest, QualifyingEyesReallySeeEnoughWholeMarkers) {
  const SyntheticConfig config = testing::SmallConfig();
  const CameraUnit unit = GenerateTrueUnit(config).unit;
  const ExposurePlan plan = Plan(config, unit);
  const Board board = config.MakeBoard();
  const double obliquity = DegToRad(config.observations.max_obliquity_deg);
  std::vector<int> recount(unit.EyeCount(), 0);
  for (const PlannedExposure& e : plan.exposures) {
    const PlacedBoard placed(board, config.realism.board_warp,
                             e.rig_from_board);
    for (const Eye& eye : unit.eyes()) {
      const bool qualifies =
          ViewFromEye(eye, placed, obliquity).whole_marker_count >=
          config.exposures.min_markers_per_view;
      const bool listed = std::count(e.qualifying_eyes.begin(),
                                     e.qualifying_eyes.end(), eye.id) > 0;
      EXPECT_EQ(qualifies, listed) << "eye " << eye.id;
      recount[eye.id - 1] += qualifies;
    }
  }
  EXPECT_EQ(recount, plan.qualifying_per_eye);
  EXPECT_GE(plan.MinQualifying(), config.exposures.min_qualifying_per_eye);
}

TEST(ExposurePlannerTest, AnEyeThatCannotBeCoveredIsNamed) {
  SyntheticConfig config = testing::SmallConfig();
  // More whole markers than any sub-image can hold.
  config.exposures.min_markers_per_view = 400;
  const CameraUnit unit = GenerateTrueUnit(config).unit;
  try {
    Plan(config, unit);
    FAIL() << "planned an impossible coverage";
  } catch (const PlanError& e) {
    EXPECT_NE(std::string(e.what()).find("eye(s) 1 (ring 1"), std::string::npos)
        << e.what();
  }
}

TEST(ExposurePlannerTest, TooSmallABudgetIsReported) {
  SyntheticConfig config = testing::SmallConfig();
  config.exposures.target_exposures = 3;
  config.exposures.max_exposures = 3;
  const CameraUnit unit = GenerateTrueUnit(config).unit;
  EXPECT_THROW(Plan(config, unit), PlanError);
}

}  // namespace
}  // namespace omma
