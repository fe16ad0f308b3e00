#include "model/eye_parameters.h"

#include <stdexcept>
#include <string>

namespace omma {

Eye StepEyeParameter(const Eye& eye, int k, double step) {
  const EyeParameterLayout layout(eye.intrinsics.model());
  if (k < 0 || k >= layout.dimension()) {
    throw std::out_of_range("eye parameter " + std::to_string(k) + " of " +
                            std::to_string(layout.dimension()));
  }
  Eye moved = eye;
  if (k < layout.rotation()) {
    moved.intrinsics.mutable_parameters()[k] += step;
    return moved;
  }
  const Pose rig_from_eye = eye.eye_from_rig.Inverse();
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre = rig_from_eye.translation();
  if (k < layout.position()) {
    rotation[k - layout.rotation()] = step;
  } else {
    centre[k - layout.position()] += step;
  }
  const Pose rotated =
      Pose::FromRotationVector(rotation, Eigen::Vector3d::Zero()) *
      Pose(rig_from_eye.rotation(), Eigen::Vector3d::Zero());
  moved.eye_from_rig = Pose(rotated.rotation(), centre).Inverse();
  return moved;
}

Eigen::Matrix<double, 6, 6> EyePoseJacobian(const Pose& eye_from_rig) {
  const Eigen::Matrix3d r_transpose = eye_from_rig.RotationMatrix().transpose();
  const Eigen::Vector3d& t = eye_from_rig.translation();
  Eigen::Matrix3d cross_t;
  cross_t << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  Eigen::Matrix<double, 6, 6> j = Eigen::Matrix<double, 6, 6>::Zero();
  j.block<3, 3>(0, 0) = -r_transpose;
  j.block<3, 3>(3, 0) = -r_transpose * cross_t;
  j.block<3, 3>(3, 3) = -r_transpose;
  return j;
}

}  // namespace omma
