#include "datasets-synthetic/spot_renderer.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <stdexcept>

#include "model/file_io.h"
#include "tests/measure/spot_test_util.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

using testing::PointOnAxis;
using testing::SmallNominalUnit;
using testing::TinyNominalUnit;

constexpr uint64_t kSeed = 20221;
constexpr double kDistanceMm = 3000.0;
// Pixel-exact quantities (round trips, the inversion) in pixels.
constexpr double kExactPx = 1e-9;
// A noise-free spot's raw centroid against its truth: the rounding to DN
// and the dropped 6-sigma tails only.
constexpr double kNoiseFreeCentroidPx = 1e-3;
// Relative tolerance of background statistics over ~1e6 pixels.
constexpr double kStatisticsRel = 0.02;

SpotRenderConfig NoiseFree() {
  SpotRenderConfig config;
  config.sensor.photon_noise = false;
  config.sensor.read_noise_e = 0.0;
  return config;
}

// The eyes whose disc holds the projection of `point`, found directly.
std::set<int> EyesSeeing(const CameraUnit& unit, const Eigen::Vector3d& point) {
  std::set<int> eyes;
  for (const Eye& eye : unit.eyes()) {
    const auto pixel = eye.intrinsics.Project(eye.eye_from_rig * point);
    if (pixel && eye.sub_image.ContainsUpright(*pixel)) eyes.insert(eye.id);
  }
  return eyes;
}

TEST(SpotRendererTest, ViewsAreTheEyesWhoseDiscHoldsTheProjection) {
  const CameraUnit unit = SmallNominalUnit();
  const int centre = unit.Layout().CentreEyeId();
  // On the centre eye's axis only the centre eye sees the spot: its six
  // neighbours, whose axes diverge by 7 deg, see it 7 deg plus the
  // parallax off axis, just outside their 7 deg fields. In the middle of
  // the rhombus (centre, 1, 2, 6) all four eyes see it.
  const Eigen::Vector3d on_axis = PointOnAxis(unit, centre, kDistanceMm);
  const Eigen::Vector3d rhombus =
      testing::PointBetween(unit, centre, 1, kDistanceMm);
  const RenderedSpot spot =
      RenderSpots(unit, {on_axis, rhombus}, NoiseFree(), kSeed);

  std::set<int> eyes[2];
  for (const SpotTruth& view : spot.views) {
    ASSERT_TRUE(view.point == 0 || view.point == 1);
    eyes[view.point].insert(view.eye);
    const SubImage& sub = unit.eye(view.eye).sub_image;
    EXPECT_LT((sub.UprightToRaw(view.upright_px) - view.raw_px).norm(),
              kExactPx);
  }
  EXPECT_EQ(eyes[0], EyesSeeing(unit, on_axis));
  EXPECT_EQ(eyes[1], EyesSeeing(unit, rhombus));
  EXPECT_EQ(eyes[0], std::set<int>({centre}));
  EXPECT_EQ(eyes[1], std::set<int>({1, 2, 6, centre}));
  // The centre eye sees the on-axis spot at its principal point.
  const SpotTruth& centre_view = spot.views.front();
  ASSERT_EQ(centre_view.eye, centre);
  const Eye& eye = unit.eye(centre);
  EXPECT_LT((centre_view.upright_px -
             Eigen::Vector2d(eye.intrinsics.cx(), eye.intrinsics.cy()))
                .norm(),
            kExactPx);
}

TEST(SpotRendererTest, SameSeedSameImageOtherSeedOtherImage) {
  const CameraUnit unit = TinyNominalUnit();
  const Eigen::Vector3d point = PointOnAxis(unit, 7, kDistanceMm);
  const SpotRenderConfig config;
  const RenderedSpot a = RenderSpots(unit, {point}, config, kSeed);
  const RenderedSpot b = RenderSpots(unit, {point}, config, kSeed);
  const RenderedSpot c = RenderSpots(unit, {point}, config, kSeed + 1);
  ASSERT_EQ(a.raw.type(), CV_16UC1);
  EXPECT_EQ(cv::countNonZero(a.raw != b.raw), 0);
  EXPECT_GT(cv::countNonZero(a.raw != c.raw), a.raw.total() / 2);
}

// A noise-free render puts light only into the viewing eyes' discs, with
// the spot's total electrons, centred (in raw pixels) on the truth: the
// inversion is applied.
TEST(SpotRendererTest, NoiseFreeLightSitsOnTheTruthInsideTheDiscs) {
  const CameraUnit unit = SmallNominalUnit();
  const int centre = unit.Layout().CentreEyeId();
  // Off the principal point, so that the inversion matters.
  const Eigen::Vector3d point =
      PointOnAxis(unit, centre, kDistanceMm) + Eigen::Vector3d(50.0, 20.0, 0);
  SpotRenderConfig config = NoiseFree();
  config.sensor.background_e = 0.0;
  const RenderedSpot spot = RenderSpots(unit, {point}, config, kSeed);
  const double gain = config.sensor.EffectiveGain();

  // Every lit pixel is inside the disc of an eye that sees the spot.
  std::set<int> seeing;
  for (const SpotTruth& view : spot.views) seeing.insert(view.eye);
  for (int r = 0; r < spot.raw.rows; ++r) {
    for (int c = 0; c < spot.raw.cols; ++c) {
      if (spot.raw.at<uint16_t>(r, c) == 0) continue;
      bool inside = false;
      for (const int id : seeing) {
        const SubImage& sub = unit.eye(id).sub_image;
        inside |=
            (Eigen::Vector2d(c, r) - sub.centre_px).norm() <= sub.radius_px;
      }
      ASSERT_TRUE(inside) << "lit pixel (" << c << ", " << r << ")";
    }
  }

  const SpotTruth* view = nullptr;
  for (const SpotTruth& v : spot.views) {
    if (v.eye == centre) view = &v;
  }
  ASSERT_NE(view, nullptr);
  // Raw centroid over a 6-sigma box about the truth.
  const int reach = static_cast<int>(std::ceil(6 * config.spot_sigma_px));
  const int cx = static_cast<int>(std::lround(view->raw_px.x()));
  const int cy = static_cast<int>(std::lround(view->raw_px.y()));
  double sum = 0, sx = 0, sy = 0;
  for (int r = cy - reach; r <= cy + reach; ++r) {
    for (int c = cx - reach; c <= cx + reach; ++c) {
      const double v = spot.raw.at<uint16_t>(r, c);
      sum += v;
      sx += v * c;
      sy += v * r;
    }
  }
  EXPECT_LT((Eigen::Vector2d(sx / sum, sy / sum) - view->raw_px).norm(),
            kNoiseFreeCentroidPx);
  const double total_e = config.peak_signal_e * 2 * M_PI *
                         config.spot_sigma_px * config.spot_sigma_px;
  EXPECT_NEAR(sum * gain, total_e, kStatisticsRel * total_e);
}

// The spot on the centre axis misses the neighbours' discs by about 4.7 px
// (3 sigmas): their disc edges stay dark unless tails_from_outside.
TEST(SpotRendererTest, TailsFromOutsideLightTheEdgeOfNarrowlyMissedDiscs) {
  const CameraUnit unit = SmallNominalUnit();
  const int centre = unit.Layout().CentreEyeId();
  const Eigen::Vector3d point = PointOnAxis(unit, centre, kDistanceMm);
  SpotRenderConfig config = NoiseFree();
  config.sensor.background_e = 0.0;
  const auto lit_pixels = [&](const cv::Mat& raw, int id) {
    const SubImage& sub = unit.eye(id).sub_image;
    const cv::Rect window(sub.window_x, sub.window_y, sub.window_size,
                          sub.window_size);
    int lit = 0;
    for (int r = window.y; r < window.br().y; ++r) {
      for (int c = window.x; c < window.br().x; ++c) {
        if ((Eigen::Vector2d(c, r) - sub.centre_px).norm() <= sub.radius_px &&
            raw.at<uint16_t>(r, c) > 0) {
          ++lit;
        }
      }
    }
    return lit;
  };
  const RenderedSpot without = RenderSpots(unit, {point}, config, kSeed);
  config.tails_from_outside = true;
  const RenderedSpot with = RenderSpots(unit, {point}, config, kSeed);
  ASSERT_EQ(with.views.size(), 1u);
  EXPECT_GT(lit_pixels(without.raw, centre), 0);
  for (int id = 1; id <= 6; ++id) {
    EXPECT_EQ(lit_pixels(without.raw, id), 0) << "eye " << id;
    EXPECT_GT(lit_pixels(with.raw, id), 0) << "eye " << id;
  }
}

TEST(SpotRendererTest, BackgroundNoiseCoversTheWholeSensor) {
  const CameraUnit unit = TinyNominalUnit();
  const SpotRenderConfig config;
  const RenderedSpot spot = RenderSpots(unit, {}, config, kSeed);
  EXPECT_TRUE(spot.views.empty());
  cv::Scalar mean, stddev;
  cv::meanStdDev(spot.raw, mean, stddev);
  const double gain = config.sensor.EffectiveGain();
  const double expected_sigma =
      std::sqrt(config.sensor.background_e +
                config.sensor.read_noise_e * config.sensor.read_noise_e) /
      gain;
  EXPECT_NEAR(mean[0], config.sensor.background_e / gain,
              kStatisticsRel * config.sensor.background_e / gain);
  EXPECT_NEAR(stddev[0], expected_sigma, kStatisticsRel * expected_sigma);
  // The corner of the sensor lies outside every disc and is noisy too.
  cv::Scalar corner_mean, corner_stddev;
  cv::meanStdDev(spot.raw(cv::Rect(0, 0, 40, 40)), corner_mean, corner_stddev);
  EXPECT_GT(corner_stddev[0], 0.5 * expected_sigma);
}

// Poisson photon statistics where the background is faint (below the
// Gaussian switch at 30 e-): mean and variance both equal the mean.
TEST(SpotRendererTest, FaintBackgroundIsPoisson) {
  const CameraUnit unit = TinyNominalUnit();
  SpotRenderConfig config;
  config.sensor.background_e = 4.0;
  config.sensor.read_noise_e = 0.0;
  config.sensor.gain_e_per_dn = 1.0;
  const RenderedSpot spot = RenderSpots(unit, {}, config, kSeed);
  cv::Scalar mean, stddev;
  cv::meanStdDev(spot.raw, mean, stddev);
  EXPECT_NEAR(mean[0], 4.0, kStatisticsRel * 4.0);
  EXPECT_NEAR(stddev[0] * stddev[0], 4.0, kStatisticsRel * 4.0);
}

TEST(SpotRendererTest, BrightSpotClipsAtTheFullWell) {
  const CameraUnit unit = TinyNominalUnit();
  SpotRenderConfig config;
  config.peak_signal_e = 2.0 * config.sensor.full_well_e;
  const RenderedSpot spot =
      RenderSpots(unit, {PointOnAxis(unit, 7, kDistanceMm)}, config, kSeed);
  double max_value = 0;
  cv::minMaxLoc(spot.raw, nullptr, &max_value);
  EXPECT_EQ(max_value, 65535.0);
  // About the pixels within sigma sqrt(2 ln 2) of the centre saturate.
  EXPECT_GE(cv::countNonZero(spot.raw == 65535), 5);
}

TEST(SpotRendererTest, EightBitImagesMapTheFullWellTo255) {
  const CameraUnit unit = TinyNominalUnit();
  SpotRenderConfig config;
  config.sensor.bit_depth = 8;
  config.peak_signal_e = 2.0 * config.sensor.full_well_e;
  EXPECT_DOUBLE_EQ(config.sensor.EffectiveGain(),
                   config.sensor.full_well_e / 255.0);
  const RenderedSpot spot =
      RenderSpots(unit, {PointOnAxis(unit, 7, kDistanceMm)}, config, kSeed);
  ASSERT_EQ(spot.raw.type(), CV_8UC1);
  double max_value = 0;
  cv::minMaxLoc(spot.raw, nullptr, &max_value);
  EXPECT_EQ(max_value, 255.0);
}

TEST(SpotRendererTest, BadConfigIsRejected) {
  const CameraUnit unit = TinyNominalUnit();
  SpotRenderConfig config;
  config.spot_sigma_px = 0.0;
  EXPECT_THROW(RenderSpots(unit, {}, config, kSeed), std::invalid_argument);
  config = SpotRenderConfig();
  config.sensor.bit_depth = 12;
  try {
    config.Check();
    FAIL() << "bit_depth 12 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "bit_depth")) << e.what();
  }
}

TEST(SpotRendererTest, WritesImageAndTruthThatReadBack) {
  const CameraUnit unit = TinyNominalUnit();
  const std::vector<Eigen::Vector3d> points = {
      PointOnAxis(unit, 7, kDistanceMm), PointOnAxis(unit, 1, kDistanceMm)};
  const RenderedSpot spot =
      RenderSpots(unit, points, SpotRenderConfig(), kSeed);
  ScopedTestDir dir;
  const std::string png = dir.File("spot.png");
  WriteSpotImage(png, spot);
  EXPECT_EQ(dir.Entries(),
            (std::vector<std::string>{"spot.png", "spot.truth.json"}));
  EXPECT_EQ(SpotTruthPath(png), dir.File("spot.truth.json"));

  const cv::Mat back = cv::imread(png, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::countNonZero(back != spot.raw), 0);

  const SpotTruthFile truth = ReadSpotTruth(SpotTruthPath(png));
  EXPECT_EQ(truth.image, "spot.png");
  EXPECT_EQ(truth.width_px, 1200);
  EXPECT_EQ(truth.seed, kSeed);
  ASSERT_EQ(truth.points_in_rig.size(), 2u);
  EXPECT_LT((truth.points_in_rig[1] - points[1]).norm(), 1e-9);
  ASSERT_EQ(truth.views.size(), spot.views.size());
  for (size_t i = 0; i < truth.views.size(); ++i) {
    EXPECT_EQ(truth.views[i].point, spot.views[i].point);
    EXPECT_EQ(truth.views[i].eye, spot.views[i].eye);
    EXPECT_LT((truth.views[i].raw_px - spot.views[i].raw_px).norm(), 1e-9);
    EXPECT_LT((truth.views[i].upright_px - spot.views[i].upright_px).norm(),
              1e-9);
  }
  EXPECT_EQ(truth.config.sensor.bit_depth, 16);
  EXPECT_DOUBLE_EQ(truth.config.sensor.gain_e_per_dn,
                   SpotRenderConfig().sensor.EffectiveGain());

  // The same config and seed render the same image again.
  const RenderedSpot again =
      RenderSpots(unit, truth.points_in_rig, truth.config, truth.seed);
  EXPECT_EQ(cv::countNonZero(again.raw != back), 0);
}

TEST(SpotRendererTest, TruthFileErrorsNameFileAndKey) {
  ScopedTestDir dir;
  const std::string path = dir.File("bad.truth.json");
  WriteJsonFile(path, {{"format", "omma.spot_truth"},
                       {"version", 1},
                       {"image", "x.png"},
                       {"width_px", 10},
                       {"height_px", 10},
                       {"seed", 1},
                       {"points_in_rig", {{0, 0, 1000}}},
                       {"views",
                        {{{"point", 3},
                          {"eye", 1},
                          {"upright_px", {1, 2}},
                          {"raw_px", {1, 2}}}}},
                       {"render", SpotRenderConfigToJson({})}});
  try {
    ReadSpotTruth(path);
    FAIL() << "a view of point 3 of 1 was accepted";
  } catch (const FormatError& e) {
    EXPECT_TRUE(Contains(e.what(), path)) << e.what();
    EXPECT_TRUE(Contains(e.what(), "views[0].point")) << e.what();
  }
}

// The paper-default sensor (5120 x 5120, 127 eyes): the time to render
// one image, for the record (not asserted: the machine may be shared).
TEST(SpotRendererTest, PaperDefaultSensorTiming) {
  const CameraUnit unit =
      CameraUnit::Nominal(ShellConfig(), SensorConfig(), testing::kFocalPx);
  const Eigen::Vector3d point = PointOnAxis(unit, 127, kDistanceMm);
  const auto start = std::chrono::steady_clock::now();
  const RenderedSpot spot =
      RenderSpots(unit, {point}, SpotRenderConfig(), kSeed);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  EXPECT_EQ(spot.raw.cols, 5120);
  EXPECT_EQ(spot.views.size(), 1u);
  RecordProperty("render_5120_seconds", std::to_string(seconds));
  std::printf("rendering one 5120 x 5120 spot image: %.3f s\n", seconds);
}

}  // namespace
}  // namespace omma
