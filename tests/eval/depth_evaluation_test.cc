// The depth map against the true depth on the small unit (19 eyes): a
// textured plane slanted from about 1.6 to 2.6 m, and a bounded board at
// 1.5 m before the dark background, rendered through the true unit and
// reconstructed with the true calibration (the floor) and with a
// calibration whose per-pair extrinsics each carry their own small
// rotation error (what a pairwise calibration leaves: every measurement
// unit its own systematic error, the paper's "blocky feel").
#include "eval/depth_evaluation.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "measure/depth_map.h"
#include "model/file_io.h"
#include "tests/eval/eval_test_util.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

// Per-pair rotation error of the "pairs" calibration (deg, 1 sigma per
// axis): at 2 m the pair disparity is about 6 px, and 0.005 deg at 1550 px
// focal length moves a match by 0.14 px, a 2 % range error per pair.
constexpr double kPairRotationSigmaDeg = 0.005;
// The true calibration's median range error (%) on the plane: matching
// noise only (measured 0.13 %).
constexpr double kTruthMedianErrorPct = 0.4;
constexpr double kMinCompleteness = 0.9;
constexpr double kMaxWrongFraction = 0.01;
// The pairs calibration's blockiness is at least this many times the
// floor's (measured 0.17 % against 0.013 %), and at least
// kMinPairsBlockinessPct.
constexpr double kBlockinessRatio = 3.0;
constexpr double kMinPairsBlockinessPct = 0.1;

constexpr char kSceneJson[] = R"({
  "format": "omma.scene", "version": 1, "name": "slanted-small",
  "texture": {"seed": 5, "finest_mm": 1.0, "coarsest_mm": 64.0,
              "mean": 0.5, "contrast": 1.0},
  "objects": [{"type": "plane", "centre_mm": [0, 0, 2000],
               "normal": [0.5, 0, -0.8660254]}]})";
// A 600 x 500 mm board, about half of the unit's field, before a dark
// background. Its depth spreads into the background where a window holds
// its texture on one side: without the matcher's centre-texture test
// 3.2 % of the pixels with a depth have no surface (about 4 px, the
// window's half-width, along the border), with it 1.45 % (about 2 px: the
// PSF carries the board's texture a pixel beyond its edge).
constexpr char kBoardSceneJson[] = R"({
  "format": "omma.scene", "version": 1, "name": "board-small",
  "background_reflectance": 0.03,
  "texture": {"seed": 6, "finest_mm": 1.0, "coarsest_mm": 32.0,
              "mean": 0.5, "contrast": 1.0},
  "objects": [{"type": "plane", "centre_mm": [0, 0, 1500],
               "normal": [0, 0, -1], "size_mm": [600, 500]}]})";
constexpr double kMaxDepthWithoutSurface = 0.02;

Calibration PairsWithRotationErrors(const CameraUnit& truth) {
  Calibration c = testing::PerfectCalibration(truth);
  c.method = "pairs";
  c.extrinsics = ExtrinsicsKind::kPairs;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0,
                                          kPairRotationSigmaDeg * M_PI / 180.0);
  for (PairCalibration& p : c.pairs) {
    const Eigen::Vector3d error(normal(rng), normal(rng), normal(rng));
    p.second_from_first =
        Pose::FromRotationVector(error, Eigen::Vector3d::Zero()) *
        p.second_from_first;
  }
  return c;
}

const DepthRow& Row(const std::vector<DepthRow>& rows,
                    const std::string& calibration, const std::string& method,
                    const std::string& scene = "slanted-small") {
  for (const DepthRow& r : rows) {
    if (r.scene == scene && r.calibration == calibration &&
        r.method == method) {
      return r;
    }
  }
  throw std::runtime_error("no row " + scene + "/" + calibration + "/" +
                           method);
}

// RunDepthEvaluation of the scenes (JSON texts) on 2 threads, their files
// named after the process (a test suite's set-up runs before any test) and
// removed after; the table goes to the log.
std::vector<DepthRow> EvaluateScenes(
    const CameraUnit& truth, const std::vector<NamedCalibration>& calibrations,
    const std::vector<std::string>& scene_jsons, DepthEvaluationConfig config) {
  config.scene_files.clear();
  for (size_t i = 0; i < scene_jsons.size(); ++i) {
    config.scene_files.push_back(::testing::TempDir() + "omma_depth_scene_" +
                                 std::to_string(::getpid()) + "_" +
                                 std::to_string(i) + ".json");
    WriteFileAtomically(config.scene_files.back(), scene_jsons[i]);
  }
  config.matching.threads = 2;
  const std::vector<DepthRow> rows =
      RunDepthEvaluation(truth, calibrations, config, "");
  for (const std::string& file : config.scene_files) {
    std::filesystem::remove(file);
  }
  std::fputs(FormatDepthTable(rows).c_str(), stdout);
  return rows;
}

class DepthEvaluationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const CameraUnit truth = testing::SmallTrueUnit();
    rows_ = new std::vector<DepthRow>(
        EvaluateScenes(truth,
                       {{"truth", CalibrationFromUnit(truth, "truth")},
                        {"pairs", PairsWithRotationErrors(truth)}},
                       {kSceneJson, kBoardSceneJson}, DepthEvaluationConfig()));
  }
  static void TearDownTestSuite() { delete rows_; }
  static std::vector<DepthRow>* rows_;
};
std::vector<DepthRow>* DepthEvaluationTest::rows_ = nullptr;

TEST_F(DepthEvaluationTest, TheTrueCalibrationMeetsTheTrueDepth) {
  ASSERT_EQ(rows_->size(), 8u);  // 2 scenes x 2 calibrations x 2 methods
  const DepthMetrics& m = Row(*rows_, "truth", "nview").metrics;
  ASSERT_TRUE(m.median_rel_error_pct);
  EXPECT_LT(*m.median_rel_error_pct, kTruthMedianErrorPct);
  EXPECT_GE(m.completeness, kMinCompleteness)
      << m.eligible_with_depth << " of " << m.eligible_pixels;
  EXPECT_LE(m.wrong_fraction, kMaxWrongFraction);
  EXPECT_GT(m.pixels_with_depth, 100000);  // most of 19 discs
}

TEST_F(DepthEvaluationTest, ABoardsDepthDoesNotSpreadIntoTheBackground) {
  for (const char* method : {"avg-binocular", "nview"}) {
    const DepthMetrics& m = Row(*rows_, "truth", method, "board-small").metrics;
    ASSERT_GT(m.pixels_with_depth, 50000) << method;
    EXPECT_LT(
        static_cast<double>(m.pixels_without_surface) / m.pixels_with_depth,
        kMaxDepthWithoutSurface)
        << method << ": " << m.pixels_without_surface << " of "
        << m.pixels_with_depth;
    EXPECT_GE(m.completeness, kMinCompleteness) << method;
  }
}

TEST_F(DepthEvaluationTest, PerPairErrorsMakeItBlockyAndTheFloorIsNot) {
  const DepthMetrics& floor = Row(*rows_, "truth", "nview").metrics;
  const DepthMetrics& pairs = Row(*rows_, "pairs", "avg-binocular").metrics;
  ASSERT_TRUE(floor.blockiness_pct && pairs.blockiness_pct);
  EXPECT_GT(floor.pairs_across, 1000);
  EXPECT_GT(floor.pairs_inside, 1000);
  EXPECT_GT(*pairs.blockiness_pct, kMinPairsBlockinessPct);
  EXPECT_GT(*pairs.blockiness_pct,
            kBlockinessRatio * std::max(0.0, *floor.blockiness_pct));
  // The per-pair errors also cost accuracy.
  EXPECT_GT(*pairs.median_rel_error_pct, *floor.median_rel_error_pct);
}

// A plane at 12 m, within one sweep step of 1 / max_range (30 m): every
// true peak lies next to the sweep's far end. Before the sweep reached one
// step beyond it, a peak there had no neighbour for its parabola, and its
// refinement kept the far end's range, 30 m: 98 % of the pixels with a
// depth were wrong, the median error 144 %, completeness 51 % (measured).
// Now 0.20 %, 0.84 % and 93.8 % (90.0 % with the outlier bound at the
// window test's 20 %).
constexpr char kFarSceneJson[] = R"({
  "format": "omma.scene", "version": 1, "name": "far-small",
  "texture": {"seed": 7, "finest_mm": 16.0, "coarsest_mm": 512.0,
              "mean": 0.5, "contrast": 1.0},
  "objects": [{"type": "plane", "centre_mm": [0, 0, 12000],
               "normal": [0, 0, -1]}]})";
constexpr double kFarMaxWrongFraction = 0.02;
constexpr double kFarMaxMedianErrorPct = 2.0;
constexpr double kFarMinCompleteness = 0.92;

TEST(FarDepthTest, APlaneNextToTheSweepsFarEndGetsItsDepth) {
  const CameraUnit truth = testing::SmallTrueUnit();
  DepthEvaluationConfig config;
  config.methods = {TriangulationMethod::kNView};
  const std::vector<DepthRow> rows =
      EvaluateScenes(truth, {{"truth", CalibrationFromUnit(truth, "truth")}},
                     {kFarSceneJson}, config);
  const DepthMetrics& m = Row(rows, "truth", "nview", "far-small").metrics;
  ASSERT_GT(m.pixels_with_depth, 50000);
  ASSERT_TRUE(m.median_rel_error_pct);
  EXPECT_LT(*m.median_rel_error_pct, kFarMaxMedianErrorPct);
  EXPECT_LE(m.wrong_fraction, kFarMaxWrongFraction)
      << m.wrong_pixels << " of " << m.pixels_with_depth;
  EXPECT_GE(m.completeness, kFarMinCompleteness)
      << m.eligible_with_depth << " of " << m.eligible_pixels;

  // By true range: the plane lies at 12-14 m over the small unit's field,
  // so the 10-15 m bin holds every pixel with a true surface.
  int binned = 0;
  for (const RangeBinMetrics& b : m.by_true_range)
    binned += b.pixels_with_depth;
  EXPECT_EQ(binned, m.pixels_with_depth - m.pixels_without_surface);
  const auto bin = std::find_if(
      m.by_true_range.begin(), m.by_true_range.end(),
      [](const RangeBinMetrics& b) { return b.from_mm == 10000.0; });
  ASSERT_NE(bin, m.by_true_range.end());
  EXPECT_EQ(bin->to_mm, 15000.0);
  EXPECT_EQ(bin->pixels_with_depth, binned);
  EXPECT_EQ(bin->wrong_pixels, m.wrong_pixels - m.pixels_without_surface);
  ASSERT_TRUE(bin->median_rel_error_pct);
  EXPECT_DOUBLE_EQ(*bin->median_rel_error_pct, *m.median_rel_error_pct);
}

TEST(DepthMapInputTest, AnImageOfAnotherSizeOrUnitIsOneClearError) {
  const CameraUnit truth = testing::SmallTrueUnit();
  const Calibration calibration = CalibrationFromUnit(truth, "truth");
  DepthMapOptions options;
  const cv::Mat small(100, 120, CV_8UC1, cv::Scalar(0));
  try {
    ComputeDepthMap(calibration, small, "raw.png", cv::Mat(), "", options);
    FAIL() << "expected an error";
  } catch (const FormatError& e) {
    EXPECT_TRUE(Contains(e.what(), "raw.png")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "2048")) << e.what();
  }
  // The sensor's size, but no disc where the calibration puts them.
  const cv::Mat uniform(truth.sensor().height_px, truth.sensor().width_px,
                        CV_8UC1, cv::Scalar(120));
  try {
    ComputeDepthMap(calibration, uniform, "other.png", cv::Mat(), "", options);
    FAIL() << "expected an error";
  } catch (const FormatError& e) {
    EXPECT_TRUE(Contains(e.what(), "other.png")) << e.what();
  }
}

}  // namespace
}  // namespace omma
