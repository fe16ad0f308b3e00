#include "model/eye_camera.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace omma {

EyeIntrinsics::EyeIntrinsics()
    : parameters_(static_cast<size_t>(model_.parameter_count()), 0.0) {}

EyeIntrinsics::EyeIntrinsics(LensModelId model, Parameters parameters)
    : model_(model), parameters_(std::move(parameters)) {
  if (static_cast<int>(parameters_.size()) != model_.parameter_count()) {
    throw std::invalid_argument(
        std::string("lens model ") + model_.name() + " has " +
        std::to_string(model_.parameter_count()) + " parameters, got " +
        std::to_string(parameters_.size()));
  }
}

EyeIntrinsics EyeIntrinsics::Pinhole(double f, double cx, double cy,
                                     LensModelId model) {
  Parameters p(static_cast<size_t>(model.parameter_count()), 0.0);
  p[kFx] = f;
  p[kFy] = f;
  p[kCx] = cx;
  p[kCy] = cy;
  return EyeIntrinsics(model, p);
}

EyeIntrinsics EyeIntrinsics::WithoutDistortion(LensModelId model) const {
  Parameters p(static_cast<size_t>(model.parameter_count()), 0.0);
  std::copy(parameters_.begin(), parameters_.begin() + kCoreParameterCount,
            p.begin());
  return EyeIntrinsics(model, p);
}

std::vector<double> EyeIntrinsics::Distortion() const {
  return std::vector<double>(parameters_.begin() + kCoreParameterCount,
                             parameters_.end());
}

std::optional<Eigen::Vector2d> EyeIntrinsics::Project(
    const Eigen::Vector3d& point) const {
  Eigen::Vector2d pixel;
  const bool imaged = VisitLensModel(model_, [&](auto model) {
    return decltype(model)::Project(parameters_.data(), point.data(),
                                    pixel.data());
  });
  if (!imaged) return std::nullopt;
  return pixel;
}

std::optional<Eigen::Vector3d> EyeIntrinsics::Unproject(
    const Eigen::Vector2d& pixel) const {
  Eigen::Vector3d ray;
  const bool reached = VisitLensModel(model_, [&](auto model) {
    return decltype(model)::Unproject(parameters_.data(), pixel.data(),
                                      ray.data());
  });
  if (!reached) return std::nullopt;
  return ray;
}

}  // namespace omma
