// The OpenCV pinhole models opencv5, opencv8 and opencv12 against OpenCV
// itself (cv::projectPoints with the same number of coefficients), with
// values at which every group of terms matters, and their edge cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "model/eye_camera.h"
#include "model/lens/opencv12.h"
#include "model/lens/opencv5.h"
#include "model/lens/opencv8.h"

namespace omma {
namespace {

// Unproject iterates to about 1e-12 in normalised units.
constexpr double kRoundTripTolerancePx = 1e-6;
// Same formulas as OpenCV, so only rounding may differ.
constexpr double kOpenCvAgreementPx = 1e-9;
// The terms each richer model adds must move the image by at least this
// much at the values below, or agreeing with OpenCV would prove nothing.
constexpr double kTermEffectPx = 0.5;

// The paper-default eye: f ~ 1550 px, principal point near the sub-image
// centre, small radial and non-negligible tangential distortion; then
// OpenCV's rational k4 k5 k6 and thin-prism s1..s4 terms.
const EyeIntrinsics::Parameters kOpenCv5Example = {
    1552.0, 1547.5, 193.2, 189.4, -0.05, 0.1, 5e-4, -3e-4, 0.3};
const std::vector<double> kRationalExample = {0.4, -0.8, 1.5};
const std::vector<double> kThinPrismExample = {0.03, -0.04, -0.02, 0.05};

template <typename Model>
EyeIntrinsics Example() {
  EyeIntrinsics::Parameters p = kOpenCv5Example;
  if (Model::kRational) {
    p.insert(p.end(), kRationalExample.begin(), kRationalExample.end());
  }
  if (Model::kThinPrism) {
    p.insert(p.end(), kThinPrismExample.begin(), kThinPrismExample.end());
  }
  return EyeIntrinsics(LensModelId::Of<Model>(), p);
}

std::vector<Eigen::Vector3d> RandomPointsInView(int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> slope(-0.14, 0.14);
  std::uniform_real_distribution<double> depth(300.0, 5000.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    const double z = depth(rng);
    points.emplace_back(slope(rng) * z, slope(rng) * z, z);
  }
  return points;
}

// cv::projectPoints at the identity pose with the eye's camera matrix and
// its distortion coefficients (as many as the model has).
std::vector<Eigen::Vector2d> OpenCvProject(
    const EyeIntrinsics& eye, const std::vector<Eigen::Vector3d>& points) {
  std::vector<cv::Point3d> object;
  for (const Eigen::Vector3d& p : points) {
    object.emplace_back(p.x(), p.y(), p.z());
  }
  const cv::Matx33d camera(eye.fx(), 0, eye.cx(), 0, eye.fy(), eye.cy(), 0, 0,
                           1);
  const cv::Vec3d zero(0, 0, 0);
  std::vector<cv::Point2d> image;
  cv::projectPoints(object, zero, zero, camera, eye.Distortion(), image);
  std::vector<Eigen::Vector2d> out;
  for (const cv::Point2d& p : image) out.emplace_back(p.x, p.y);
  return out;
}

double WorstDistance(const EyeIntrinsics& eye,
                     const std::vector<Eigen::Vector3d>& points,
                     const std::vector<Eigen::Vector2d>& reference) {
  double worst = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    const std::optional<Eigen::Vector2d> pixel = eye.Project(points[i]);
    if (!pixel) return INFINITY;
    worst = std::max(worst, (*pixel - reference[i]).norm());
  }
  return worst;
}

// `eye` with only its first `count` parameters, as model `Model`.
template <typename Model>
EyeIntrinsics Truncated(const EyeIntrinsics& eye) {
  EyeIntrinsics::Parameters p(
      eye.parameters().begin(),
      eye.parameters().begin() + Model::kParameterCount);
  return EyeIntrinsics(LensModelId::Of<Model>(), p);
}

TEST(OpenCvLensTest, OpenCv5AgreesWithOpenCv) {
  const EyeIntrinsics eye = Example<OpenCv5Lens>();
  ASSERT_EQ(eye.Distortion().size(), 5u);
  EXPECT_EQ(eye.Distortion()[0], eye.parameters()[kK1]);
  EXPECT_EQ(eye.Distortion()[4], eye.parameters()[kK3]);
  const std::vector<Eigen::Vector3d> points = RandomPointsInView(500, 11);
  EXPECT_LT(WorstDistance(eye, points, OpenCvProject(eye, points)),
            kOpenCvAgreementPx);
}

TEST(OpenCvLensTest, OpenCv8AgreesWithOpenCvAndItsRationalTermsMatter) {
  const EyeIntrinsics eye = Example<OpenCv8Lens>();
  ASSERT_EQ(eye.Distortion().size(), 8u);
  const std::vector<Eigen::Vector3d> points = RandomPointsInView(500, 13);
  const std::vector<Eigen::Vector2d> reference = OpenCvProject(eye, points);
  EXPECT_LT(WorstDistance(eye, points, reference), kOpenCvAgreementPx);
  EXPECT_GT(WorstDistance(Truncated<OpenCv5Lens>(eye), points, reference),
            kTermEffectPx);
}

TEST(OpenCvLensTest, OpenCv12AgreesWithOpenCvAndItsThinPrismTermsMatter) {
  const EyeIntrinsics eye = Example<OpenCv12Lens>();
  ASSERT_EQ(eye.Distortion().size(), 12u);
  const std::vector<Eigen::Vector3d> points = RandomPointsInView(500, 17);
  const std::vector<Eigen::Vector2d> reference = OpenCvProject(eye, points);
  EXPECT_LT(WorstDistance(eye, points, reference), kOpenCvAgreementPx);
  EXPECT_GT(WorstDistance(Truncated<OpenCv8Lens>(eye), points, reference),
            kTermEffectPx);
}

// OpenCV's models nest: zero padding an opencv5 eye to 8 or 12
// coefficients images exactly as before (exports rely on it).
TEST(OpenCvLensTest, ZeroPaddedModelsImageTheSame) {
  const EyeIntrinsics five = Example<OpenCv5Lens>();
  for (LensModelId model :
       {LensModelId::Of<OpenCv8Lens>(), LensModelId::Of<OpenCv12Lens>()}) {
    EyeIntrinsics::Parameters p = five.parameters();
    p.resize(model.parameter_count(), 0.0);
    const EyeIntrinsics padded(model, p);
    for (const Eigen::Vector3d& point : RandomPointsInView(100, 23)) {
      EXPECT_EQ(*padded.Project(point), *five.Project(point)) << model.name();
    }
  }
}

TEST(OpenCvLensTest, PointsNotInFrontOfTheEyeAreRejected) {
  const EyeIntrinsics eye = Example<OpenCv12Lens>();
  EXPECT_FALSE(eye.Project({10.0, -5.0, -1000.0}).has_value());
  EXPECT_FALSE(eye.Project({10.0, -5.0, 0.0}).has_value());
  EXPECT_FALSE(eye.Project({0.0, 0.0, -1e-9}).has_value());
  EXPECT_TRUE(eye.Project({10.0, -5.0, 1e-3}).has_value());
  // The templated form says no too (it has no branch: its output then
  // means nothing).
  for (const double z : {-3.0, 0.0, -0.0}) {
    const double point[3] = {1.0, 2.0, z};
    double pixel[2] = {7.0, 8.0};
    EXPECT_FALSE(OpenCv5Lens::Project<double>(
        Example<OpenCv5Lens>().parameters().data(), point, pixel))
        << z;
  }
}

TEST(OpenCvLensTest, PinholeProjectsWithoutDistortion) {
  const EyeIntrinsics eye = EyeIntrinsics::Pinhole(1550.0, 191.5, 191.5);
  EXPECT_STREQ(eye.model().name(), "opencv5");
  const std::optional<Eigen::Vector2d> pixel =
      eye.Project({20.0, -10.0, 1000.0});
  ASSERT_TRUE(pixel.has_value());
  EXPECT_DOUBLE_EQ(pixel->x(), 191.5 + 1550.0 * 0.02);
  EXPECT_DOUBLE_EQ(pixel->y(), 191.5 - 1550.0 * 0.01);
}

// r (1 + k4 r^2)^-1 is at most 1 / (2 sqrt(k4)) for every r: with k4 = 100
// no ray reaches a pixel more than 0.05 f = 77.5 px from the principal
// point, the mapping folds back at r = 0.1, and Newton cannot converge.
TEST(OpenCvLensTest, UnprojectReportsPixelsNoRayReaches) {
  EyeIntrinsics::Parameters p(OpenCv8Lens::kParameterCount, 0.0);
  p[kFx] = p[kFy] = 1550.0;
  p[kCx] = p[kCy] = 190.0;
  p[kK4] = 100.0;
  const EyeIntrinsics eye(LensModelId::Of<OpenCv8Lens>(), p);
  constexpr double kReachPx = 0.05 * 1550.0;
  for (double radius : {1.2 * kReachPx, 150.0, 190.0}) {
    for (double angle : {0.0, 1.0, 2.5, 4.0}) {
      const Eigen::Vector2d pixel =
          Eigen::Vector2d(190.0, 190.0) +
          radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      EXPECT_FALSE(eye.Unproject(pixel).has_value())
          << "radius " << radius << " angle " << angle;
    }
  }
  // Inside the reachable disc (before the fold) it still works.
  const Eigen::Vector2d inside(190.0 + 0.5 * kReachPx, 190.0);
  const std::optional<Eigen::Vector3d> ray = eye.Unproject(inside);
  ASSERT_TRUE(ray.has_value());
  EXPECT_LT((*eye.Project(*ray) - inside).norm(), kRoundTripTolerancePx);
}

}  // namespace
}  // namespace omma
