// The split corner cost (analytic pose part, autodiff projection part)
// against autodiff of the whole chain, for every registered lens model.
#include "calib/cost_functions.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <vector>

#include "model/lens_models.h"
#include "model/pose.h"
#include "tests/calib/simulated_case.h"

namespace omma {
namespace {

// Relative to the largest entry of each Jacobian block (rounding only).
constexpr double kJacobianRelativeTolerance = 1e-9;
constexpr double kResidualTolerance = 1e-12;

class SplitCornerCostTest : public ::testing::TestWithParam<LensModelId> {};

TEST_P(SplitCornerCostTest, MatchesAutodiffOfTheWholeChain) {
  const LensModelId model = GetParam();
  std::mt19937 rng(7);
  std::normal_distribution<double> small(0.0, 1.0);
  // An eye 5 mm off the rig origin, tilted, a board 120 mm ahead, tilted,
  // sagging; distortion terms of a few percent so every column matters.
  std::vector<double> intrinsics(model.parameter_count());
  intrinsics[kFx] = 2800.0;
  intrinsics[kFy] = 2790.0;
  intrinsics[kCx] = 200.0;
  intrinsics[kCy] = 195.0;
  for (int k = kCoreParameterCount; k < model.parameter_count(); ++k) {
    intrinsics[k] = 0.05 * small(rng);
  }
  const Pose eye_from_rig = Pose::FromRotationVector(
      Eigen::Vector3d(0.05, -0.1, 0.02), Eigen::Vector3d(1.0, -2.0, 5.0));
  const Pose rig_from_board = Pose::FromRotationVector(
      Eigen::Vector3d(0.2, 0.1, -0.3), Eigen::Vector3d(-20.0, -15.0, 120.0));
  double eye_q[4], eye_t[3], board[7];
  eye_from_rig.ToArrays(eye_q, eye_t);
  rig_from_board.ToArrays(board, board + 4);
  double warp[2] = {0.7, -0.4};
  const Eigen::Vector3d point(31.0, 17.0, 0.0);
  const double* parameters[5] = {intrinsics.data(), eye_q, eye_t, board, warp};
  const int sizes[5] = {model.parameter_count(), 4, 3, 7, 2};
  std::unique_ptr<ceres::CostFunction> split(CreateCornerReprojectionError(
      model, Eigen::Vector2d(190.0, 210.0), point, 100.0, 80.0, 0.3, true));
  std::unique_ptr<ceres::CostFunction> whole(CreateCornerReprojectionError(
      model, Eigen::Vector2d(190.0, 210.0), point, 100.0, 80.0, 0.3, false));
  std::vector<std::vector<double>> j_split(5), j_whole(5);
  double* p_split[5];
  double* p_whole[5];
  for (int b = 0; b < 5; ++b) {
    j_split[b].resize(2 * sizes[b]);
    j_whole[b].resize(2 * sizes[b]);
    p_split[b] = j_split[b].data();
    p_whole[b] = j_whole[b].data();
  }
  double r_split[2], r_whole[2];
  ASSERT_TRUE(split->Evaluate(parameters, r_split, p_split));
  ASSERT_TRUE(whole->Evaluate(parameters, r_whole, p_whole));
  EXPECT_NEAR(r_split[0], r_whole[0], kResidualTolerance);
  EXPECT_NEAR(r_split[1], r_whole[1], kResidualTolerance);
  for (int b = 0; b < 5; ++b) {
    double largest = 0.0;
    for (double v : j_whole[b]) largest = std::max(largest, std::abs(v));
    ASSERT_GT(largest, 0.0) << "block " << b;
    for (size_t i = 0; i < j_whole[b].size(); ++i) {
      EXPECT_NEAR(j_split[b][i], j_whole[b][i],
                  kJacobianRelativeTolerance * largest)
          << "block " << b << " entry " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryLensModel, SplitCornerCostTest,
                         ::testing::ValuesIn(LensModelId::All()),
                         testing::LensModelTestName());

}  // namespace
}  // namespace omma
