// kb4, the equidistant Kannala-Brandt fisheye, against OpenCV's fisheye
// module (cv::fisheye::projectPoints with the same four coefficients), its
// round trip, and the wide angles a pinhole cannot image.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "model/eye_camera.h"
#include "model/lens/kb4.h"
#include "model/lens_models.h"

namespace omma {
namespace {

// Same formula as OpenCV, so only rounding may differ.
constexpr double kOpenCvAgreementPx = 1e-9;
// Newton's method converges to 1e-14 rad.
constexpr double kRoundTripTolerancePx = 1e-8;
// The four terms must move the image by at least this much at the values
// below, or agreeing with OpenCV would prove nothing.
constexpr double kTermEffectPx = 0.5;

EyeIntrinsics Example() {
  return EyeIntrinsics(LensModelId::Of<Kb4Lens>(),
                       {1552.0, 1547.5, 193.2, 189.4, -0.05, 0.1, -0.3, 0.5});
}

std::vector<Eigen::Vector3d> RandomPoints(int count, double max_slope,
                                          uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> slope(-max_slope, max_slope);
  std::uniform_real_distribution<double> depth(300.0, 5000.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    const double z = depth(rng);
    points.emplace_back(slope(rng) * z, slope(rng) * z, z);
  }
  return points;
}

std::vector<Eigen::Vector2d> OpenCvFisheyeProject(
    const EyeIntrinsics& eye, const std::vector<Eigen::Vector3d>& points) {
  std::vector<cv::Point3d> object;
  for (const Eigen::Vector3d& p : points)
    object.emplace_back(p.x(), p.y(), p.z());
  const cv::Matx33d camera(eye.fx(), 0, eye.cx(), 0, eye.fy(), eye.cy(), 0, 0,
                           1);
  const std::vector<double> d = eye.Distortion();
  std::vector<cv::Point2d> image;
  cv::fisheye::projectPoints(object, image, cv::Vec3d(0, 0, 0),
                             cv::Vec3d(0, 0, 0), camera,
                             cv::Vec4d(d[0], d[1], d[2], d[3]));
  std::vector<Eigen::Vector2d> out;
  for (const cv::Point2d& p : image) out.emplace_back(p.x, p.y);
  return out;
}

TEST(Kb4LensTest, IsRegisteredWithItsOpenCvCounterpart) {
  const std::optional<LensModelId> model = LensModelId::FromName("kb4");
  ASSERT_TRUE(model.has_value());
  EXPECT_EQ(model->parameter_count(), 8);
  EXPECT_EQ(model->opencv().family, OpenCvCounterpart::kFisheye);
  EXPECT_EQ(model->DistortionNames(), "k1 k2 k3 k4");
}

TEST(Kb4LensTest, AgreesWithOpenCvFisheyeAndItsTermsMatter) {
  const EyeIntrinsics eye = Example();
  const std::vector<Eigen::Vector3d> points = RandomPoints(500, 0.14, 17);
  const std::vector<Eigen::Vector2d> reference =
      OpenCvFisheyeProject(eye, points);
  const EyeIntrinsics undistorted = eye.WithoutDistortion(eye.model());
  double worst = 0.0, largest_effect = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    const std::optional<Eigen::Vector2d> pixel = eye.Project(points[i]);
    const std::optional<Eigen::Vector2d> plain = undistorted.Project(points[i]);
    ASSERT_TRUE(pixel && plain);
    worst = std::max(worst, (*pixel - reference[i]).norm());
    largest_effect = std::max(largest_effect, (*pixel - *plain).norm());
  }
  EXPECT_LT(worst, kOpenCvAgreementPx);
  EXPECT_GT(largest_effect, kTermEffectPx);
}

TEST(Kb4LensTest, UnprojectInvertsProjectUpToWideAngles) {
  // Small terms so that theta_d stays monotonic out to 80 degrees.
  const EyeIntrinsics eye(LensModelId::Of<Kb4Lens>(),
                          {300.0, 300.0, 200.0, 190.0, 0.01, -0.002, 0.0, 0.0});
  for (double degrees : {0.0, 1e-9, 5.0, 30.0, 60.0, 80.0, 95.0}) {
    const double a = degrees * M_PI / 180.0;
    const Eigen::Vector3d ray(std::sin(a) * 0.6, std::sin(a) * 0.8,
                              std::cos(a));
    const std::optional<Eigen::Vector2d> pixel = eye.Project(ray);
    ASSERT_TRUE(pixel) << degrees;
    const std::optional<Eigen::Vector3d> back = eye.Unproject(*pixel);
    ASSERT_TRUE(back) << degrees;
    EXPECT_NEAR(back->norm(), 1.0, 1e-12);
    const std::optional<Eigen::Vector2d> again = eye.Project(*back);
    ASSERT_TRUE(again);
    EXPECT_LT((*again - *pixel).norm(), kRoundTripTolerancePx) << degrees;
  }
}

TEST(Kb4LensTest, ThePointBehindTheEyeHasNoImage) {
  EXPECT_FALSE(Example().Project(Eigen::Vector3d(0, 0, -1)));
  EXPECT_FALSE(Example().Project(Eigen::Vector3d(0, 0, 0)));
}

}  // namespace
}  // namespace omma
