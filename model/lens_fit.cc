#include "model/lens_fit.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace omma {
namespace {

constexpr double kGridStepPx = 6.0;
constexpr int kRimPoints = 360;
constexpr int kMaxIterations = 100;
// Stop when a step lowers the cost by less than this fraction.
constexpr double kRelativeDecrease = 1e-14;

struct Sample {
  Eigen::Vector3d ray;
  Eigen::Vector2d pixel;
};

std::vector<Sample> DiscSamples(const EyeIntrinsics& source,
                                const Eigen::Vector2d& centre, double radius) {
  std::vector<Eigen::Vector2d> pixels;
  const int half = static_cast<int>(std::floor(radius / kGridStepPx));
  for (int j = -half; j <= half; ++j) {
    for (int i = -half; i <= half; ++i) {
      const Eigen::Vector2d offset(i * kGridStepPx, j * kGridStepPx);
      if (offset.norm() <= radius) pixels.push_back(centre + offset);
    }
  }
  for (int k = 0; k < kRimPoints; ++k) {
    const double a = 2.0 * M_PI * k / kRimPoints;
    pixels.push_back(centre +
                     radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  std::vector<Sample> samples;
  for (const Eigen::Vector2d& pixel : pixels) {
    const std::optional<Eigen::Vector3d> ray = source.Unproject(pixel);
    if (ray) samples.push_back({*ray, pixel});
  }
  return samples;
}

// Stacked fitted - source pixels; false where the target cannot image a
// ray.
bool Residuals(const EyeIntrinsics& eye, const std::vector<Sample>& samples,
               Eigen::VectorXd* r) {
  r->resize(2 * static_cast<Eigen::Index>(samples.size()));
  for (size_t i = 0; i < samples.size(); ++i) {
    const std::optional<Eigen::Vector2d> pixel = eye.Project(samples[i].ray);
    if (!pixel) return false;
    r->segment<2>(2 * static_cast<Eigen::Index>(i)) = *pixel - samples[i].pixel;
  }
  return true;
}

}  // namespace

LensFit FitLensModel(const EyeIntrinsics& source, LensModelId target,
                     const Eigen::Vector2d& centre_px, double radius_px) {
  const std::vector<Sample> samples = DiscSamples(source, centre_px, radius_px);
  if (samples.size() < 100) {
    throw std::invalid_argument(
        "FitLensModel: the source eye unprojects too few pixels of its disc");
  }
  // A target that nests the source carries it exactly (zero padded);
  // otherwise the fit starts from the source's core.
  const bool nested =
      source.model() == target ||
      (source.model().opencv().family == OpenCvCounterpart::kPinhole &&
       target.opencv().family == OpenCvCounterpart::kPinhole &&
       source.model().parameter_count() <= target.parameter_count());
  EyeIntrinsics::Parameters start =
      source.WithoutDistortion(target).parameters();
  if (nested) {
    std::copy(source.parameters().begin(), source.parameters().end(),
              start.begin());
  }
  EyeIntrinsics eye(target, start);
  const int n = target.parameter_count();
  Eigen::VectorXd r;
  if (!Residuals(eye, samples, &r)) {
    throw std::invalid_argument(std::string("FitLensModel: ") + target.name() +
                                " cannot image the source's rays");
  }
  double cost = r.squaredNorm();
  double lambda = 1e-6;
  for (int iteration = 0; iteration < kMaxIterations && !nested; ++iteration) {
    // Central differences with steps scaled to each parameter's size.
    Eigen::MatrixXd jacobian(r.size(), n);
    for (int k = 0; k < n; ++k) {
      const double value = eye.parameters()[k];
      const double step = 1e-6 * std::max(1.0, std::abs(value));
      EyeIntrinsics plus = eye, minus = eye;
      plus.mutable_parameters()[k] = value + step;
      minus.mutable_parameters()[k] = value - step;
      Eigen::VectorXd r_plus, r_minus;
      if (!Residuals(plus, samples, &r_plus) ||
          !Residuals(minus, samples, &r_minus)) {
        jacobian.col(k).setZero();
        continue;
      }
      jacobian.col(k) = (r_plus - r_minus) / (2 * step);
    }
    // Jacobi scaling: the distortion columns are orders of magnitude
    // smaller than the focal columns.
    const Eigen::VectorXd scale =
        jacobian.colwise().norm().transpose().cwiseMax(1e-300);
    const Eigen::MatrixXd scaled = jacobian * scale.cwiseInverse().asDiagonal();
    const Eigen::MatrixXd normal = scaled.transpose() * scaled;
    const Eigen::VectorXd gradient = scaled.transpose() * r;
    bool improved = false;
    for (int attempt = 0; attempt < 20 && !improved; ++attempt) {
      Eigen::MatrixXd damped = normal;
      damped.diagonal().array() += lambda;
      const Eigen::VectorXd step =
          -(damped.ldlt().solve(gradient).array() / scale.array()).matrix();
      EyeIntrinsics candidate = eye;
      for (int k = 0; k < n; ++k) candidate.mutable_parameters()[k] += step[k];
      Eigen::VectorXd r_candidate;
      if (Residuals(candidate, samples, &r_candidate) &&
          r_candidate.squaredNorm() < cost) {
        const double decrease = cost - r_candidate.squaredNorm();
        eye = candidate;
        r = r_candidate;
        cost = r.squaredNorm();
        lambda = std::max(1e-12, lambda * 0.1);
        improved = true;
        if (decrease < kRelativeDecrease * (cost + decrease))
          iteration = kMaxIterations;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) break;
  }
  LensFit fit{eye, 0.0, 0.0};
  const Eigen::Index points = r.size() / 2;
  for (Eigen::Index i = 0; i < points; ++i) {
    fit.max_px = std::max(fit.max_px, r.segment<2>(2 * i).norm());
  }
  fit.rms_px = std::sqrt(cost / static_cast<double>(points));
  return fit;
}

}  // namespace omma
