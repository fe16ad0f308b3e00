#include "model/lens_fit.h"

// TinySolver leaves its cost unset when the first evaluation fails, which
// GCC reports once inlined (-Wmaybe-uninitialized); Fit() evaluates the
// start before solving, so that path is never taken.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <ceres/tiny_solver.h>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#include <ceres/tiny_solver_autodiff_function.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace omma {
namespace {

constexpr double kGridStepPx = 6.0;
constexpr int kRimPoints = 360;
constexpr size_t kMinSamples = 100;
// The fit stops when a step is below kRelativeStep (|parameters| +
// kRelativeStep), or after kMaxIterations trial steps (TinySolver counts the
// rejected ones too). Its other stops are off: its function tolerance is
// absolute, not relative, and its gradient stop (and the default step
// tolerance, 1e-8 relative, which the focal lengths dominate) end the
// ill-conditioned fits early, e.g. kb4 in opencv8 at 5e-8 px RMS instead of
// 1e-10 px.
constexpr int kMaxIterations = 200;
constexpr double kRelativeStep = 1e-14;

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

// Stacked fitted - source pixels of the samples, in the target `Model`
// (for ceres::TinySolverAutoDiffFunction). Whether a model can image a ray
// depends on the ray alone (model/lens/lens_model.h: a point behind a
// pinhole eye), so it is checked once, before the fit.
template <typename Model>
struct ProjectionResiduals {
  const std::vector<Sample>& samples;

  int NumResiduals() const { return 2 * static_cast<int>(samples.size()); }

  template <typename T>
  bool operator()(const T* parameters, T* residuals) const {
    for (size_t i = 0; i < samples.size(); ++i) {
      const Eigen::Vector3d& ray = samples[i].ray;
      const T point[3] = {T(ray.x()), T(ray.y()), T(ray.z())};
      T pixel[2];
      if (!Model::Project(parameters, point, pixel)) return false;
      residuals[2 * i] = pixel[0] - samples[i].pixel.x();
      residuals[2 * i + 1] = pixel[1] - samples[i].pixel.y();
    }
    return true;
  }
};

// Levenberg-Marquardt (ceres::TinySolver, autodiff Jacobians, its Jacobi
// scaling of the columns) from `start`; nested: `start` is the answer.
template <typename Model>
LensFit Fit(const std::vector<Sample>& samples,
            const EyeIntrinsics::Parameters& start, bool nested) {
  constexpr int kParameters = Model::kParameterCount;
  using Function =
      ceres::TinySolverAutoDiffFunction<ProjectionResiduals<Model>,
                                        Eigen::Dynamic, kParameters>;
  const ProjectionResiduals<Model> residuals{samples};
  Eigen::Matrix<double, kParameters, 1> x =
      Eigen::Map<const Eigen::Matrix<double, kParameters, 1>>(start.data());
  Eigen::VectorXd r(residuals.NumResiduals());
  if (!residuals(x.data(), r.data())) {
    throw std::invalid_argument(std::string("FitLensModel: ") + Model::kName +
                                " cannot image the source's rays");
  }
  if (!nested) {
    const Function function(residuals);
    ceres::TinySolver<Function> solver;
    solver.options.max_num_iterations = kMaxIterations;
    solver.options.parameter_tolerance = kRelativeStep;
    solver.options.function_tolerance = 0.0;
    solver.options.gradient_tolerance = 0.0;
    solver.options.cost_threshold = 0.0;
    solver.Solve(function, &x);
    residuals(x.data(), r.data());
  }
  LensFit fit{EyeIntrinsics(
                  LensModelId::Of<Model>(),
                  EyeIntrinsics::Parameters(x.data(), x.data() + kParameters)),
              0.0, 0.0};
  const Eigen::Index points = r.size() / 2;
  for (Eigen::Index i = 0; i < points; ++i) {
    fit.max_px = std::max(fit.max_px, r.segment<2>(2 * i).norm());
  }
  fit.rms_px = std::sqrt(r.squaredNorm() / static_cast<double>(points));
  return fit;
}

}  // namespace

LensFit FitLensModel(const EyeIntrinsics& source, LensModelId target,
                     const Eigen::Vector2d& centre_px, double radius_px) {
  const std::vector<Sample> samples = DiscSamples(source, centre_px, radius_px);
  if (samples.size() < kMinSamples) {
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
  return VisitLensModel(target, [&](auto model) {
    return Fit<decltype(model)>(samples, start, nested);
  });
}

}  // namespace omma
