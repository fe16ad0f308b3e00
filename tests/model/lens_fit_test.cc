// FitLensModel: a nesting target carries the source as it is, a target
// that can image like the source does so to the sample's rounding, and a
// target that cannot is fitted to its least-squares optimum.
#include "model/lens_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

namespace omma {
namespace {

constexpr double kDiscRadiusPx = 190.0;
constexpr double kCheckStepPx = 4.0;
// An exact fit's residual is the source's unprojection error (its Newton
// iteration stops at 1e-12 in normalised units, ~1.6e-9 px; measured RMS
// 1e-10 .. 2e-10 px, largest 1.5e-9 px).
constexpr double kExactFitPx = 1e-8;
// kb4 has no tangential terms: the best kb4 eye of ExamplePinhole() misses
// it by 0.0312 px RMS, 0.0672 px at most (measured, both solvers this fit
// has had); a fit stopped short of the optimum is worse.
constexpr double kKb4OfPinholeRmsPx = 0.03121;
constexpr double kKb4OfPinholeMaxPx = 0.0673;

// An eye of the paper-default unit (f ~ 1550 px) in the OpenCV `model`,
// with opencv5's terms and, for the richer models, `rational` k4 k5 k6.
EyeIntrinsics ExamplePinhole(LensModelId model, double rational = 0.0) {
  EyeIntrinsics::Parameters p(model.parameter_count(), 0.0);
  p[kFx] = 1552.0;
  p[kFy] = 1547.5;
  p[kCx] = 193.2;
  p[kCy] = 189.4;
  p[kK1] = -0.11;
  p[kK2] = 0.32;
  p[kP1] = 0.0012;
  p[kP2] = -0.0009;
  p[kK3] = 0.05;
  for (int k = kK4; k <= kK6 && k < model.parameter_count(); ++k) {
    p[k] = rational;
  }
  return EyeIntrinsics(model, p);
}

EyeIntrinsics ExampleFisheye() {
  return EyeIntrinsics(LensModelId::Of<Kb4Lens>(),
                       {1552.0, 1547.5, 193.2, 189.4, -0.03, 0.2, -0.5, 0.4});
}

Eigen::Vector2d Centre(const EyeIntrinsics& eye) {
  return {eye.cx(), eye.cy()};
}

// Largest |fitted(ray) - pixel| over a grid of the disc, the rays
// unprojected by `source`.
double LargestDifferencePx(const EyeIntrinsics& source,
                           const EyeIntrinsics& fitted) {
  double largest = 0.0;
  for (double y = -kDiscRadiusPx; y <= kDiscRadiusPx; y += kCheckStepPx) {
    for (double x = -kDiscRadiusPx; x <= kDiscRadiusPx; x += kCheckStepPx) {
      if (x * x + y * y > kDiscRadiusPx * kDiscRadiusPx) continue;
      const Eigen::Vector2d pixel = Centre(source) + Eigen::Vector2d(x, y);
      const std::optional<Eigen::Vector3d> ray = source.Unproject(pixel);
      if (!ray) continue;
      const std::optional<Eigen::Vector2d> image = fitted.Project(*ray);
      largest = std::max(largest, image ? (*image - pixel).norm() : 1e9);
    }
  }
  return largest;
}

TEST(LensFitTest, ANestingTargetCarriesTheSourceZeroPadded) {
  const EyeIntrinsics source = ExamplePinhole(LensModelId::Of<OpenCv5Lens>());
  const LensFit fit = FitLensModel(source, LensModelId::Of<OpenCv8Lens>(),
                                   Centre(source), kDiscRadiusPx);
  ASSERT_EQ(fit.intrinsics.model(), LensModelId::Of<OpenCv8Lens>());
  EyeIntrinsics::Parameters padded = source.parameters();
  padded.resize(OpenCv8Lens::kParameterCount, 0.0);
  EXPECT_EQ(fit.intrinsics.parameters(), padded);
  EXPECT_LT(fit.max_px, kExactFitPx);
}

// opencv8 with k4 = k5 = k6 = 0 is an opencv5 eye that opencv5 does not
// nest by count: the solver must find it from opencv5's core.
TEST(LensFitTest, ATargetThatCanImageLikeTheSourceIsFittedExactly) {
  const EyeIntrinsics source = ExamplePinhole(LensModelId::Of<OpenCv8Lens>());
  const LensFit fit = FitLensModel(source, LensModelId::Of<OpenCv5Lens>(),
                                   Centre(source), kDiscRadiusPx);
  EXPECT_LT(fit.rms_px, kExactFitPx);
  EXPECT_LT(fit.max_px, kExactFitPx);
  EXPECT_LT(LargestDifferencePx(source, fit.intrinsics), kExactFitPx);
}

// opencv8's rational terms image a kb4 eye of this field to rounding, but
// only along an ill-conditioned valley (k3 against k6): a solver that stops
// on a small gradient ends at ~5e-8 px RMS.
TEST(LensFitTest, AnIllConditionedFitReachesTheBottomOfItsValley) {
  const EyeIntrinsics source = ExampleFisheye();
  const LensFit fit = FitLensModel(source, LensModelId::Of<OpenCv8Lens>(),
                                   Centre(source), kDiscRadiusPx);
  EXPECT_LT(fit.rms_px, kExactFitPx);
  EXPECT_LT(LargestDifferencePx(source, fit.intrinsics), kExactFitPx);
}

TEST(LensFitTest, ATargetThatCannotImageLikeTheSourceIsAtItsOptimum) {
  const EyeIntrinsics source = ExamplePinhole(LensModelId::Of<OpenCv5Lens>());
  const LensFit fit = FitLensModel(source, LensModelId::Of<Kb4Lens>(),
                                   Centre(source), kDiscRadiusPx);
  EXPECT_LT(fit.rms_px, kKb4OfPinholeRmsPx);
  EXPECT_LT(fit.max_px, kKb4OfPinholeMaxPx);
  EXPECT_LT(LargestDifferencePx(source, fit.intrinsics), kKb4OfPinholeMaxPx);
}

// f = 100 px puts the rim of a 190 px disc 1.9 rad off the axis: behind a
// pinhole eye.
TEST(LensFitTest, ThrowsWhenTheTargetCannotImageTheSourcesRays) {
  const EyeIntrinsics source(LensModelId::Of<Kb4Lens>(),
                             {100.0, 100.0, 193.2, 189.4, 0.0, 0.0, 0.0, 0.0});
  EXPECT_THROW(FitLensModel(source, LensModelId::Of<OpenCv5Lens>(),
                            Centre(source), kDiscRadiusPx),
               std::invalid_argument);
}

}  // namespace
}  // namespace omma
