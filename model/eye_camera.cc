#include "model/eye_camera.h"

#include <Eigen/LU>

namespace omma {

EyeIntrinsics EyeIntrinsics::Pinhole(double f, double cx, double cy) {
  Parameters p{};
  p[kFx] = f;
  p[kFy] = f;
  p[kCx] = cx;
  p[kCy] = cy;
  return EyeIntrinsics(p);
}

bool EyeIntrinsics::HasUnmodelledTerms() const {
  for (double c : unmodelled_) {
    if (c != 0.0) return true;
  }
  return false;
}

std::array<double, 5> EyeIntrinsics::OpenCvDistortion() const {
  return {parameters_[kK1], parameters_[kK2], parameters_[kP1],
          parameters_[kP2], parameters_[kK3]};
}

std::optional<Eigen::Vector2d> EyeIntrinsics::Project(
    const Eigen::Vector3d& point) const {
  Eigen::Vector2d pixel;
  if (!ProjectToPixel(parameters_.data(),
                      HasUnmodelledTerms() ? unmodelled_.data() : nullptr,
                      point.data(), pixel.data())) {
    return std::nullopt;
  }
  return pixel;
}

std::optional<Eigen::Vector3d> EyeIntrinsics::Unproject(
    const Eigen::Vector2d& pixel) const {
  const double* unmodelled =
      HasUnmodelledTerms() ? unmodelled_.data() : nullptr;
  const Eigen::Vector2d target((pixel.x() - cx()) / fx(),
                               (pixel.y() - cy()) / fy());
  const auto distort = [&](const Eigen::Vector2d& p) {
    Eigen::Vector2d d;
    Distort(parameters_.data(), unmodelled, p.x(), p.y(), &d.x(), &d.y());
    return d;
  };
  constexpr double kTolerance = 1e-12;
  constexpr double kStep = 1e-7;  // central differences: error ~ kStep^2
  constexpr int kMaxIterations = 50;
  Eigen::Vector2d estimate = target;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    const Eigen::Vector2d residual = distort(estimate) - target;
    if (residual.norm() < kTolerance) {
      return Eigen::Vector3d(estimate.x(), estimate.y(), 1.0);
    }
    Eigen::Matrix2d jacobian;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d step = Eigen::Vector2d::Zero();
      step[j] = kStep;
      jacobian.col(j) =
          (distort(estimate + step) - distort(estimate - step)) / (2 * kStep);
    }
    const Eigen::FullPivLU<Eigen::Matrix2d> lu(jacobian);
    if (!lu.isInvertible()) return std::nullopt;
    estimate -= lu.solve(residual);
  }
  return std::nullopt;
}

}  // namespace omma
