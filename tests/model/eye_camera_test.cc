#include "model/eye_camera.h"

#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

namespace omma {
namespace {

// Unproject stops at 1e-12 in normalised units, about 1.6e-9 px at
// f = 1550 px; a user needs pixel -> ray -> pixel far below corner noise.
constexpr double kRoundTripTolerancePx = 1e-6;
// Ray -> pixel -> ray, in normalised image units (1e-9 is ~1.6e-6 px).
constexpr double kRayRoundTripTolerance = 1e-9;
// Same formulas as OpenCV, so only rounding may differ.
constexpr double kOpenCvAgreementPx = 1e-9;
// Autodiff against central differences, relative to max(1, |entry|).
constexpr double kJacobianTolerance = 1e-6;
// The unmodelled terms used below must move the disc edge by at least this
// much, or the 12-coefficient comparison would prove nothing.
constexpr double kUnmodelledEffectPx = 0.5;

constexpr double kSubImageRadiusPx = 190.0;
constexpr double kGridStepPx = 4.0;

// The paper-default eye (docs/simulator.md): f ~ 1550 px, principal point near the
// sub-image centre, small radial and non-negligible tangential distortion.
EyeIntrinsics RealisticEye() {
  return EyeIntrinsics(EyeIntrinsics::Parameters{1552.0, 1547.5, 193.2, 189.4,
                                                 -0.05, 0.1, 5e-4, -3e-4, 0.0});
}

// The same eye as a simulator's true eye: rational and thin-prism terms.
// Unmodelled layout [k4, k5, k6, s1, s2, s3, s4].
EyeIntrinsics RealisticEyeWithUnmodelledTerms() {
  EyeIntrinsics::Parameters p = RealisticEye().parameters();
  p[kK3] = 0.3;
  return EyeIntrinsics(
      p, EyeIntrinsics::Unmodelled{0.4, -0.8, 1.5, 2e-3, -0.04, -1.5e-3, 0.05});
}

struct NamedEye {
  std::string name;
  EyeIntrinsics eye;
};

std::vector<NamedEye> TestEyes() {
  return {{"brown-conrady", RealisticEye()},
          {"with-unmodelled", RealisticEyeWithUnmodelledTerms()}};
}

// Pixels covering the sub-image disc around (cx, cy): a square grid clipped
// to the disc plus points on its rim.
std::vector<Eigen::Vector2d> SubImageDiscPixels(const EyeIntrinsics& eye) {
  const Eigen::Vector2d centre(eye.cx(), eye.cy());
  std::vector<Eigen::Vector2d> pixels;
  for (double dy = -kSubImageRadiusPx; dy <= kSubImageRadiusPx;
       dy += kGridStepPx) {
    for (double dx = -kSubImageRadiusPx; dx <= kSubImageRadiusPx;
         dx += kGridStepPx) {
      if (dx * dx + dy * dy <= kSubImageRadiusPx * kSubImageRadiusPx) {
        pixels.push_back(centre + Eigen::Vector2d(dx, dy));
      }
    }
  }
  constexpr int kRimPoints = 360;
  for (int i = 0; i < kRimPoints; ++i) {
    const double a = 2.0 * M_PI * i / kRimPoints;
    pixels.push_back(centre + kSubImageRadiusPx *
                                  Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return pixels;
}

// Random points in front of the eye whose rays cover the sub-image disc
// (normalised radius up to ~0.13) and a little more, 0.3 m to 5 m away.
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

TEST(EyeCameraTest, PixelToRayToPixelRoundTripsOverTheSubImageDisc) {
  for (const NamedEye& test : TestEyes()) {
    SCOPED_TRACE(test.name);
    const std::vector<Eigen::Vector2d> pixels = SubImageDiscPixels(test.eye);
    ASSERT_GT(pixels.size(), 7000u);
    double worst_error = 0.0;
    Eigen::Vector2d worst_pixel = Eigen::Vector2d::Zero();
    int failures = 0;
    for (const Eigen::Vector2d& pixel : pixels) {
      const std::optional<Eigen::Vector3d> ray = test.eye.Unproject(pixel);
      if (!ray) {
        ++failures;
        continue;
      }
      EXPECT_EQ(ray->z(), 1.0);
      const std::optional<Eigen::Vector2d> back = test.eye.Project(*ray);
      ASSERT_TRUE(back.has_value());
      const double error = (*back - pixel).norm();
      if (error > worst_error) {
        worst_error = error;
        worst_pixel = pixel;
      }
    }
    EXPECT_EQ(failures, 0) << "pixels that did not unproject";
    EXPECT_LT(worst_error, kRoundTripTolerancePx)
        << "worst at pixel (" << worst_pixel.x() << ", " << worst_pixel.y()
        << ")";
  }
}

TEST(EyeCameraTest, RayToPixelToRayRoundTrips) {
  for (const NamedEye& test : TestEyes()) {
    SCOPED_TRACE(test.name);
    double worst_error = 0.0;
    for (const Eigen::Vector3d& point : RandomPointsInView(2000, 7)) {
      const std::optional<Eigen::Vector2d> pixel = test.eye.Project(point);
      ASSERT_TRUE(pixel.has_value());
      const std::optional<Eigen::Vector3d> ray = test.eye.Unproject(*pixel);
      ASSERT_TRUE(ray.has_value());
      const Eigen::Vector3d expected = point / point.z();
      worst_error = std::max(worst_error, (*ray - expected).norm());
    }
    EXPECT_LT(worst_error, kRayRoundTripTolerance);
  }
}

// Projects with cv::projectPoints at the identity pose.
std::vector<Eigen::Vector2d> OpenCvProject(
    const EyeIntrinsics& eye, const std::vector<double>& distortion,
    const std::vector<Eigen::Vector3d>& points) {
  std::vector<cv::Point3d> object;
  for (const Eigen::Vector3d& p : points)
    object.emplace_back(p.x(), p.y(), p.z());
  const cv::Matx33d camera(eye.fx(), 0, eye.cx(), 0, eye.fy(), eye.cy(), 0, 0,
                           1);
  const cv::Vec3d zero(0, 0, 0);
  std::vector<cv::Point2d> image;
  cv::projectPoints(object, zero, zero, camera, distortion, image);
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

TEST(EyeCameraTest, AgreesWithOpenCvForFiveCoefficients) {
  const EyeIntrinsics eye = RealisticEye();
  const std::array<double, 5> d = eye.OpenCvDistortion();
  EXPECT_EQ(d[0], eye.parameters()[kK1]);
  EXPECT_EQ(d[2], eye.parameters()[kP1]);
  const std::vector<Eigen::Vector3d> points = RandomPointsInView(500, 11);
  const std::vector<Eigen::Vector2d> reference =
      OpenCvProject(eye, std::vector<double>(d.begin(), d.end()), points);
  EXPECT_LT(WorstDistance(eye, points, reference), kOpenCvAgreementPx);
}

TEST(EyeCameraTest, AgreesWithOpenCvForTwelveCoefficients) {
  const EyeIntrinsics eye = RealisticEyeWithUnmodelledTerms();
  // OpenCV order k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4.
  std::vector<double> distortion;
  for (double c : eye.OpenCvDistortion()) distortion.push_back(c);
  for (double c : eye.unmodelled()) distortion.push_back(c);
  ASSERT_EQ(distortion.size(), 12u);
  const std::vector<Eigen::Vector3d> points = RandomPointsInView(500, 13);
  const std::vector<Eigen::Vector2d> reference =
      OpenCvProject(eye, distortion, points);
  EXPECT_LT(WorstDistance(eye, points, reference), kOpenCvAgreementPx);

  // The unmodelled terms matter at this size, so the agreement above is not
  // the 5-coefficient agreement in disguise.
  const EyeIntrinsics modelled_only(eye.parameters());
  EXPECT_GT(WorstDistance(modelled_only, points, reference),
            kUnmodelledEffectPx);
}

// Residual = pixel; parameter blocks: intrinsics [9], point_in_eye [3].
struct ProjectionFunctor {
  explicit ProjectionFunctor(const EyeIntrinsics::Unmodelled& unmodelled,
                             bool use_unmodelled)
      : unmodelled(unmodelled), use_unmodelled(use_unmodelled) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* point, T* pixel) const {
    T terms[kUnmodelledParameterCount];
    for (int i = 0; i < kUnmodelledParameterCount; ++i) {
      terms[i] = T(unmodelled[i]);
    }
    return ProjectToPixel(intrinsics, use_unmodelled ? terms : nullptr, point,
                          pixel);
  }

  EyeIntrinsics::Unmodelled unmodelled;
  bool use_unmodelled;
};

TEST(EyeCameraTest, AutodiffJacobianMatchesCentralDifferences) {
  for (const NamedEye& test : TestEyes()) {
    SCOPED_TRACE(test.name);
    const bool use_unmodelled = test.eye.HasUnmodelledTerms();
    const ceres::AutoDiffCostFunction<ProjectionFunctor, 2,
                                      kIntrinsicParameterCount, 3>
        cost(new ProjectionFunctor(test.eye.unmodelled(), use_unmodelled));
    const double* unmodelled =
        use_unmodelled ? test.eye.unmodelled().data() : nullptr;
    for (const Eigen::Vector3d& point : RandomPointsInView(20, 17)) {
      EyeIntrinsics::Parameters intrinsics = test.eye.parameters();
      Eigen::Vector3d p = point;
      const double* parameters[2] = {intrinsics.data(), p.data()};
      double pixel[2];
      double jacobian_intrinsics[2 * kIntrinsicParameterCount];
      double jacobian_point[2 * 3];
      double* jacobians[2] = {jacobian_intrinsics, jacobian_point};
      ASSERT_TRUE(cost.Evaluate(parameters, pixel, jacobians));

      const auto project = [&] {
        double out[2];
        EXPECT_TRUE(
            ProjectToPixel(intrinsics.data(), unmodelled, p.data(), out));
        return Eigen::Vector2d(out[0], out[1]);
      };
      // Central difference of pixel w.r.t. one double, with a step scaled
      // to its magnitude.
      const auto numeric = [&](double* value) {
        const double step = 1e-4 * std::max(1.0, std::abs(*value));
        const double saved = *value;
        *value = saved + step;
        const Eigen::Vector2d plus = project();
        *value = saved - step;
        const Eigen::Vector2d minus = project();
        *value = saved;
        return Eigen::Vector2d((plus - minus) / (2.0 * step));
      };
      for (int j = 0; j < kIntrinsicParameterCount; ++j) {
        const Eigen::Vector2d expected = numeric(&intrinsics[j]);
        for (int r = 0; r < 2; ++r) {
          EXPECT_NEAR(jacobian_intrinsics[r * kIntrinsicParameterCount + j],
                      expected[r],
                      kJacobianTolerance * std::max(1.0, std::abs(expected[r])))
              << "d pixel[" << r << "] / d intrinsics[" << j << "]";
        }
      }
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector2d expected = numeric(&p[j]);
        for (int r = 0; r < 2; ++r) {
          EXPECT_NEAR(jacobian_point[r * 3 + j], expected[r],
                      kJacobianTolerance * std::max(1.0, std::abs(expected[r])))
              << "d pixel[" << r << "] / d point[" << j << "]";
        }
      }
      // Exact structure: u = fx xd + cx, v = fy yd + cy.
      EXPECT_EQ(jacobian_intrinsics[kCx], 1.0);
      EXPECT_EQ(jacobian_intrinsics[kIntrinsicParameterCount + kCy], 1.0);
      EXPECT_EQ(jacobian_intrinsics[kCy], 0.0);
      EXPECT_EQ(jacobian_intrinsics[kFy], 0.0);
    }
  }
}

TEST(EyeCameraTest, PointsNotInFrontOfTheEyeAreRejected) {
  const EyeIntrinsics eye = RealisticEye();
  EXPECT_FALSE(eye.Project({10.0, -5.0, -1000.0}).has_value());
  EXPECT_FALSE(eye.Project({10.0, -5.0, 0.0}).has_value());
  EXPECT_FALSE(eye.Project({0.0, 0.0, -1e-9}).has_value());
  EXPECT_TRUE(eye.Project({10.0, -5.0, 1e-3}).has_value());

  // The templated form says no and leaves its output untouched.
  const double point[3] = {1.0, 2.0, -3.0};
  double pixel[2] = {7.0, 8.0};
  EXPECT_FALSE(
      ProjectToPixel<double>(eye.parameters().data(), nullptr, point, pixel));
  EXPECT_EQ(pixel[0], 7.0);
  EXPECT_EQ(pixel[1], 8.0);
}

TEST(EyeCameraTest, PinholeProjectsWithoutDistortion) {
  const EyeIntrinsics eye = EyeIntrinsics::Pinhole(1550.0, 191.5, 191.5);
  EXPECT_FALSE(eye.HasUnmodelledTerms());
  const std::optional<Eigen::Vector2d> pixel =
      eye.Project({20.0, -10.0, 1000.0});
  ASSERT_TRUE(pixel.has_value());
  EXPECT_DOUBLE_EQ(pixel->x(), 191.5 + 1550.0 * 0.02);
  EXPECT_DOUBLE_EQ(pixel->y(), 191.5 - 1550.0 * 0.01);
}

// r (1 + k4 r^2)^-1 is at most 1 / (2 sqrt(k4)) for every r: with k4 = 100
// no ray reaches a pixel more than 0.05 f = 77.5 px from the principal
// point, the mapping folds back at r = 0.1, and Newton cannot converge.
TEST(EyeCameraTest, UnprojectReportsPixelsNoRayReaches) {
  EyeIntrinsics::Parameters p{1550.0, 1550.0, 190.0, 190.0, 0, 0, 0, 0, 0};
  const EyeIntrinsics eye(p,
                          EyeIntrinsics::Unmodelled{100.0, 0, 0, 0, 0, 0, 0});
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
