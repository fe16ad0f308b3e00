#include "calib/cost_functions.h"

#include <cmath>

namespace omma {
namespace {

Eigen::Matrix3d Cross(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return m;
}

}  // namespace

Eigen::Matrix<double, 3, 4> QuaternionRotatePointJacobian(
    const double q[4], const Eigen::Vector3d& p) {
  const Eigen::Vector3d v(q[1], q[2], q[3]);
  const Eigen::Vector3d g = v.cross(p);
  Eigen::Matrix<double, 3, 4> j;
  j.col(0) = 2.0 * g;
  j.rightCols<3>() =
      -2.0 * q[0] * Cross(p) - 2.0 * Cross(g) - 2.0 * Cross(v) * Cross(p);
  return j;
}

CornerHuber CornerHuberTerms(double b, double s) {
  CornerHuber huber;
  if (s <= b * b) return huber;
  const double root = std::sqrt(s);
  huber.scale = std::sqrt(b / root);
  huber.slack = b * root - b * b;
  return huber;
}

Eigen::Matrix3d QuaternionRotationMatrix(const double q[4]) {
  Eigen::Matrix3d r;
  for (int c = 0; c < 3; ++c) {
    const double unit[3] = {c == 0 ? 1.0 : 0.0, c == 1 ? 1.0 : 0.0,
                            c == 2 ? 1.0 : 0.0};
    double column[3];
    QuaternionRotatePoint(q, unit, column);
    r.col(c) = Eigen::Vector3d(column[0], column[1], column[2]);
  }
  return r;
}

}  // namespace omma
