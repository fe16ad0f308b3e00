#include "model/eye_parameters.h"

#include <gtest/gtest.h>

#include "model/shell_layout.h"

namespace omma {
namespace {

// Central differences of smooth maps of order-one values with a 1e-6 step.
constexpr double kDerivativeTolerance = 1e-7;

// An eye off its nominal pose, with every opencv8 parameter set.
Eye ExampleEye() {
  Eye eye;
  eye.id = 3;
  eye.intrinsics = EyeIntrinsics(LensModelId::Of<OpenCv8Lens>(),
                                 {1552.0, 1547.5, 193.2, 189.4, -0.05, 0.1,
                                  5e-4, -3e-4, 0.3, 0.4, -0.8, 1.5});
  eye.eye_from_rig =
      Pose::FromRotationVector({0.3, -0.2, 0.1}, {1.5, -2.0, 41.0});
  return eye;
}

// theta(moved) - theta(reference) in the layout of eye_parameters.h:
// intrinsics difference, w with rig_from_moved = exp(w) rig_from_reference,
// centre difference.
Eigen::VectorXd ParameterDifference(const Eye& reference, const Eye& moved) {
  const EyeParameterLayout layout(reference.intrinsics.model());
  Eigen::VectorXd d(layout.dimension());
  for (int k = 0; k < layout.intrinsic_count(); ++k) {
    d[k] =
        moved.intrinsics.parameters()[k] - reference.intrinsics.parameters()[k];
  }
  const Pose rig_from_reference = reference.eye_from_rig.Inverse();
  const Pose rig_from_moved = moved.eye_from_rig.Inverse();
  d.segment<3>(layout.rotation()) =
      Pose(rig_from_moved.rotation() * rig_from_reference.rotation().inverse(),
           Eigen::Vector3d::Zero())
          .RotationVector();
  d.segment<3>(layout.position()) =
      rig_from_moved.translation() - rig_from_reference.translation();
  return d;
}

TEST(EyeParametersTest, LayoutFollowsTheLensModel) {
  const EyeParameterLayout five(LensModelId::Of<OpenCv5Lens>());
  EXPECT_EQ(five.dimension(), 15);
  EXPECT_EQ(five.rotation(), 9);
  EXPECT_EQ(five.position(), 12);
  const EyeParameterLayout twelve(LensModelId::Of<OpenCv12Lens>());
  EXPECT_EQ(twelve.dimension(), 22);
  EXPECT_EQ(twelve.position(), 19);
}

TEST(EyeParametersTest, AStepMovesExactlyItsParameter) {
  const Eye eye = ExampleEye();
  const EyeParameterLayout layout(eye.intrinsics.model());
  constexpr double kStep = 1e-3;
  for (int k = 0; k < layout.dimension(); ++k) {
    const Eigen::VectorXd d =
        ParameterDifference(eye, StepEyeParameter(eye, k, kStep));
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(layout.dimension());
    expected[k] = kStep;
    EXPECT_LT((d - expected).norm(), 1e-12) << "parameter " << k;
  }
  EXPECT_THROW(StepEyeParameter(eye, layout.dimension(), kStep),
               std::out_of_range);
}

// EyePoseJacobian is the derivative of theta under a solver's update
// R -> exp(phi) R, t -> t + dt of eye_from_rig = (R, t).
TEST(EyeParametersTest, PoseJacobianMatchesTheParameterisation) {
  const Eye eye = ExampleEye();
  const EyeParameterLayout layout(eye.intrinsics.model());
  const Eigen::Matrix<double, 6, 6> jacobian =
      EyePoseJacobian(eye.eye_from_rig);
  constexpr double kStep = 1e-6;
  for (int j = 0; j < 6; ++j) {
    Eigen::VectorXd ends[2];
    for (int side = 0; side < 2; ++side) {
      const double h = side == 0 ? kStep : -kStep;
      Eigen::Vector3d phi = Eigen::Vector3d::Zero();
      Eigen::Vector3d dt = Eigen::Vector3d::Zero();
      (j < 3 ? phi[j] : dt[j - 3]) = h;
      Eye moved = eye;
      moved.eye_from_rig = Pose(
          Pose::FromRotationVector(phi, Eigen::Vector3d::Zero()).rotation() *
              eye.eye_from_rig.rotation(),
          eye.eye_from_rig.translation() + dt);
      ends[side] = ParameterDifference(eye, moved);
    }
    const Eigen::VectorXd numeric = (ends[0] - ends[1]) / (2 * kStep);
    EXPECT_LT(numeric.head(layout.intrinsic_count()).norm(), 1e-12);
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(jacobian(i, j), numeric[layout.rotation() + i],
                  kDerivativeTolerance *
                      std::max(1.0, std::abs(numeric[layout.rotation() + i])))
          << "row " << i << " column " << j;
    }
  }
}

}  // namespace
}  // namespace omma
