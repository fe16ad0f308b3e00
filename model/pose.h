// Rigid poses named b_from_a: x_in_b = b_from_a * x_in_a.
//
// Rotation as a unit quaternion, stored (w, x, y, z) when flattened, the
// layout of ceres::QuaternionManifold; translation in millimetres.
#ifndef OMMA_MODEL_POSE_H_
#define OMMA_MODEL_POSE_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "model/file_io.h"

namespace omma {

// out = q * p * conj(q) for a unit quaternion q = (w, x, y, z); templated so
// Ceres autodiff can differentiate through it. Uses the two-cross-product
// form  p + 2 w (v x p) + 2 v x (v x p),  v = (x, y, z). Templates call it
// qualified (omma::), so that ceres/rotation.h's function of the same name,
// which argument-dependent lookup finds for ceres::Jet, is no candidate.
template <typename T>
void QuaternionRotatePoint(const T q[4], const T p[3], T out[3]) {
  const T uv0 = q[2] * p[2] - q[3] * p[1];
  const T uv1 = q[3] * p[0] - q[1] * p[2];
  const T uv2 = q[1] * p[1] - q[2] * p[0];
  const T uuv0 = q[2] * uv2 - q[3] * uv1;
  const T uuv1 = q[3] * uv0 - q[1] * uv2;
  const T uuv2 = q[1] * uv1 - q[2] * uv0;
  out[0] = p[0] + T(2) * (q[0] * uv0 + uuv0);
  out[1] = p[1] + T(2) * (q[0] * uv1 + uuv1);
  out[2] = p[2] + T(2) * (q[0] * uv2 + uuv2);
}

// out = R(q) p + t.
template <typename T>
void TransformPoint(const T q[4], const T t[3], const T p[3], T out[3]) {
  omma::QuaternionRotatePoint(q, p, out);
  out[0] += t[0];
  out[1] += t[1];
  out[2] += t[2];
}

class Pose {
 public:
  Pose() : rotation_(Eigen::Quaterniond::Identity()), translation_(0, 0, 0) {}
  // The quaternion is normalised.
  Pose(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation);
  Pose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation);

  static Pose Identity() { return Pose(); }
  // Rotation vector (axis * angle, radians) and translation.
  static Pose FromRotationVector(const Eigen::Vector3d& rotation_vector,
                                 const Eigen::Vector3d& translation);

  const Eigen::Quaterniond& rotation() const { return rotation_; }
  const Eigen::Vector3d& translation() const { return translation_; }
  Eigen::Matrix3d RotationMatrix() const {
    return rotation_.toRotationMatrix();
  }
  Eigen::Vector3d RotationVector() const;

  Pose Inverse() const;
  // (c_from_b * b_from_a) = c_from_a.
  Pose operator*(const Pose& b_from_a) const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& x_in_a) const;

  // The position of frame a's origin expressed in frame b is translation();
  // this returns the position of frame b's origin in frame a (the "centre").
  Eigen::Vector3d InverseTranslation() const;

  // Flattened as (qw, qx, qy, qz) and (tx, ty, tz) for parameter blocks.
  void ToArrays(double quaternion_wxyz[4], double translation[3]) const;
  static Pose FromArrays(const double quaternion_wxyz[4],
                         const double translation[3]);

 private:
  Eigen::Quaterniond rotation_;
  Eigen::Vector3d translation_;
};

// Angle of the rotation (radians, in [0, pi]); robust near 0 and pi.
double RotationAngle(const Eigen::Quaterniond& q);

// Rotation angle (radians) and translation norm (mm) of
// expected^-1 * actual: the error measure of docs/validation.md.
struct PoseDifference {
  double rotation_rad;
  double translation_mm;
};
PoseDifference ComparePoses(const Pose& expected, const Pose& actual);

// {"quaternion_wxyz": [w, x, y, z], "translation_mm": [x, y, z]}; the
// quaternion must have unit norm to 1e-6.
nlohmann::json PoseToJson(const Pose& pose);
Pose PoseFromJson(const JsonNode& node);

}  // namespace omma

#endif  // OMMA_MODEL_POSE_H_
