#include "calib/coverage.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <set>
#include <stdexcept>

#include "calib/global_ba.h"
#include "calib/views.h"
#include "calib/zhang_pairs.h"
#include "tests/calib/simulated_case.h"

namespace omma {
namespace {

using testing::Simulate;
using testing::SimulatedCase;
using testing::SmallConfig;

// The small unit without some eyes' observations (their views are gone).
SimulatedCase WithoutEyes(const std::set<int>& eyes) {
  SimulatedCase c = Simulate(SmallConfig());
  std::vector<Observation>& o = c.dataset.observations;
  o.erase(
      std::remove_if(o.begin(), o.end(),
                     [&](const Observation& x) { return eyes.count(x.eye); }),
      o.end());
  c.dataset.manifest.observations = static_cast<int>(o.size());
  return c;
}

std::set<int> GapEyes(const CalibrationCoverage& coverage) {
  std::set<int> ids;
  for (const CoverageGap& gap : coverage.eyes) ids.insert(gap.first);
  return ids;
}

std::set<int> FailedEyes(const Calibration& calibration) {
  std::set<int> ids;
  for (const EyeCalibration& e : calibration.eyes) {
    if (!e.calibrated) ids.insert(e.id);
  }
  return ids;
}

TEST(CoverageTest, ZhangPairsPredictsTheEyesAndPairsTheSolverFails) {
  const SimulatedCase c = WithoutEyes({3, 11});
  ZhangPairsOptions options;
  options.threads = 2;
  const CalibrationCoverage coverage = ZhangPairsCoverage(c.dataset, options);
  EXPECT_TRUE(coverage.fatal.empty()) << coverage.fatal;
  EXPECT_EQ(GapEyes(coverage), (std::set<int>{3, 11}));
  // Every pair of eye 3 and of eye 11, named "pair a-b".
  const ShellLayout& layout = c.truth().Layout();
  size_t pairs = 0;
  for (const auto& [a, b] : layout.AdjacentPairs()) {
    pairs += a == 3 || b == 3 || a == 11 || b == 11;
  }
  EXPECT_EQ(coverage.pairs.size(), pairs);
  EXPECT_EQ(coverage.eyes.front().Name(), "eye 3");
  EXPECT_NE(coverage.pairs.front().Name().find("pair "), std::string::npos);
  const Calibration calibration = CalibrateZhangPairs(c.dataset, options);
  EXPECT_EQ(FailedEyes(calibration), GapEyes(coverage));
  EXPECT_EQ(calibration.pairs.size() -
                static_cast<size_t>(calibration.CalibratedPairCount()),
            coverage.pairs.size());
}

TEST(CoverageTest, GlobalPredictsTheEyesTheSolverFails) {
  const SimulatedCase c = WithoutEyes({5});
  GlobalConfig config;
  const CalibrationCoverage coverage = GlobalCoverage(c.dataset, config);
  EXPECT_EQ(GapEyes(coverage), (std::set<int>{5}));
  GlobalSolverOptions options;
  options.covariance = false;
  const Calibration calibration =
      CalibrateGlobal(c.dataset, config, options, nullptr);
  EXPECT_EQ(FailedEyes(calibration), GapEyes(coverage));
}

TEST(CoverageTest, NothingToSolveIsFatalAndNeverReachesTheSolver) {
  SimulatedCase c = Simulate(SmallConfig());
  c.dataset.observations.resize(10);
  c.dataset.manifest.observations = 10;
  GlobalConfig config;
  EXPECT_NE(GlobalCoverage(c.dataset, config).fatal.find("no eye"),
            std::string::npos);
  ZhangPairsOptions zhang;
  EXPECT_NE(ZhangPairsCoverage(c.dataset, zhang).fatal.find("no eye"),
            std::string::npos);
  // The solver itself refuses too (it once aborted in Ceres).
  GlobalSolverOptions options;
  EXPECT_THROW(CalibrateGlobal(c.dataset, config, options), std::runtime_error);
  config.shell_prior = false;
  EXPECT_THROW(CalibrateGlobal(c.dataset, config, options), std::runtime_error);
}

TEST(CoverageTest, NoShellPriorNeedsTheCentreEye) {
  const SimulatedCase c = WithoutEyes({19});
  GlobalConfig config;
  config.shell_prior = false;
  const CalibrationCoverage coverage = GlobalCoverage(c.dataset, config);
  EXPECT_NE(coverage.fatal.find("centre eye 19"), std::string::npos)
      << coverage.fatal;
  GlobalSolverOptions options;
  EXPECT_THROW(CalibrateGlobal(c.dataset, config, options), std::runtime_error);
}

// Eye 1 keeps only its views of even exposures, every other eye only its
// views of odd ones: no exposure is seen by eye 1 and another eye.
SimulatedCase WithEyeOneApart() {
  SimulatedCase c = Simulate(SmallConfig());
  std::vector<Observation>& o = c.dataset.observations;
  o.erase(std::remove_if(o.begin(), o.end(),
                         [](const Observation& x) {
                           return (x.eye == 1) != (x.exposure % 2 == 0);
                         }),
          o.end());
  c.dataset.manifest.observations = static_cast<int>(o.size());
  return c;
}

TEST(CoverageTest, ARigInSeparateGroupsIsRefusedWithTheGroupsListed) {
  const SimulatedCase c = WithEyeOneApart();
  GlobalConfig config;
  config.shell_prior = false;
  const CalibrationCoverage coverage = GlobalCoverage(c.dataset, config);
  EXPECT_TRUE(coverage.eyes.empty());  // every eye has views enough
  EXPECT_NE(coverage.fatal.find("do not connect through shared board views"),
            std::string::npos)
      << coverage.fatal;
  EXPECT_NE(coverage.fatal.find(
                "2 groups: eyes 1; eyes 2-19 (with the gauge's eye 19)"),
            std::string::npos)
      << coverage.fatal;
  // The solver refuses the same problem on its own (a library caller
  // without the coverage check).
  GlobalSolverOptions options;
  options.covariance = false;
  try {
    CalibrateGlobal(c.dataset, config, options);
    ADD_FAILURE() << "expected the separate groups to be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("2 groups: eyes 1; eyes 2-19"),
              std::string::npos)
        << e.what();
  }
}

// With the shell prior a group of several eyes has its nominal place (the
// prior holds centres and axes, two axes fix the rotation), but an eye
// alone keeps a free roll about its axis: coverage and the solver both
// leave it out, by name (before, the solve failed on NaN residuals after
// the prior's variance components met the singular roll).
TEST(CoverageTest, WithTheShellPriorAnEyeAloneIsLeftOutByName) {
  const SimulatedCase c = WithEyeOneApart();
  const CalibrationCoverage coverage =
      GlobalCoverage(c.dataset, GlobalConfig());
  EXPECT_TRUE(coverage.fatal.empty()) << coverage.fatal;
  ASSERT_EQ(GapEyes(coverage), (std::set<int>{1}));
  EXPECT_NE(coverage.eyes.front().reason.find("not its roll"),
            std::string::npos)
      << coverage.eyes.front().reason;
  GlobalSolverOptions options;
  options.covariance = false;
  const Calibration calibration =
      CalibrateGlobal(c.dataset, GlobalConfig(), options);
  EXPECT_EQ(FailedEyes(calibration), GapEyes(coverage));
}

TEST(CoverageTest, ConnectedEyeGroupsLinkEyesThroughCommonExposures) {
  const SimulatedCase c = WithEyeOneApart();
  const ViewIndex index(c.dataset.board, c.dataset.observations,
                        c.dataset.manifest.eyes);
  EXPECT_EQ(ConnectedEyeGroups(index, {1, 2, 19}, 1),
            (std::vector<std::vector<int>>{{1}, {2, 19}}));
  // A view needs the corners to link: at a million, every eye is alone.
  EXPECT_EQ(ConnectedEyeGroups(index, {2, 19}, 1000000),
            (std::vector<std::vector<int>>{{2}, {19}}));
  const SimulatedCase whole = Simulate(SmallConfig());
  const ViewIndex all(whole.dataset.board, whole.dataset.observations,
                      whole.dataset.manifest.eyes);
  std::vector<int> eyes(19);
  std::iota(eyes.begin(), eyes.end(), 1);
  EXPECT_EQ(ConnectedEyeGroups(all, eyes, 6).size(), 1u);
}

TEST(CoverageTest, ZhangPairsRootsTheRigAtAnotherEyeWithoutTheCentre) {
  const SimulatedCase c = WithoutEyes({19});
  ZhangPairsOptions options;
  options.threads = 2;
  const Calibration calibration = CalibrateZhangPairs(c.dataset, options);
  const ZhangPairsSummary summary = RecordedZhangPairsSummary(calibration);
  const int root = summary.rig_root_eye;
  EXPECT_EQ(calibration.unit.eye(root).ring, 1);  // the innermost ring
  EXPECT_NE(summary.rig.find("the centre eye 19 could not be calibrated"),
            std::string::npos);
  // Every other eye is reached from the root, and no longer keeps its
  // nominal pose.
  EXPECT_EQ(summary.rig_unreached_eyes, std::vector<int>({19}));
  const CameraUnit nominal = CameraUnit::Nominal(
      c.dataset.manifest.shell, c.dataset.manifest.sensor, 1000.0);
  int moved = 0;
  for (int id = 1; id < 19; ++id) {
    if (id == root) continue;
    moved += ComparePoses(calibration.unit.eye(id).eye_from_rig,
                          nominal.eye(id).eye_from_rig)
                 .translation_mm > 1e-6;
  }
  EXPECT_EQ(moved, 17);
}

TEST(CoverageTest, DegenerateCornersAreNotACalibration) {
  SimulatedCase c = Simulate(SmallConfig());
  for (Observation& o : c.dataset.observations) o.pixel = {100.0, 100.0};
  ZhangPairsOptions options;
  options.threads = 2;
  // No view carries geometry: nothing can be calibrated, by either method.
  EXPECT_NE(ZhangPairsCoverage(c.dataset, options).fatal.find("no eye"),
            std::string::npos);
  EXPECT_NE(GlobalCoverage(c.dataset, GlobalConfig()).fatal.find("no eye"),
            std::string::npos);
  const Calibration calibration = CalibrateZhangPairs(c.dataset, options);
  EXPECT_EQ(calibration.CalibratedEyeCount(), 0);
}

TEST(CoverageTest, AFitFarFromTheCornersIsNotACalibration) {
  // Corners scrambled within each view: the views have their spread, but
  // no camera maps the board onto them.
  SimulatedCase c = Simulate(SmallConfig());
  std::vector<Observation>& o = c.dataset.observations;
  for (size_t i = 0; i + 7 < o.size(); i += 7)
    std::swap(o[i].pixel, o[i + 7].pixel);
  for (size_t i = 0; i + 1 < o.size(); i += 3) {
    o[i].pixel = Eigen::Vector2d(o[i].pixel.y(), 380.0 - o[i].pixel.x());
  }
  ZhangPairsOptions options;
  options.threads = 2;
  const Calibration calibration = CalibrateZhangPairs(c.dataset, options);
  for (const EyeCalibration& e : calibration.eyes) {
    EXPECT_TRUE(!e.calibrated || e.rms_px <= options.max_rms_px) << e.id;
    if (!e.calibrated && e.failure.find("RMS") != std::string::npos) {
      EXPECT_NE(e.failure.find("do not fit a camera"), std::string::npos);
    }
  }
  EXPECT_LT(calibration.CalibratedEyeCount(), 19);
}

}  // namespace
}  // namespace omma
