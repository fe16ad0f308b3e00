#include "model/pose.h"

#include <algorithm>
#include <cmath>

namespace omma {

namespace {

// Normalising an already unit quaternion may change its last bits; leaving
// those alone makes file round trips exact.
Eigen::Quaterniond Normalised(const Eigen::Quaterniond& q) {
  constexpr double kUnitTolerance = 2e-15;  // about 9 ulp
  return std::abs(q.squaredNorm() - 1.0) <= kUnitTolerance ? q : q.normalized();
}

}  // namespace

Pose::Pose(const Eigen::Quaterniond& rotation,
           const Eigen::Vector3d& translation)
    : rotation_(Normalised(rotation)), translation_(translation) {}

Pose::Pose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation)
    : Pose(Eigen::Quaterniond(rotation), translation) {}

Pose Pose::FromRotationVector(const Eigen::Vector3d& rotation_vector,
                              const Eigen::Vector3d& translation) {
  const double angle = rotation_vector.norm();
  if (angle < 1e-12) {
    // First-order quaternion; normalised by the constructor.
    const Eigen::Vector3d half = 0.5 * rotation_vector;
    return Pose(Eigen::Quaterniond(1.0, half.x(), half.y(), half.z()),
                translation);
  }
  return Pose(
      Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation_vector / angle)),
      translation);
}

Eigen::Vector3d Pose::RotationVector() const {
  // Choose the representative with w >= 0 so the angle is in [0, pi].
  Eigen::Quaterniond q = rotation_;
  if (q.w() < 0) q.coeffs() *= -1.0;
  const Eigen::Vector3d v = q.vec();
  const double sin_half = v.norm();
  if (sin_half < 1e-12) return 2.0 * v;
  const double angle = 2.0 * std::atan2(sin_half, q.w());
  return v * (angle / sin_half);
}

Pose Pose::Inverse() const {
  const Eigen::Quaterniond inverse = rotation_.conjugate();
  return Pose(inverse, -(inverse * translation_));
}

Pose Pose::operator*(const Pose& b_from_a) const {
  return Pose(rotation_ * b_from_a.rotation_,
              rotation_ * b_from_a.translation_ + translation_);
}

Eigen::Vector3d Pose::operator*(const Eigen::Vector3d& x_in_a) const {
  return rotation_ * x_in_a + translation_;
}

Eigen::Vector3d Pose::InverseTranslation() const {
  return -(rotation_.conjugate() * translation_);
}

void Pose::ToArrays(double quaternion_wxyz[4], double translation[3]) const {
  quaternion_wxyz[0] = rotation_.w();
  quaternion_wxyz[1] = rotation_.x();
  quaternion_wxyz[2] = rotation_.y();
  quaternion_wxyz[3] = rotation_.z();
  for (int i = 0; i < 3; ++i) translation[i] = translation_[i];
}

Pose Pose::FromArrays(const double quaternion_wxyz[4],
                      const double translation[3]) {
  return Pose(Eigen::Quaterniond(quaternion_wxyz[0], quaternion_wxyz[1],
                                 quaternion_wxyz[2], quaternion_wxyz[3]),
              Eigen::Vector3d(translation[0], translation[1], translation[2]));
}

double RotationAngle(const Eigen::Quaterniond& q) {
  // atan2 of |v| and |w| is accurate at both ends, unlike acos(w).
  return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
}

PoseDifference ComparePoses(const Pose& expected, const Pose& actual) {
  const Pose difference = expected.Inverse() * actual;
  return {RotationAngle(difference.rotation()),
          difference.translation().norm()};
}

nlohmann::json PoseToJson(const Pose& pose) {
  const Eigen::Quaterniond& q = pose.rotation();
  const Eigen::Vector3d& t = pose.translation();
  return {{"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"translation_mm", {t.x(), t.y(), t.z()}}};
}

Pose PoseFromJson(const JsonNode& node) {
  const std::vector<double> q = node["quaternion_wxyz"].Numbers(4);
  const JsonNode translation = node["translation_mm"];
  if (translation.Size() != 3)
    translation.Fail("expected an array of 3 numbers");
  // 1000 km: beyond any scene, and no square of it overflows.
  const NumberRange length = NumberRange::In(-1e9, 1e9);
  const std::vector<double> t = {translation[0].Number(length),
                                 translation[1].Number(length),
                                 translation[2].Number(length)};
  const double norm =
      std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (std::abs(norm - 1.0) > 1e-6) {
    node["quaternion_wxyz"].Fail("expected a unit quaternion, norm is " +
                                 std::to_string(norm));
  }
  return Pose::FromArrays(q.data(), t.data());
}

}  // namespace omma
