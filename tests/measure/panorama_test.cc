// The panorama (measure/panorama.h) of the small true unit's exact
// calibration: its projection round-trips, every owned pixel sees its own
// direction through its owner, the cells are the nearest view centres,
// the ray grids match the exact unprojection, and the sub-image windows
// and the reconstructed image keep their conventions.
#include "measure/panorama.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "model/calibration.h"
#include "tests/measure/spot_test_util.h"

namespace omma {
namespace {

// Pixel(Direction(u, v)) returns (u, v) to this (px): rounding only.
constexpr double kRoundTripPx = 1e-9;
// A panorama pixel's direction against its owner's grid ray at x2, in
// panorama pixels: the ray grid's bilinear error (about 1e-3 px at most)
// and the float x2 (measured 1.13e-3 px at most).
constexpr double kOwnerRayErrorPx = 2e-3;
// The ray grid against the exact unprojection, reprojected (px; measured
// 1.02e-3 px at most, at a disc's edge).
constexpr double kRayGridErrorPx = 1.5e-3;
// The small unit's eye pitch (datasets-synthetic/configs/small.json).
constexpr double kPitchDeg = 7.0;
// Every pixel of this sample stride is checked.
constexpr int kStride = 3;

double Angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

class PanoramaTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    truth_ = new CameraUnit(testing::SmallTrueUnit());
    panorama_ = new Panorama(CalibrationFromUnit(*truth_), 2);
  }
  static void TearDownTestSuite() {
    delete panorama_;
    delete truth_;
  }
  static CameraUnit* truth_;
  static Panorama* panorama_;
};
CameraUnit* PanoramaTest::truth_ = nullptr;
Panorama* PanoramaTest::panorama_ = nullptr;

TEST(PanoramaGeometryTest, PixelAndDirectionRoundTrip) {
  PanoramaGeometry g;
  g.pixel_angle_rad = 1.0 / 1550.0;
  g.size = 801;
  const double c = g.Centre();
  EXPECT_EQ(c, 400.0);
  EXPECT_LT((g.Direction(c, c) - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  for (double v = 0.0; v < g.size; v += 37.3) {
    for (double u = 0.0; u < g.size; u += 41.7) {
      const Eigen::Vector3d d = g.Direction(u, v);
      EXPECT_NEAR(d.norm(), 1.0, 1e-14);
      // Equidistant: the angle from +z is pixel_angle times the radius,
      // and u runs along rig x, v along rig y.
      const double radius = std::hypot(u - c, v - c);
      EXPECT_NEAR(Angle(d, Eigen::Vector3d::UnitZ()),
                  g.pixel_angle_rad * radius, 1e-12);
      EXPECT_NEAR(std::atan2(d.y(), d.x()), std::atan2(v - c, u - c), 1e-9);
      // Any length of the direction gives the same pixel.
      const Eigen::Vector2d p = g.Pixel(3.5 * d);
      EXPECT_NEAR(p.x(), u, kRoundTripPx) << u << ", " << v;
      EXPECT_NEAR(p.y(), v, kRoundTripPx) << u << ", " << v;
    }
  }
}

TEST_F(PanoramaTest, EveryOwnedPixelSeesItsDirectionThroughItsOwner) {
  const Panorama& p = *panorama_;
  const PanoramaGeometry& g = p.geometry();
  int owned = 0;
  double worst_px = 0.0;
  for (int v = 0; v < g.size; v += kStride) {
    for (int u = 0; u < g.size; u += kStride) {
      const int id = p.owner().at<int16_t>(v, u);
      if (id == 0) continue;
      ++owned;
      const EyeGeometry& eye = p.eye(id);
      const cv::Vec2f x2 = p.upright().at<cv::Vec2f>(v, u);
      // (x2 is stored as float: a hair outside the disc at its edge.)
      ASSERT_TRUE(InsideDisc(eye, Eigen::Vector2d(x2[0], x2[1]), -1e-3));
      const Eigen::Vector3d d = g.Direction(u, v);
      const Eigen::Vector3d seen =
          eye.rig_from_eye * p.rays(id).Ray(x2[0], x2[1]).cast<double>();
      worst_px = std::max(worst_px, Angle(d, seen) / g.pixel_angle_rad);
      // The cell: no calibrated eye's view centre is nearer.
      ASSERT_TRUE(p.InCell(id, d));
      for (int other = 1; other <= p.EyeCount(); ++other) {
        ASSERT_LE(d.dot(p.eye(other).view_centre),
                  d.dot(eye.view_centre) + 1e-12)
            << "pixel " << u << ", " << v << ": eye " << other
            << " is nearer than its owner " << id;
      }
    }
  }
  std::printf("worst owner ray error %.2e px\n", worst_px);
  EXPECT_LT(worst_px, kOwnerRayErrorPx);
  // Every eye owns at least its hexagonal cell, (sqrt(3) / 2) pitch^2 (the
  // outer ring's reach to their discs' edges).
  const double pitch_px = kPitchDeg * M_PI / 180.0 / g.pixel_angle_rad;
  int total = 0;
  for (int id = 1; id <= p.EyeCount(); ++id) {
    const int pixels = static_cast<int>(p.PixelsOf(id).size());
    EXPECT_GT(pixels, 0.9 * std::sqrt(3.0) / 2.0 * pitch_px * pitch_px)
        << "eye " << id;
    total += pixels;
  }
  EXPECT_NEAR(owned, static_cast<double>(total) / (kStride * kStride),
              0.01 * owned);
}

TEST_F(PanoramaTest, PointAtLiesOnTheOwnersRayAndTendsToThePixelsDirection) {
  const Panorama& p = *panorama_;
  const PanoramaGeometry& g = p.geometry();
  int checked = 0;
  for (int v = 0; v < g.size; v += 17) {
    for (int u = 0; u < g.size; u += 17) {
      const int id = p.owner().at<int16_t>(v, u);
      if (id == 0) continue;
      ++checked;
      const EyeGeometry& eye = p.eye(id);
      const cv::Vec2f x2 = p.upright().at<cv::Vec2f>(v, u);
      const Eigen::Vector3d ray =
          eye.rig_from_eye * p.rays(id).Ray(x2[0], x2[1]).cast<double>();
      const Eigen::Vector3d near = p.PointAt(u, v, 1500.0);
      // (The grid's rays are float: unit to 1e-7.)
      EXPECT_NEAR((near - eye.centre).norm(), 1500.0, 1500.0 * 1e-6);
      EXPECT_LT(Angle(near - eye.centre, ray), 1e-12);
      // Seen from the rig's origin, a point at 1000 km lies in the
      // pixel's direction: the panorama samples its eye at infinity.
      EXPECT_LT(Angle(p.PointAt(u, v, 1e9), g.Direction(u, v)),
                kOwnerRayErrorPx * g.pixel_angle_rad);
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST_F(PanoramaTest, AnUncalibratedEyesCellGoesToItsNeighbours) {
  Calibration calibration = CalibrationFromUnit(*truth_);
  constexpr int kDropped = 3;
  calibration.eyes[kDropped - 1].calibrated = false;
  const Panorama without(calibration, 2);
  EXPECT_TRUE(without.PixelsOf(kDropped).empty());
  // The directions of its cell: now owned by the neighbours whose discs
  // see them, never by another eye.
  const std::vector<int>& neighbours = without.neighbours(kDropped);
  const int size = panorama_->geometry().size;
  int cell = 0, taken = 0;
  for (int index : panorama_->PixelsOf(kDropped)) {
    const Eigen::Vector2d p = without.geometry().Pixel(
        panorama_->geometry().Direction(index % size, index / size));
    const int owner =
        without.owner().at<int16_t>(static_cast<int>(std::lround(p.y())),
                                    static_cast<int>(std::lround(p.x())));
    ++cell;
    if (owner == 0) continue;
    ++taken;
    ASSERT_NE(std::find(neighbours.begin(), neighbours.end(), owner),
              neighbours.end())
        << "eye " << owner;
  }
  EXPECT_GT(cell, 25000);
  EXPECT_GT(taken, 0.9 * cell);
}

TEST_F(PanoramaTest, TheRayGridMatchesTheExactUnprojection) {
  for (int id : {1, 7, 19}) {
    const Eye& eye = truth_->eye(id);
    const EyeGeometry& g = panorama_->eye(id);
    double worst = 0.0;
    for (int y = 0; y < g.window_size; y += 5) {
      for (int x = 0; x < g.window_size; x += 5) {
        const Eigen::Vector2d pixel(x + 0.3, y + 0.6);
        if (!InsideDisc(g, pixel, 0.0)) continue;
        const Eigen::Vector3f ray =
            panorama_->rays(id).Ray(pixel.x(), pixel.y());
        EXPECT_NEAR(ray.norm(), 1.0f, 1e-6f);
        const std::optional<Eigen::Vector2d> back =
            eye.intrinsics.Project(ray.cast<double>());
        ASSERT_TRUE(back);
        worst = std::max(worst, (*back - pixel).norm());
      }
    }
    EXPECT_LT(worst, kRayGridErrorPx) << "eye " << id;
  }
}

TEST(UprightWindowTest, TurnsTheRawWindowByHalfATurn) {
  cv::Mat raw(60, 80, CV_16UC1);
  for (int r = 0; r < raw.rows; ++r) {
    for (int c = 0; c < raw.cols; ++c) {
      raw.at<uint16_t>(r, c) = static_cast<uint16_t>(1000 * r + c);
    }
  }
  SubImage sub;
  sub.window_x = 50;  // the window's last 10 columns lie off the image
  sub.window_y = 20;
  sub.window_size = 40;
  const cv::Mat upright = UprightWindow(raw, sub);
  ASSERT_EQ(upright.type(), CV_32FC1);
  ASSERT_EQ(upright.rows, 40);
  ASSERT_EQ(upright.cols, 40);
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 40; ++x) {
      const int column = sub.window_x + 39 - x, row = sub.window_y + 39 - y;
      const float expected =
          column < raw.cols ? static_cast<float>(raw.at<uint16_t>(row, column))
                            : 0.0f;
      ASSERT_EQ(upright.at<float>(y, x), expected) << x << ", " << y;
    }
  }
}

TEST_F(PanoramaTest, TheReconstructedImageOfUniformEyesIsUniform) {
  // Every eye at 100 DN: the blend is a weighted mean, so every covered
  // pixel reads 100, scaled to the white level 250.
  std::vector<cv::Mat> images;
  for (int id = 1; id <= panorama_->EyeCount(); ++id) {
    const int size = panorama_->eye(id).window_size;
    images.emplace_back(size, size, CV_32FC1, cv::Scalar(100.0f));
  }
  const cv::Mat image = ReconstructImage(*panorama_, images, cv::Mat(), 2);
  ASSERT_EQ(image.type(), CV_8UC1);
  ASSERT_EQ(image.rows, panorama_->geometry().size);
  int covered = 0;
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      const int level = image.at<uint8_t>(v, u);
      if (panorama_->owner().at<int16_t>(v, u) == 0) {
        ASSERT_EQ(level, 0) << u << ", " << v;
      } else if (level > 0) {
        ++covered;
        ASSERT_EQ(level, 250) << u << ", " << v;
      }
    }
  }
  // Only the owner disc's outermost 1.5 px may see no eye.
  int owned = 0;
  for (int id = 1; id <= panorama_->EyeCount(); ++id) {
    owned += static_cast<int>(panorama_->PixelsOf(id).size());
  }
  EXPECT_GT(covered, 0.98 * owned);
}

}  // namespace
}  // namespace omma
