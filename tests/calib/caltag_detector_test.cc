#include "calib/caltag_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>
#include <string>

#include "model/caltag_codes.h"
#include "tests/calib/caltag_render.h"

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

}  // namespace
}  // namespace omma
