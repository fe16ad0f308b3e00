#include "measure/spot_centroid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "datasets-synthetic/spot_renderer.h"
#include "image/raw_image.h"
#include "model/file_io.h"
#include "tests/measure/spot_test_util.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

using testing::PointOnAxis;
using testing::SmallNominalUnit;
using testing::SmallTrueUnit;
using testing::TinyNominalUnit;

constexpr uint64_t kSeed = 4242;
constexpr double kDistanceMm = 3000.0;
// Centroid error against the truth at the default noise (a spot of about
// 2.8e5 e-, so the noise alone is a few thousandths of a pixel).
constexpr double kNoisyCentroidPx = 0.05;
// Without noise: rounding to DN and the window's cut-off tails only.
constexpr double kNoiseFreeCentroidPx = 0.01;
// The measured spot size against the PSF's (window truncation and noise).
constexpr double kSpotSizeTolerancePx = 0.05;
// Pixel-exact relations (raw <-> upright).
constexpr double kExactPx = 1e-9;
// Monte Carlo of the uncertainty: seeds, and the admissible ratio of the
// observed RMS error to the mean predicted sigma.
constexpr int kUncertaintySeeds = 50;
constexpr double kMinSigmaRatio = 0.7;
constexpr double kMaxSigmaRatio = 1.4;

std::map<int, SpotTruth> ViewsByEye(const RenderedSpot& spot) {
  std::map<int, SpotTruth> views;
  for (const SpotTruth& view : spot.views) views[view.eye] = view;
  return views;
}

// How far outside eye `eye`'s disc the centre of the spot of `point`
// projects (negative inside); infinity behind the eye.
double OutsideDiscPx(const Eye& eye, const Eigen::Vector3d& point) {
  const auto pixel = eye.intrinsics.Project(eye.eye_from_rig * point);
  if (!pixel) return HUGE_VAL;
  return (*pixel - eye.sub_image.UprightCentre()).norm() -
         eye.sub_image.radius_px;
}

// The eyes into whose disc some light of a spot falls: its centre inside,
// or with tails_from_outside outside by less than the renderer's 6-sigma
// reach (a cut-off tail).
std::map<int, int> LitEyes(const CameraUnit& unit,
                           const std::vector<Eigen::Vector3d>& points,
                           const SpotRenderConfig& config) {
  std::map<int, int> spots_per_eye;
  for (const Eigen::Vector3d& point : points) {
    for (const Eye& eye : unit.eyes()) {
      const double reach =
          config.tails_from_outside ? 6.0 * config.spot_sigma_px + 1.0 : 0.0;
      if (OutsideDiscPx(eye, point) <= reach) {
        ++spots_per_eye[eye.id];
      }
    }
  }
  return spots_per_eye;
}

// Checks that the one spot of `spot` is found in every eye that sees it,
// to `tolerance_px` wherever its window stays inside the disc, and nowhere
// else but, at most, as a cut-off tail at the disc edge of an eye it
// narrowly misses; returns how many views were checked for accuracy.
int ExpectFoundInTheViewsOnly(const CameraUnit& unit, const RenderedSpot& spot,
                              const SpotDetectionOptions& options,
                              double tolerance_px) {
  const std::vector<SubImageSpot> found = FindSpots(spot.raw, unit, options);
  const std::map<int, SpotTruth> views = ViewsByEye(spot);
  const std::map<int, int> lit = LitEyes(unit, spot.points_in_rig, spot.config);
  EXPECT_EQ(found.size(), unit.eyes().size());
  int accurate = 0;
  for (const SubImageSpot& s : found) {
    const auto view = views.find(s.eye);
    if (view == views.end()) {
      if (lit.count(s.eye) && s.status == SpotStatus::kFound) {
        EXPECT_TRUE(s.at_disc_edge) << "eye " << s.eye;
        continue;
      }
      EXPECT_EQ(s.status, SpotStatus::kNoSpot) << "eye " << s.eye;
      EXPECT_TRUE(Contains(s.message, "eye " + std::to_string(s.eye) + ": "))
          << s.message;
      continue;
    }
    EXPECT_EQ(s.status, SpotStatus::kFound) << s.message;
    const SubImage& sub = unit.eye(s.eye).sub_image;
    EXPECT_LT((sub.RawToUpright(s.raw_px) - s.upright_px).norm(), kExactPx);
    if (s.at_disc_edge) continue;  // cut by the field stop: biased
    EXPECT_LT((s.raw_px - view->second.raw_px).norm(), tolerance_px)
        << "eye " << s.eye;
    EXPECT_LT((s.upright_px - view->second.upright_px).norm(), tolerance_px)
        << "eye " << s.eye;
    ++accurate;
  }
  const SpotImageSummary summary = SummariseSpots(found);
  EXPECT_TRUE(summary.ok) << summary.message;
  EXPECT_GE(summary.found, static_cast<int>(views.size()));
  return accurate;
}

TEST(SpotCentroidTest, SpotOnTheCentreAxisIsFoundWhereverItIsSeen) {
  const CameraUnit unit = SmallNominalUnit();
  const int centre = unit.Layout().CentreEyeId();
  const RenderedSpot spot =
      RenderSpots(unit, {PointOnAxis(unit, centre, kDistanceMm)},
                  SpotRenderConfig(), kSeed);
  // Only the centre eye (its neighbours see the point just outside their
  // fields, spot_renderer_test.cc).
  ASSERT_EQ(spot.views.size(), 1u);
  EXPECT_EQ(ExpectFoundInTheViewsOnly(unit, spot, SpotDetectionOptions(),
                                      kNoisyCentroidPx),
            1);
  const SubImageSpot s =
      FindSpotInEye(spot.raw, unit, centre, SpotDetectionOptions());
  EXPECT_TRUE(s.message.empty()) << s.message;
  EXPECT_FALSE(s.at_disc_edge);
  EXPECT_GT(s.pixels, 20);
  EXPECT_GT(s.sigma_px.x(), 0.0);
  EXPECT_LT(s.sigma_px.maxCoeff(), kNoisyCentroidPx / 5);
}

// The paper's measurement unit: a spot in the middle of the rhombus of the
// centre eye, eye 1 and their common neighbours 2 and 6, about 165 px from
// each disc centre.
TEST(SpotCentroidTest, SpotInTheRhombusIsFoundByItsFourEyes) {
  const CameraUnit unit = SmallNominalUnit();
  const int centre = unit.Layout().CentreEyeId();
  const RenderedSpot spot =
      RenderSpots(unit, {testing::PointBetween(unit, centre, 1, kDistanceMm)},
                  SpotRenderConfig(), kSeed);
  ASSERT_EQ(spot.views.size(), 4u);
  EXPECT_EQ(ExpectFoundInTheViewsOnly(unit, spot, SpotDetectionOptions(),
                                      kNoisyCentroidPx),
            4);
  EXPECT_EQ(
      SummariseSpots(FindSpots(spot.raw, unit, SpotDetectionOptions())).message,
      "spot found in 4 sub-images (eyes 1, 2, 6, 19)");
}

// The point `distance_mm` in front of pinhole eye `id` whose projection
// lies `radius_px` from the principal point, towards the eye's +x.
Eigen::Vector3d PointAtImageRadius(const CameraUnit& unit, int id,
                                   double radius_px, double distance_mm) {
  const double theta = std::atan(radius_px / testing::kFocalPx);
  const Eigen::Vector3d in_eye =
      distance_mm * Eigen::Vector3d(std::sin(theta), 0.0, std::cos(theta));
  return unit.eye(id).eye_from_rig.Inverse() * in_eye;
}

// A spot 4 spot sigmas inside the disc edge: the centroid window crosses
// the edge, but the light it loses is negligible, so the centroid is
// neither flagged nor biased.
TEST(SpotCentroidTest, SpotNearTheDiscEdgeIsStillAccurate) {
  const CameraUnit unit = SmallNominalUnit();
  const int centre = unit.Layout().CentreEyeId();
  const SpotRenderConfig config;
  const double inside_px = 4.0 * config.spot_sigma_px;
  const Eigen::Vector3d point = PointAtImageRadius(
      unit, centre, unit.eye(centre).sub_image.radius_px - inside_px,
      kDistanceMm);
  const RenderedSpot spot = RenderSpots(unit, {point}, config, kSeed);
  const SubImageSpot s =
      FindSpotInEye(spot.raw, unit, centre, SpotDetectionOptions());
  ASSERT_EQ(s.status, SpotStatus::kFound) << s.message;
  EXPECT_NEAR(s.edge_distance_px, inside_px, kNoisyCentroidPx);
  EXPECT_NEAR(
      s.size_px,
      std::sqrt(config.spot_sigma_px * config.spot_sigma_px + 1.0 / 12.0),
      kSpotSizeTolerancePx);
  EXPECT_FALSE(s.at_disc_edge);
  EXPECT_LT((s.raw_px - ViewsByEye(spot).at(centre).raw_px).norm(),
            kNoisyCentroidPx);
}

// Cut-off tails in an eye a spot narrowly misses are flagged as at the
// disc edge, never passed off as clean centroids.
TEST(SpotCentroidTest, CutOffTailsAreFlaggedAtTheDiscEdge) {
  const CameraUnit unit = SmallNominalUnit();
  const int centre = unit.Layout().CentreEyeId();
  SpotRenderConfig config;
  config.tails_from_outside = true;
  // 2 px (1.3 sigma) outside the centre eye's disc.
  const double outside_px = 2.0;
  const RenderedSpot spot = RenderSpots(
      unit,
      {PointAtImageRadius(unit, centre,
                          unit.eye(centre).sub_image.radius_px + outside_px,
                          kDistanceMm)},
      config, kSeed);
  EXPECT_EQ(ViewsByEye(spot).count(centre), 0u);
  const SubImageSpot s =
      FindSpotInEye(spot.raw, unit, centre, SpotDetectionOptions());
  ASSERT_EQ(s.status, SpotStatus::kFound) << s.message;
  EXPECT_TRUE(s.at_disc_edge);
  EXPECT_LT(s.edge_distance_px, config.spot_sigma_px);
}

TEST(SpotCentroidTest, TrueUnitWithDistortion) {
  const CameraUnit unit = SmallTrueUnit();
  const int centre = unit.Layout().CentreEyeId();
  // Off the axis too, and a second spot seen by other eyes.
  const std::vector<Eigen::Vector3d> points = {
      PointOnAxis(unit, centre, kDistanceMm) + Eigen::Vector3d(60, -30, 0),
      PointOnAxis(unit, 3, 1500.0)};
  const RenderedSpot spot =
      RenderSpots(unit, points, SpotRenderConfig(), kSeed);
  // Check eye by eye where each spot is alone in its sub-image.
  const std::map<int, int> spots_per_eye = LitEyes(unit, points, spot.config);
  const std::vector<SubImageSpot> found =
      FindSpots(spot.raw, unit, SpotDetectionOptions());
  int accurate = 0;
  for (const SpotTruth& view : spot.views) {
    if (spots_per_eye.at(view.eye) != 1) continue;
    const SubImageSpot& s = found[view.eye - 1];
    ASSERT_EQ(s.status, SpotStatus::kFound) << s.message;
    if (s.at_disc_edge) continue;
    EXPECT_LT((s.upright_px - view.upright_px).norm(), kNoisyCentroidPx)
        << "eye " << view.eye;
    ++accurate;
  }
  EXPECT_GE(accurate, 2);
}

TEST(SpotCentroidTest, NoiseFreeCentroidIsExact) {
  const CameraUnit unit = SmallNominalUnit();
  const int centre = unit.Layout().CentreEyeId();
  SpotRenderConfig config;
  config.sensor.photon_noise = false;
  config.sensor.read_noise_e = 0.0;
  // Off the principal point, at a fractional pixel.
  const RenderedSpot spot = RenderSpots(
      unit,
      {PointOnAxis(unit, centre, kDistanceMm) + Eigen::Vector3d(31.3, 17.9, 0)},
      config, kSeed);
  EXPECT_GE(ExpectFoundInTheViewsOnly(unit, spot, SpotDetectionOptions(),
                                      kNoiseFreeCentroidPx),
            1);
}

// The reported sigma matches the scatter of the centroid over noise seeds.
TEST(SpotCentroidTest, UncertaintyMatchesTheScatter) {
  const CameraUnit unit = TinyNominalUnit();
  const int centre = unit.Layout().CentreEyeId();
  const Eigen::Vector3d point =
      PointOnAxis(unit, centre, kDistanceMm) + Eigen::Vector3d(12.3, -8.1, 0);
  SpotRenderConfig config;
  // A fainter spot, so that the scatter is well above the rounding.
  config.peak_signal_e = 2000.0;
  double error2 = 0.0, sigma = 0.0;
  for (int i = 0; i < kUncertaintySeeds; ++i) {
    const RenderedSpot spot = RenderSpots(unit, {point}, config, kSeed + i);
    const SubImageSpot s =
        FindSpotInEye(spot.raw, unit, centre, SpotDetectionOptions());
    ASSERT_EQ(s.status, SpotStatus::kFound) << s.message;
    // A copy: the map is a temporary.
    const SpotTruth truth = ViewsByEye(spot).at(centre);
    error2 += (s.raw_px - truth.raw_px).squaredNorm();
    sigma += s.sigma_px.x() + s.sigma_px.y();
  }
  const double rms_per_axis = std::sqrt(error2 / (2.0 * kUncertaintySeeds));
  const double mean_sigma = sigma / (2.0 * kUncertaintySeeds);
  RecordProperty("rms_error_px", std::to_string(rms_per_axis));
  RecordProperty("mean_sigma_px", std::to_string(mean_sigma));
  EXPECT_GE(rms_per_axis / mean_sigma, kMinSigmaRatio)
      << rms_per_axis << " vs " << mean_sigma;
  EXPECT_LE(rms_per_axis / mean_sigma, kMaxSigmaRatio)
      << rms_per_axis << " vs " << mean_sigma;
  EXPECT_LT(rms_per_axis, kNoisyCentroidPx);
}

TEST(SpotCentroidTest, NoSpotAnywhere) {
  const CameraUnit unit = SmallNominalUnit();
  const RenderedSpot spot = RenderSpots(unit, {}, SpotRenderConfig(), kSeed);
  const std::vector<SubImageSpot> found =
      FindSpots(spot.raw, unit, SpotDetectionOptions());
  for (const SubImageSpot& s : found) {
    EXPECT_EQ(s.status, SpotStatus::kNoSpot) << s.message;
    EXPECT_TRUE(s.component_pixels.empty());
    EXPECT_GT(s.noise_dn, 0.0);
  }
  const SpotImageSummary summary = SummariseSpots(found);
  EXPECT_FALSE(summary.ok);
  EXPECT_EQ(summary.found, 0);
  EXPECT_EQ(summary.message, "no spot found in any sub-image");
}

TEST(SpotCentroidTest, TwoSpotsInOneSubImage) {
  const CameraUnit unit = SmallNominalUnit();
  const int centre = unit.Layout().CentreEyeId();
  // 40 mm apart at 3 m: about 20 px apart on the sensor.
  const Eigen::Vector3d a = PointOnAxis(unit, centre, kDistanceMm);
  const Eigen::Vector3d b = a + Eigen::Vector3d(40.0, 0.0, 0.0);
  const RenderedSpot spot =
      RenderSpots(unit, {a, b}, SpotRenderConfig(), kSeed);
  const SubImageSpot s =
      FindSpotInEye(spot.raw, unit, centre, SpotDetectionOptions());
  EXPECT_EQ(s.status, SpotStatus::kMultipleSpots);
  ASSERT_EQ(s.component_pixels.size(), 2u);
  EXPECT_TRUE(Contains(s.message, "eye " + std::to_string(centre) +
                                      ": two spots in the sub-image "
                                      "(components of "))
      << s.message;
  const SpotImageSummary summary =
      SummariseSpots(FindSpots(spot.raw, unit, SpotDetectionOptions()));
  EXPECT_FALSE(summary.ok);
  EXPECT_EQ(summary.message.rfind("two or more spots", 0), 0u)
      << summary.message;
}

TEST(SpotCentroidTest, SpotAboveTheFullWellIsSaturated) {
  const CameraUnit unit = SmallNominalUnit();
  const int centre = unit.Layout().CentreEyeId();
  SpotRenderConfig config;
  config.peak_signal_e = 2.0 * config.sensor.full_well_e;
  const RenderedSpot spot = RenderSpots(
      unit, {PointOnAxis(unit, centre, kDistanceMm)}, config, kSeed);
  const std::vector<SubImageSpot> found =
      FindSpots(spot.raw, unit, SpotDetectionOptions());
  const SubImageSpot& s = found[centre - 1];
  EXPECT_EQ(s.status, SpotStatus::kSaturated);
  EXPECT_EQ(s.peak_dn, 65535.0);
  const SpotImageSummary summary = SummariseSpots(found);
  EXPECT_FALSE(summary.ok);
  EXPECT_EQ(summary.message.rfind("saturated spot in eye ", 0), 0u)
      << summary.message;
  EXPECT_TRUE(Contains(summary.message, "(peak 65535 DN")) << summary.message;
  EXPECT_TRUE(Contains(summary.message, "): reduce exposure"))
      << summary.message;
}

TEST(SpotCentroidTest, EightBitImage) {
  const CameraUnit unit = SmallNominalUnit();
  const int centre = unit.Layout().CentreEyeId();
  SpotRenderConfig config;
  config.sensor.bit_depth = 8;
  const RenderedSpot spot = RenderSpots(
      unit, {PointOnAxis(unit, centre, kDistanceMm)}, config, kSeed);
  SpotDetectionOptions options;
  options.gain_e_per_dn = config.sensor.EffectiveGain();
  const SubImageSpot s = FindSpotInEye(spot.raw, unit, centre, options);
  ASSERT_EQ(s.status, SpotStatus::kFound) << s.message;
  EXPECT_LT((s.raw_px - ViewsByEye(spot).at(centre).raw_px).norm(),
            kNoisyCentroidPx);
}

TEST(SpotCentroidTest, WrongImageIsAFormatError) {
  const CameraUnit unit = SmallNominalUnit();
  for (const cv::Mat& image :
       {cv::Mat(100, 100, CV_16UC1, cv::Scalar(0)),
        cv::Mat(2048, 2048, CV_32FC1, cv::Scalar(0)),
        cv::Mat(2048, 2048, CV_8UC3, cv::Scalar(0)), cv::Mat()}) {
    try {
      FindSpots(image, unit, SpotDetectionOptions());
      FAIL() << "accepted a " << image.cols << " x " << image.rows << " image";
    } catch (const FormatError& e) {
      EXPECT_TRUE(Contains(e.what(), "2048 x 2048")) << e.what();
    }
  }
}

TEST(SpotCentroidTest, BadOptionsAreRejected) {
  const CameraUnit unit = TinyNominalUnit();
  const cv::Mat image(1200, 1200, CV_16UC1, cv::Scalar(0));
  SpotDetectionOptions options;
  options.min_pixels = 0;
  EXPECT_THROW(FindSpots(image, unit, options), std::invalid_argument);
}

// The whole path on disk: render, write, read back, find.
TEST(SpotCentroidTest, WrittenImageReadsBackAndMeasuresTheSame) {
  const CameraUnit unit = TinyNominalUnit();
  const RenderedSpot spot = RenderSpots(
      unit, {PointOnAxis(unit, 7, kDistanceMm)}, SpotRenderConfig(), kSeed);
  ScopedTestDir dir;
  WriteSpotImage(dir.File("spot.png"), spot);
  const cv::Mat raw = ReadRawImage(dir.File("spot.png"));
  const SubImageSpot a =
      FindSpotInEye(spot.raw, unit, 7, SpotDetectionOptions());
  const SubImageSpot b = FindSpotInEye(raw, unit, 7, SpotDetectionOptions());
  ASSERT_EQ(b.status, SpotStatus::kFound) << b.message;
  EXPECT_EQ(a.raw_px, b.raw_px);
}

}  // namespace
}  // namespace omma
