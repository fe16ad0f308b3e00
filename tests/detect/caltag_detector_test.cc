#include "detect/caltag_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include "tests/detect/caltag_render.h"

namespace omma {
namespace {

using testing::BoardView;
using testing::RenderBoard;
using testing::RenderedBoard;
using testing::RenderSettings;

// Detection never uses the pitch; the synthetic boards use the paper's.
constexpr double kPaperPitchMm = 50.8;
// The real photograph's reference corners are the original detector's,
// which agree with cv::cornerSubPix to 0.045 px RMS.
constexpr double kMaxRmsVsReferencePx = 0.1;
// Against the true projections at PSF sigma 0.7 px and 1 % noise.
constexpr double kMaxRmsVsTruthPx = 0.1;
// A detected corner farther than this from its true projection has a
// wrong id (neighbouring corners are 25 px or more apart).
constexpr double kMaxIdErrorPx = 1.0;
// Of the corners inside the disc by kDiscMarginPx beside a whole marker.
constexpr double kMinRecall = 0.99;
constexpr double kDiscMarginPx = 8.0;
constexpr double kSubImageRadiusPx = 190.0;

std::string SharedData(const std::string& name) {
  return std::string(OMMA_SHARED_DATA_DIR) + "/caltag-real/" + name;
}

struct ReferenceCorner {
  int grid_row, grid_col;
  cv::Point2d position_px;
};

std::vector<ReferenceCorner> ReadReferenceCorners(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::string line;
  std::getline(in, line);  // header
  std::vector<ReferenceCorner> corners;
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string image, row, col, x, y;
    std::getline(fields, image, ',');
    std::getline(fields, row, ',');
    std::getline(fields, col, ',');
    std::getline(fields, x, ',');
    std::getline(fields, y, ',');
    corners.push_back(
        {std::stoi(row), std::stoi(col), {std::stod(x), std::stod(y)}});
  }
  return corners;
}

TEST(CaltagDetector, RealPhotographAllCornersWithReferenceIds) {
  // The photograph lives beside the repository (../shared/data, or
  // -DOMMA_SHARED_DATA_DIR=...); a checkout without it cannot run this.
  if (!std::filesystem::exists(SharedData("test1.png"))) {
    GTEST_SKIP() << SharedData("test1.png") << " not found";
  }
  const cv::Mat image = cv::imread(SharedData("test1.png"), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  const Board board(8, 4, kPaperPitchMm);
  const CaltagDetection detection = DetectCaltag(image, board);
  const std::vector<ReferenceCorner> reference =
      ReadReferenceCorners(SharedData("test1_reference_corners.csv"));
  ASSERT_EQ(reference.size(), 45u);
  std::map<std::pair<int, int>, cv::Point2d> found;
  for (const CaltagCorner& c : detection.corners) {
    found[{c.grid_row, c.grid_col}] = c.position_px;
  }
  EXPECT_EQ(detection.corners.size(), 45u);
  double sum_squared = 0.0;
  for (const ReferenceCorner& r : reference) {
    const auto it = found.find({r.grid_row, r.grid_col});
    ASSERT_NE(it, found.end()) << r.grid_row << "," << r.grid_col;
    sum_squared += std::pow(cv::norm(it->second - r.position_px), 2);
  }
  const double rms = std::sqrt(sum_squared / reference.size());
  EXPECT_LE(rms, kMaxRmsVsReferencePx);
  EXPECT_EQ(detection.stats.markers_decoded, 32);
  std::printf("real photograph: RMS %.4f px vs the reference\n", rms);
}

// A paper-default sub-image of the A0 board: markers of 50.8 mm at about
// 2.1 - 2.5 m through f = 1550 px, cut by the 190 px disc.
struct SyntheticCase {
  std::string name;
  BoardView view;
};

RenderSettings SubImageSettings(uint32_t seed) {
  RenderSettings settings;
  settings.disc_radius_px = kSubImageRadiusPx;
  settings.seed = seed;
  return settings;
}

// The corners a detector must find: inside the disc by kDiscMarginPx with
// a whole marker (all four corners inside the disc) beside them.
std::vector<int> ExpectedCorners(const Board& board,
                                 const RenderedBoard& rendered) {
  std::vector<bool> beside_whole_marker(board.CornerCount(), false);
  for (int row = 0; row < board.rows(); ++row) {
    for (int col = 0; col < board.cols(); ++col) {
      const std::array<int, 4> ids = board.MarkerCorners(row, col);
      bool whole = true;
      for (int id : ids) {
        whole &= rendered.Inside(rendered.Project(board.CornerPoint(id)), 1.0);
      }
      if (!whole) continue;
      for (int id : ids) beside_whole_marker[id] = true;
    }
  }
  std::vector<int> expected;
  for (int id = 0; id < board.CornerCount(); ++id) {
    if (beside_whole_marker[id] &&
        rendered.Inside(rendered.Project(board.CornerPoint(id)),
                        kDiscMarginPx)) {
      expected.push_back(id);
    }
  }
  return expected;
}

struct TruthComparison {
  double rms_px = 0.0;
  double max_px = 0.0;
  int wrong_ids = 0;
  int expected = 0;
  int expected_found = 0;
};

TruthComparison CompareWithTruth(const Board& board,
                                 const RenderedBoard& rendered,
                                 const CaltagDetection& detection) {
  TruthComparison result;
  std::vector<bool> found(board.CornerCount(), false);
  double sum_squared = 0.0;
  for (const CaltagCorner& c : detection.corners) {
    const int id = board.CornerId(c.grid_row, c.grid_col);
    const double error =
        cv::norm(c.position_px - rendered.Project(board.CornerPoint(id)));
    if (error > kMaxIdErrorPx) {
      ++result.wrong_ids;
      continue;
    }
    found[id] = true;
    sum_squared += error * error;
    result.max_px = std::max(result.max_px, error);
  }
  const int good =
      static_cast<int>(detection.corners.size()) - result.wrong_ids;
  result.rms_px = good > 0 ? std::sqrt(sum_squared / good) : 0.0;
  for (int id : ExpectedCorners(board, rendered)) {
    ++result.expected;
    result.expected_found += found[id];
  }
  return result;
}

class CaltagDetectorSynthetic : public ::testing::TestWithParam<SyntheticCase> {
};

TEST_P(CaltagDetectorSynthetic, RightIdsMostCornersSubPixel) {
  const Board board = Board::PaperA0();
  const SyntheticCase& c = GetParam();
  const RenderedBoard rendered =
      RenderBoard(board, c.view, SubImageSettings(7));
  const CaltagDetection detection =
      DetectCaltag(rendered.image, board, {}, rendered.mask);
  const TruthComparison truth = CompareWithTruth(board, rendered, detection);
  const CaltagDetectionStats& s = detection.stats;
  std::printf(
      "%s: %d quads, %d markers (%d rejected), corners %zu of %d expected "
      "found %d, from markers %d, predicted %d, refined %d; RMS %.4f max "
      "%.4f px\n",
      c.name.c_str(), s.quad_candidates, s.markers_decoded, s.MarkersRejected(),
      detection.corners.size(), truth.expected, truth.expected_found,
      s.corners_from_markers, s.corners_predicted, s.corners_refined,
      truth.rms_px, truth.max_px);
  for (int i = 0; i < kMarkerRejectionCount; ++i) {
    if (s.markers_rejected[i] == 0) continue;
    std::printf("  rejected %s: %d\n",
                MarkerRejectionName(static_cast<MarkerRejection>(i)).c_str(),
                s.markers_rejected[i]);
  }
  EXPECT_EQ(truth.wrong_ids, 0);
  ASSERT_GT(truth.expected, 20);
  EXPECT_GE(truth.expected_found, kMinRecall * truth.expected);
  EXPECT_LE(truth.rms_px, kMaxRmsVsTruthPx);
}

// The board's centre is at (558.8, 381) mm.
const SyntheticCase kSyntheticCases[] = {
    {"Frontal", {2300, 0, 0, 0, {558.8, 381.0}}},
    {"Tilted35", {2100, 35, 20, 10, {500.0, 350.0}}},
    {"Tilted30Rotated", {2500, 30, 110, 63, {620.0, 400.0}}},
    {"Tilted35Far", {2500, 35, 75, -40, {300.0, 500.0}}},
    {"UpsideDown", {2300, 15, 45, 180, {558.8, 381.0}}},
    {"BoardCornerInDisc", {2200, 25, 60, 20, {60.0, 40.0}}},
    {"BoardEdgeAcrossDisc", {2400, 20, 0, -15, {700.0, 740.0}}},
};

INSTANTIATE_TEST_SUITE_P(
    Poses, CaltagDetectorSynthetic, ::testing::ValuesIn(kSyntheticCases),
    [](const ::testing::TestParamInfo<SyntheticCase>& info) {
      return info.param.name;
    });

// Seeded random views over the whole paper-default range: 2.1 - 2.5 m,
// tilts up to 35 degrees about any axis, any roll, the viewing axis
// anywhere on the board or up to 150 mm beyond its edges.
TEST(CaltagDetector, RandomViewsRightIdsMostCornersSubPixel) {
  constexpr int kViews = 16;
  const Board board = Board::PaperA0();
  std::mt19937 random(2024);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  TruthComparison total;
  double sum_squared = 0.0;
  int matched = 0;
  for (int i = 0; i < kViews; ++i) {
    BoardView view;
    view.distance_mm = 2100.0 + 400.0 * uniform(random);
    view.tilt_deg = 35.0 * uniform(random);
    view.tilt_axis_deg = 360.0 * uniform(random);
    view.roll_deg = 360.0 * uniform(random);
    view.centre_mm = {-150.0 + (board.width_mm() + 300.0) * uniform(random),
                      -150.0 + (board.height_mm() + 300.0) * uniform(random)};
    const RenderedBoard rendered =
        RenderBoard(board, view, SubImageSettings(100 + i));
    const CaltagDetection detection =
        DetectCaltag(rendered.image, board, {}, rendered.mask);
    const TruthComparison truth = CompareWithTruth(board, rendered, detection);
    EXPECT_EQ(truth.wrong_ids, 0) << "view " << i;
    total.expected += truth.expected;
    total.expected_found += truth.expected_found;
    const int good = static_cast<int>(detection.corners.size());
    sum_squared += truth.rms_px * truth.rms_px * good;
    matched += good;
    total.max_px = std::max(total.max_px, truth.max_px);
  }
  const double rms = std::sqrt(sum_squared / matched);
  std::printf(
      "%d random views: %d of %d expected corners, RMS %.4f max %.4f px\n",
      kViews, total.expected_found, total.expected, rms, total.max_px);
  ASSERT_GT(total.expected, 20 * kViews);
  EXPECT_GE(total.expected_found, kMinRecall * total.expected);
  EXPECT_LE(rms, kMaxRmsVsTruthPx);
}

TEST(CaltagDetector, UpsideDownBoardKeepsItsIds) {
  const Board board = Board::PaperA0();
  BoardView view{2300, 0, 0, 180, {558.8, 381.0}};
  const RenderedBoard rendered = RenderBoard(board, view, SubImageSettings(3));
  const CaltagDetection detection =
      DetectCaltag(rendered.image, board, {}, rendered.mask);
  const TruthComparison truth = CompareWithTruth(board, rendered, detection);
  EXPECT_EQ(truth.wrong_ids, 0);
  EXPECT_GE(truth.expected_found, kMinRecall * truth.expected);
  // Upside down, the board's bottom-left corner (0, 0) appears to the
  // upper right of corner (1, 1).
  std::map<std::pair<int, int>, cv::Point2d> found;
  for (const CaltagCorner& c : detection.corners) {
    found[{c.grid_row, c.grid_col}] = c.position_px;
  }
  const auto lower = found.find({7, 11});
  const auto upper = found.find({8, 12});
  ASSERT_NE(lower, found.end());
  ASSERT_NE(upper, found.end());
  EXPECT_LT(upper->second.x, lower->second.x);
  EXPECT_GT(upper->second.y, lower->second.y);
}

TEST(CaltagDetector, NoCornersWithoutABoard) {
  const Board board = Board::PaperA0();
  const cv::Mat grey(380, 380, CV_8UC1, cv::Scalar(128));
  const cv::Mat black(380, 380, CV_8UC1, cv::Scalar(0));
  cv::Mat noise(380, 380, CV_8UC1);
  cv::RNG random(5);
  random.fill(noise, cv::RNG::UNIFORM, 0, 256);
  for (const cv::Mat& image : {grey, black, noise}) {
    const CaltagDetection detection = DetectCaltag(image, board);
    EXPECT_TRUE(detection.corners.empty());
    EXPECT_TRUE(detection.markers.empty());
  }
}

TEST(CaltagDetector, NoCornersOnABoardWithOtherCodes) {
  // The same layout carrying the next 330 codes of the table.
  const Board other(15, 22, kPaperPitchMm, 330);
  const RenderedBoard rendered = RenderBoard(
      other, {2300, 20, 30, 10, {558.8, 381.0}}, SubImageSettings(9));
  const CaltagDetection detection =
      DetectCaltag(rendered.image, Board::PaperA0(), {}, rendered.mask);
  EXPECT_TRUE(detection.corners.empty());
  EXPECT_GT(detection.stats.MarkersRejected(MarkerRejection::kNotOnBoard), 50);
}

TEST(CaltagDetector, SixteenBitAndColourImagesGiveTheSameCorners) {
  const Board board = Board::PaperA0();
  const BoardView view{2300, 25, 40, 15, {400.0, 300.0}};
  RenderSettings settings = SubImageSettings(11);
  const RenderedBoard grey8 = RenderBoard(board, view, settings);
  settings.sixteen_bit = true;
  const RenderedBoard grey16 = RenderBoard(board, view, settings);
  cv::Mat colour;
  cv::cvtColor(grey8.image, colour, cv::COLOR_GRAY2BGR);
  const CaltagDetection from8 =
      DetectCaltag(grey8.image, board, {}, grey8.mask);
  const CaltagDetection from16 =
      DetectCaltag(grey16.image, board, {}, grey16.mask);
  const CaltagDetection from_colour =
      DetectCaltag(colour, board, {}, grey8.mask);
  ASSERT_GT(from8.corners.size(), 50u);
  // 16-bit keeps the quantisation noise of 8 bits out: the corners agree
  // to within the refinement's noise.
  constexpr double kMaxDifferencePx = 0.05;
  ASSERT_EQ(from16.corners.size(), from8.corners.size());
  ASSERT_EQ(from_colour.corners.size(), from8.corners.size());
  for (size_t i = 0; i < from8.corners.size(); ++i) {
    EXPECT_EQ(from16.corners[i].grid_row, from8.corners[i].grid_row);
    EXPECT_EQ(from16.corners[i].grid_col, from8.corners[i].grid_col);
    EXPECT_LE(
        cv::norm(from16.corners[i].position_px - from8.corners[i].position_px),
        kMaxDifferencePx);
    EXPECT_EQ(from_colour.corners[i].position_px, from8.corners[i].position_px);
  }
  const TruthComparison truth = CompareWithTruth(board, grey16, from16);
  EXPECT_EQ(truth.wrong_ids, 0);
  EXPECT_LE(truth.rms_px, kMaxRmsVsTruthPx);
}

TEST(CaltagDetector, StatisticsAccountForEveryQuad) {
  const Board board = Board::PaperA0();
  const RenderedBoard rendered = RenderBoard(
      board, {2200, 30, 150, 40, {500.0, 420.0}}, SubImageSettings(13));
  const CaltagDetection detection =
      DetectCaltag(rendered.image, board, {}, rendered.mask);
  const CaltagDetectionStats& s = detection.stats;
  EXPECT_EQ(s.quad_candidates, s.markers_decoded + s.MarkersRejected());
  EXPECT_EQ(s.markers_decoded, static_cast<int>(detection.markers.size()));
  EXPECT_EQ(s.corners_validated, static_cast<int>(detection.corners.size()));
  EXPECT_LE(s.corners_validated + s.corners_off_grid, s.corners_refined);
  EXPECT_LE(s.corners_refined, s.corners_from_markers + s.corners_predicted);
  // Markers cut by the disc edge are rejected as outside the mask.
  EXPECT_GT(s.MarkersRejected(MarkerRejection::kOutsideImage), 0);
  for (size_t i = 1; i < detection.corners.size(); ++i) {
    EXPECT_LT(board.CornerId(detection.corners[i - 1].grid_row,
                             detection.corners[i - 1].grid_col),
              board.CornerId(detection.corners[i].grid_row,
                             detection.corners[i].grid_col));
  }
}

TEST(CaltagDetector, BadArgumentsThrow) {
  const Board board = Board::PaperA0();
  const cv::Mat image(100, 100, CV_8UC1, cv::Scalar(128));
  EXPECT_THROW(DetectCaltag(cv::Mat(), board), std::invalid_argument);
  EXPECT_THROW(DetectCaltag(cv::Mat(10, 10, CV_64FC1), board),
               std::invalid_argument);
  EXPECT_THROW(DetectCaltag(image, board, {}, cv::Mat(50, 50, CV_8UC1)),
               std::invalid_argument);
  EXPECT_THROW(DetectCaltag(image, board, {}, cv::Mat(100, 100, CV_32FC1)),
               std::invalid_argument);
  CaltagDetectorOptions options;
  options.threshold_window_px = 40;  // even
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = {};
  options.validation_radius = 0.3;  // beyond the plain border cells
  EXPECT_THROW(DetectCaltag(image, board, options), std::invalid_argument);
  EXPECT_NO_THROW(CaltagDetectorOptions().Check());
}

}  // namespace
}  // namespace omma
