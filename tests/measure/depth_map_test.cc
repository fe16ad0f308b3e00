// The depth map (measure/depth_map.h) on the small true unit (19 eyes)
// with its exact calibration: a textured board at 1.2 m before a plain
// (untextured) wall at 2.5 m, rendered once (datasets-synthetic's scene
// renderer) and judged per panorama pixel against the range along the
// pixel's own ray (Scene::Intersect from its reference eye's optical
// centre). Also the steps' building blocks: box sums and the parabola.
#include "measure/depth_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "datasets-synthetic/raw_renderer.h"
#include "datasets-synthetic/scene.h"
#include "datasets-synthetic/scene_renderer.h"
#include "datasets-synthetic/synthetic_config.h"
#include "measure/box_sums.h"
#include "measure/depth_core.h"
#include "measure/depth_selection.h"
#include "measure/triangulation.h"
#include "model/calibration.h"
#include "model/file_io.h"
#include "model/statistics.h"
#include "tests/measure/spot_test_util.h"

namespace omma {
namespace {

constexpr char kSceneJson[] = R"({
  "format": "omma.scene", "version": 1, "name": "board-before-plain-wall",
  "background_reflectance": 0.03,
  "texture": {"seed": 21, "finest_mm": 1.0, "coarsest_mm": 32.0,
              "mean": 0.5, "contrast": 1.0},
  "objects": [
    {"type": "plane", "name": "board", "centre_mm": [0, 0, 1200],
     "normal": [0, 0, -1], "size_mm": [500, 400]},
    {"type": "plane", "name": "plain wall", "centre_mm": [0, 0, 2500],
     "normal": [0, 0, -1], "texture": {"contrast": 0.0, "mean": 0.5}}]})";
constexpr int kBoard = 0;
constexpr int kWall = 1;

// On the board, with the exact calibration (matching noise only): the
// median and 90th percentile of |range / true - 1| (measured 0.078 % and
// 0.30 % by avg-binocular, 0.073 % and 0.24 % by nview), the share of the
// board's pixels with a depth (measured 95.6 %; its outline loses its
// depth to the edge tests), the share of those more than 10 % off
// (measured 26 pixels, 0.01 %) and their median confidence (the kept
// partners' mean ZNCC; measured 0.998).
constexpr double kMaxMedianErrorPct = 0.2;
constexpr double kMaxP90ErrorPct = 0.6;
constexpr double kMinBoardCompleteness = 0.9;
constexpr double kWrongRelError = 0.1;
constexpr double kMaxWrongShare = 0.005;
constexpr double kMinBoardMedianConfidence = 0.95;
// The plain wall has nothing to match: no pixel of it gets a depth near
// its own range; the board's depth spreads onto it along the board's
// outline, where a window holds the board's texture (measured 1.2 % of
// the wall's pixels, a median 2 px from the board; without the
// centre-texture test of step 3, 1.5 % and 3 px).
constexpr double kMaxWallWithDepthShare = 0.02;
constexpr double kMaxMedianSpreadPx = 2.5;
// Every kept correspondence triangulated by the Triangulator: the
// binocular points of its partners average to the map's avg-binocular
// range (relative; measured at most 5.5e-5), and its n-view point lies
// near the map's n-view range (measured median 2.0e-5, p90 1.6e-4). The
// n-view point is free to leave the reference ray, and a partner whose
// fine peak was not bracketed keeps its coarse start with the weight
// n / (1 - ZNCC) in the map but a sigma of half a step in its
// correspondence, so the two n-view estimates differ there (up to 2.6 %
// measured).
constexpr double kMaxBinocularDisagreement = 1e-4;
constexpr double kMaxMedianNViewDisagreement = 1e-4;
constexpr double kMaxP90NViewDisagreement = 1e-3;

struct PixelTruth {
  int object = -1;  // -1: the background
  double range_mm = 0.0;
};

struct Fixture {
  CameraUnit truth;
  Scene scene;
  Calibration calibration;
  DepthMap map;
  // Per panorama pixel (row-major), the truth along the pixel's ray.
  std::vector<PixelTruth> pixels;
};

// Where the ray of panorama pixel (u, v) from its owner's optical centre
// meets the scene: the depth map's convention (depth_map.h).
PixelTruth TruthAt(const Panorama& panorama, const Scene& scene, int u, int v) {
  const int id = panorama.owner().at<int16_t>(v, u);
  if (id == 0) return {};
  const EyeGeometry& eye = panorama.eye(id);
  const Eigen::Vector3d ray = panorama.PointAt(u, v, 1.0) - eye.centre;
  const std::optional<SceneHit> hit = scene.Intersect(eye.centre, ray);
  if (!hit) return {};
  return {hit->object, hit->range_mm};
}

const Fixture& Rendered() {
  static const Fixture* fixture = [] {
    auto* f = new Fixture;
    f->truth = testing::SmallTrueUnit();
    f->scene = SceneFromJson(
        JsonNode::Root(nlohmann::json::parse(kSceneJson), "scene"));
    const SyntheticConfig config =
        ReadSyntheticConfig(std::string(OMMA_CONFIG_DIR) + "/small.json");
    const RenderedScene image =
        SceneRenderer(f->truth, f->scene, config.render)
            .Render(SceneNoiseSeed(5), FlatFieldNoiseSeed(5));
    f->calibration = CalibrationFromUnit(f->truth);
    DepthMapOptions options;
    options.threads = 2;
    options.methods = {TriangulationMethod::kAveragedBinocular,
                       TriangulationMethod::kNView};
    options.keep_correspondences_every = 101;
    // The scene lies beyond 1.2 m: fewer hypotheses, a faster test.
    options.min_range_mm = 1000.0;
    f->map = ComputeDepthMap(f->calibration, image.raw, "scene.png", image.flat,
                             "scene.flat.png", options);
    const int size = f->map.panorama.geometry().size;
    for (int v = 0; v < size; ++v) {
      for (int u = 0; u < size; ++u) {
        f->pixels.push_back(TruthAt(f->map.panorama, f->scene, u, v));
      }
    }
    return f;
  }();
  return *fixture;
}

// Entry i of a row-major panorama array as a pixel of `image`.
cv::Point Pixel(const cv::Mat& image, size_t i) {
  return cv::Point(static_cast<int>(i) % image.cols,
                   static_cast<int>(i) / image.cols);
}

TEST(DepthMapTest, TheBoardsRangeIsRecoveredByBothTriangulations) {
  const Fixture& f = Rendered();
  ASSERT_EQ(f.map.range_mm.size(), 2u);
  for (size_t m = 0; m < f.map.range_mm.size(); ++m) {
    const std::string method = MethodName(f.map.methods[m]);
    const cv::Mat& range = f.map.range_mm[m];
    std::vector<double> errors;
    int board = 0, wrong = 0;
    for (size_t i = 0; i < f.pixels.size(); ++i) {
      if (f.pixels[i].object != kBoard) continue;
      ++board;
      const float rho = range.at<float>(Pixel(range, i));
      if (std::isnan(rho)) continue;
      const double error = std::abs(rho / f.pixels[i].range_mm - 1.0);
      errors.push_back(error);
      wrong += error > kWrongRelError;
    }
    ASSERT_GT(board, 50000) << method;
    const double completeness = static_cast<double>(errors.size()) / board;
    std::printf(
        "%s: median %.3f %%, p90 %.3f %%, board completeness %.3f, %d wrong\n",
        method.c_str(), 100.0 * Percentile(errors, 0.5),
        100.0 * Percentile(errors, 0.9), completeness, wrong);
    EXPECT_LT(100.0 * Percentile(errors, 0.5), kMaxMedianErrorPct) << method;
    EXPECT_LT(100.0 * Percentile(errors, 0.9), kMaxP90ErrorPct) << method;
    EXPECT_GE(completeness, kMinBoardCompleteness) << method;
    EXPECT_LE(static_cast<double>(wrong) / errors.size(), kMaxWrongShare)
        << method << ": " << wrong << " of " << errors.size();
  }
}

TEST(DepthMapTest, APlainWallGetsNoDepthOfItsOwn) {
  const Fixture& f = Rendered();
  const cv::Mat& range = f.map.range_mm.back();
  // Each panorama pixel's distance (px) from the nearest board pixel.
  cv::Mat not_board(range.size(), CV_8UC1, cv::Scalar(255));
  for (size_t i = 0; i < f.pixels.size(); ++i) {
    if (f.pixels[i].object == kBoard)
      not_board.at<uint8_t>(Pixel(range, i)) = 0;
  }
  cv::Mat from_board;
  cv::distanceTransform(not_board, from_board, cv::DIST_L2,
                        cv::DIST_MASK_PRECISE);
  int wall = 0, near_its_range = 0;
  std::vector<double> spread;  // of the wall's pixels with a depth
  for (size_t i = 0; i < f.pixels.size(); ++i) {
    if (f.pixels[i].object != kWall) continue;
    ++wall;
    const float rho = range.at<float>(Pixel(range, i));
    if (std::isnan(rho)) continue;
    spread.push_back(from_board.at<float>(Pixel(range, i)));
    near_its_range +=
        std::abs(rho / f.pixels[i].range_mm - 1.0) <= kWrongRelError;
  }
  std::printf(
      "wall: %zu of %d pixels with a depth (%d near its range), %.1f px from "
      "the board (median)\n",
      spread.size(), wall, near_its_range, Percentile(spread, 0.5));
  ASSERT_GT(wall, 100000);
  EXPECT_EQ(near_its_range, 0);
  EXPECT_LT(static_cast<double>(spread.size()) / wall, kMaxWallWithDepthShare);
  EXPECT_LT(Percentile(spread, 0.5), kMaxMedianSpreadPx);
}

TEST(DepthMapTest, ConfidenceEyesAndUnitsMarkThePixelsWithADepth) {
  const Fixture& f = Rendered();
  const DepthMap& map = f.map;
  EXPECT_EQ(map.stats.eyes_matched, 19);
  EXPECT_EQ(map.stats.matched_pixels, cv::countNonZero(map.eyes_used));
  int owned = 0, with_unit = 0;
  std::vector<double> board_confidence;
  for (int v = 0; v < map.eyes_used.rows; ++v) {
    for (int u = 0; u < map.eyes_used.cols; ++u) {
      const int owner = map.panorama.owner().at<int16_t>(v, u);
      const int eyes = map.eyes_used.at<uint8_t>(v, u);
      const float confidence = map.confidence.at<float>(v, u);
      const bool has_depth = !std::isnan(map.range_mm[0].at<float>(v, u));
      ASSERT_EQ(has_depth, !std::isnan(map.range_mm[1].at<float>(v, u)));
      if (owner == 0) {
        ASSERT_FALSE(has_depth) << u << ", " << v;
        continue;
      }
      ++owned;
      const int n3 = map.unit_n3.at<int16_t>(v, u);
      if (n3 != 0) {
        ++with_unit;
        const std::vector<int>& neighbours = map.panorama.neighbours(owner);
        ASSERT_NE(std::find(neighbours.begin(), neighbours.end(), n3),
                  neighbours.end())
            << "n3 " << n3 << " of eye " << owner;
      }
      if (eyes == 0) {
        ASSERT_EQ(confidence, 0.0f);
        continue;
      }
      ASSERT_TRUE(has_depth);
      ASSERT_GE(eyes, 2);
      ASSERT_LE(eyes, 1 + kMaxPartners);
      // The kept partners' mean ZNCC at their refined peaks.
      ASSERT_GT(confidence, 0.0f);
      ASSERT_LE(confidence, 1.0f);
      if (f.pixels[static_cast<size_t>(v) * map.eyes_used.cols + u].object ==
          kBoard) {
        board_confidence.push_back(confidence);
      }
    }
  }
  std::printf("owned %d, with a unit %d; board median confidence %.4f\n", owned,
              with_unit, Percentile(board_confidence, 0.5));
  EXPECT_GT(Percentile(board_confidence, 0.5), kMinBoardMedianConfidence);
  EXPECT_EQ(map.stats.panorama_pixels, owned);
  EXPECT_GT(with_unit, 0.95 * owned);
}

TEST(DepthMapTest, KeptCorrespondencesTriangulateToTheMapsRanges) {
  const Fixture& f = Rendered();
  const Triangulator triangulator(f.calibration);
  ASSERT_GT(f.map.correspondences.size(), 1000u);
  std::vector<double> disagreement[2];  // per method, relative
  for (const PixelCorrespondence& pc : f.map.correspondences) {
    ASSERT_GE(pc.views.size(), 2u);
    ASSERT_EQ(pc.views[0].eye, pc.reference_eye);
    ASSERT_EQ(pc.ranges_mm.size(), 2u);
    for (size_t m = 0; m < 2; ++m) {
      const Point3D point = triangulator.Estimate(f.map.methods[m], pc.views);
      disagreement[m].push_back(
          std::abs(point.distance_mm / pc.ranges_mm[m] - 1.0));
    }
  }
  const std::vector<double>& binocular = disagreement[0];
  const std::vector<double>& nview = disagreement[1];
  std::printf(
      "avg-binocular: max %.1e; nview: median %.1e, p90 %.1e, max %.1e\n",
      Percentile(binocular, 1.0), Percentile(nview, 0.5),
      Percentile(nview, 0.9), Percentile(nview, 1.0));
  EXPECT_LT(Percentile(binocular, 1.0), kMaxBinocularDisagreement);
  EXPECT_LT(Percentile(nview, 0.5), kMaxMedianNViewDisagreement);
  EXPECT_LT(Percentile(nview, 0.9), kMaxP90NViewDisagreement);
}

TEST(DepthMapOptionsTest, BadOptionsAreRefused) {
  const auto refused = [](auto change) {
    DepthMapOptions options;
    change(&options);
    EXPECT_THROW(options.Check(), std::invalid_argument);
  };
  EXPECT_NO_THROW(DepthMapOptions().Check());
  refused([](DepthMapOptions* o) { o->max_range_mm = o->min_range_mm; });
  refused([](DepthMapOptions* o) { o->sweep_step_px = 0.0; });
  refused([](DepthMapOptions* o) { o->window_half = 0; });
  refused([](DepthMapOptions* o) { o->fine_window_half = 3; });
  refused([](DepthMapOptions* o) { o->min_zncc_single = 0.5; });
  refused([](DepthMapOptions* o) { o->methods.clear(); });
  refused([](DepthMapOptions* o) {
    o->methods = {TriangulationMethod::kBinocular};
  });
}

TEST(BoxSumsTest, EqualTheWindowSumsAwayFromTheBorder) {
  constexpr int kWidth = 23, kHeight = 17, kHalf = 3;
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  std::vector<float> a(kWidth * kHeight), b(a.size()), c(a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    a[i] = uniform(rng);
    b[i] = uniform(rng);
    c[i] = uniform(rng);
  }
  const auto window_sum = [&](const std::vector<float>& in, int x, int y) {
    double sum = 0.0;
    for (int dy = -kHalf; dy <= kHalf; ++dy) {
      for (int dx = -kHalf; dx <= kHalf; ++dx) {
        sum += in[static_cast<size_t>(y + dy) * kWidth + x + dx];
      }
    }
    return sum;
  };
  std::vector<float> scratch, out(a.size(), 7.0f);
  BoxSums(a, kWidth, kHeight, kHalf, &scratch, &out);
  // Spans: row y is summed over columns [first, last] = [y % 4, width - 1].
  std::vector<std::pair<int, int>> spans;
  for (int y = 0; y < kHeight; ++y) spans.emplace_back(y % 4, kWidth - 1);
  std::vector<float> out3;
  BoxSums3(a.data(), b.data(), c.data(), kWidth, kHeight, kHalf, spans,
           &scratch, &out3);
  const size_t plane = a.size();
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const size_t i = static_cast<size_t>(y) * kWidth + x;
      const bool inside =
          x >= kHalf && y >= kHalf && x < kWidth - kHalf && y < kHeight - kHalf;
      if (!inside) {
        EXPECT_EQ(out[i], 7.0f) << "border entries are left as they were";
        continue;
      }
      EXPECT_NEAR(out[i], window_sum(a, x, y), 1e-4) << x << ", " << y;
      // Valid where every row of the window has x inside its span.
      if (x < 3 + kHalf) continue;
      EXPECT_NEAR(out3[i], window_sum(a, x, y), 1e-4) << x << ", " << y;
      EXPECT_NEAR(out3[plane + i], window_sum(b, x, y), 1e-4);
      EXPECT_NEAR(out3[2 * plane + i], window_sum(c, x, y), 1e-4);
    }
  }
}

TEST(ParabolaVertexTest, FindsTheVertexOfADownwardParabola) {
  // f(x) = 2 - 3 (x - 0.3)^2 at -1, 0, 1.
  const auto f = [](double x) { return 2.0 - 3.0 * (x - 0.3) * (x - 0.3); };
  EXPECT_NEAR(ParabolaVertex(f(-1.0), f(0.0), f(1.0)), 0.3, 1e-12);
  // Beyond the samples it is clamped; upwards or flat gives the middle.
  EXPECT_EQ(ParabolaVertex(0.0, 1.0, 1.9), 1.0);
  EXPECT_EQ(ParabolaVertex(1.9, 1.0, 0.0), -1.0);
  EXPECT_EQ(ParabolaVertex(1.0, 0.0, 1.0), 0.0);
  EXPECT_EQ(ParabolaVertex(1.0, 1.0, 1.0), 0.0);
}

}  // namespace
}  // namespace omma
