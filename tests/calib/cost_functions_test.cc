// The split corner cost (analytic pose part, autodiff projection part)
// against autodiff of the whole chain, for every registered lens model;
// the view cost (many corners, Huber's loss per corner) against one cost
// and one loss per corner.
#include "calib/cost_functions.h"

#include <ceres/loss_function.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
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

// A view's block with Huber's loss per corner carries the cost, gradient
// and Gauss-Newton matrix of one Ceres HuberLoss per corner (the block's
// last row holds the loss's slack), and Residuals() gives the corners'
// residuals without the loss.
TEST(ViewCostTest, CarriesPerCornerHuberLossesExactly) {
  constexpr double kRelativeTolerance = 1e-12;
  constexpr double kSigmaPx = 0.3, kHuberSigmas = 3.0;
  const LensModelId model;  // opencv5
  std::vector<double> intrinsics(model.parameter_count(), 0.0);
  intrinsics[kFx] = 2800.0;
  intrinsics[kFy] = 2790.0;
  intrinsics[kCx] = 200.0;
  intrinsics[kCy] = 195.0;
  intrinsics[kCoreParameterCount] = -0.05;
  double eye_q[4], eye_t[3], board[7];
  Pose::FromRotationVector(Eigen::Vector3d(0.05, -0.1, 0.02),
                           Eigen::Vector3d(1.0, -2.0, 5.0))
      .ToArrays(eye_q, eye_t);
  Pose::FromRotationVector(Eigen::Vector3d(0.2, 0.1, -0.3),
                           Eigen::Vector3d(-20.0, -15.0, 120.0))
      .ToArrays(board, board + 4);
  double warp[2] = {0.7, -0.4};
  const double* parameters[5] = {intrinsics.data(), eye_q, eye_t, board, warp};
  const int sizes[5] = {model.parameter_count(), 4, 3, 7, 2};
  // Offsets from the projection in px: two inliers, two beyond 3 sigma.
  const std::vector<Eigen::Vector3d> points = {{31.0, 17.0, 0.0},
                                               {12.0, 40.0, 0.0},
                                               {50.0, 5.0, 0.0},
                                               {22.0, 22.0, 0.0}};
  const std::vector<Eigen::Vector2d> offsets = {
      {0.1, -0.2}, {0.3, 0.2}, {4.0, -3.0}, {-0.5, 2.5}};
  std::vector<ViewCorner> corners;
  for (size_t i = 0; i < points.size(); ++i) {
    std::unique_ptr<ceres::CostFunction> at_origin(
        CreateCornerReprojectionError(model, Eigen::Vector2d::Zero(), points[i],
                                      100.0, 80.0, 1.0));
    double projected[2];
    ASSERT_TRUE(at_origin->Evaluate(parameters, projected, nullptr));
    corners.push_back(
        {Eigen::Vector2d(projected[0], projected[1]) + offsets[i], points[i]});
  }
  std::unique_ptr<ViewCost> view(CreateViewReprojectionCost(
      model, corners, 100.0, 80.0, kSigmaPx, kHuberSigmas));
  const int rows = view->num_residuals();
  ASSERT_EQ(rows, 2 * static_cast<int>(corners.size()) + 1);
  ASSERT_EQ(view->corner_count(), static_cast<int>(corners.size()));
  std::vector<double> residuals(rows);
  std::vector<std::vector<double>> jacobians(5);
  double* jacobian_pointers[5];
  for (int b = 0; b < 5; ++b) {
    jacobians[b].assign(rows * sizes[b], 0.0);
    jacobian_pointers[b] = jacobians[b].data();
  }
  ASSERT_TRUE(view->Evaluate(parameters, residuals.data(), jacobian_pointers));
  std::vector<double> raw(2 * corners.size());
  ASSERT_TRUE(view->Residuals(parameters, raw.data()));

  // The references: one split cost and one HuberLoss per corner.
  const ceres::HuberLoss loss(kHuberSigmas);
  double cost = 0.0;
  std::vector<Eigen::VectorXd> gradient(5);
  for (int b = 0; b < 5; ++b) gradient[b] = Eigen::VectorXd::Zero(sizes[b]);
  Eigen::MatrixXd gauss_newton_intrinsics_board =
      Eigen::MatrixXd::Zero(sizes[0], sizes[3]);
  int outliers = 0;
  for (size_t i = 0; i < corners.size(); ++i) {
    std::unique_ptr<ceres::CostFunction> single(CreateCornerReprojectionError(
        model, corners[i].observed, points[i], 100.0, 80.0, kSigmaPx));
    double r[2];
    std::vector<std::vector<double>> j(5);
    double* jp[5];
    for (int b = 0; b < 5; ++b) {
      j[b].resize(2 * sizes[b]);
      jp[b] = j[b].data();
    }
    ASSERT_TRUE(single->Evaluate(parameters, r, jp));
    EXPECT_NEAR(raw[2 * i], r[0], kRelativeTolerance * std::abs(r[0]));
    EXPECT_NEAR(raw[2 * i + 1], r[1], kRelativeTolerance * std::abs(r[1]));
    double rho[3];
    loss.Evaluate(r[0] * r[0] + r[1] * r[1], rho);
    outliers += rho[1] < 1.0;
    cost += 0.5 * rho[0];
    const Eigen::Vector2d residual(r[0], r[1]);
    for (int b = 0; b < 5; ++b) {
      const Eigen::Map<
          const Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor>>
          jb(j[b].data(), 2, sizes[b]);
      gradient[b] += rho[1] * jb.transpose() * residual;
    }
    const Eigen::Map<
        const Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor>>
        ji(j[0].data(), 2, sizes[0]), jb(j[3].data(), 2, sizes[3]);
    gauss_newton_intrinsics_board += rho[1] * ji.transpose() * jb;
  }
  ASSERT_EQ(outliers, 2);
  double block_cost = 0.0;
  for (double r : residuals) block_cost += 0.5 * r * r;
  EXPECT_NEAR(block_cost, cost, kRelativeTolerance * cost);
  const Eigen::Map<const Eigen::VectorXd> r(residuals.data(), rows);
  for (int b = 0; b < 5; ++b) {
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                         Eigen::RowMajor>>
        jb(jacobians[b].data(), rows, sizes[b]);
    const Eigen::VectorXd block_gradient = jb.transpose() * r;
    EXPECT_LE((block_gradient - gradient[b]).norm(),
              kRelativeTolerance * gradient[b].norm())
        << "block " << b;
  }
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                       Eigen::RowMajor>>
      ji(jacobians[0].data(), rows, sizes[0]),
      jb(jacobians[3].data(), rows, sizes[3]);
  const Eigen::MatrixXd block_gauss_newton = ji.transpose() * jb;
  EXPECT_LE((block_gauss_newton - gauss_newton_intrinsics_board).norm(),
            kRelativeTolerance * gauss_newton_intrinsics_board.norm());
}

}  // namespace
}  // namespace omma
