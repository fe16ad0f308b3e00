#include "model/board.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "model/caltag_codes.h"
#include "model/file_io.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

constexpr double kPositionToleranceMm = 1e-12;

TEST(BoardTest, PaperA0Board) {
  const Board board = Board::PaperA0();
  EXPECT_EQ(board.rows(), 15);
  EXPECT_EQ(board.cols(), 22);
  EXPECT_EQ(board.pitch_mm(), 50.8);
  EXPECT_EQ(board.MarkerCount(), 330);
  EXPECT_EQ(board.CornerCount(), 16 * 23);
  // It fits on A0 (841 x 1189 mm).
  EXPECT_LE(board.height_mm(), 841.0);
  EXPECT_LE(board.width_mm(), 1189.0);
  // Bottom-left marker carries the first code, top-right the 330th.
  EXPECT_EQ(board.MarkerCode(0, 0), 197);
  EXPECT_EQ(board.MarkerCode(14, 21), 25047);
}

TEST(BoardTest, CornerIdsAndPositions) {
  const Board board(8, 4, 25.0);
  EXPECT_EQ(board.CornerCount(), 45);
  for (int row = 0; row <= 8; ++row) {
    for (int col = 0; col <= 4; ++col) {
      const int id = board.CornerId(row, col);
      EXPECT_EQ(id, row * 5 + col);
      EXPECT_EQ(board.CornerRow(id), row);
      EXPECT_EQ(board.CornerCol(id), col);
      const Eigen::Vector3d expected(col * 25.0, row * 25.0, 0.0);
      EXPECT_LT((board.CornerPoint(id) - expected).norm(), kPositionToleranceMm)
          << "corner (" << row << ", " << col << ")";
    }
  }
  // The top-right outer corner is (width, height).
  EXPECT_LT((board.CornerPoint(44) -
             Eigen::Vector3d(board.width_mm(), board.height_mm(), 0.0))
                .norm(),
            kPositionToleranceMm);
}

TEST(BoardTest, MarkerColoursAlternate) {
  const Board board(15, 22, 50.8);
  EXPECT_FALSE(board.MarkerIsBlack(0, 0));  // bottom-left is white
  EXPECT_TRUE(board.MarkerIsBlack(0, 1));
  EXPECT_TRUE(board.MarkerIsBlack(1, 0));
  for (int row = 0; row < board.rows(); ++row) {
    for (int col = 0; col < board.cols(); ++col) {
      EXPECT_EQ(board.MarkerIsBlack(row, col), (col + row) % 2 == 1);
      if (col + 1 < board.cols()) {
        EXPECT_NE(board.MarkerIsBlack(row, col),
                  board.MarkerIsBlack(row, col + 1));
      }
    }
  }
}

TEST(BoardTest, MarkersTakeConsecutiveCodesFromTheBottomRow) {
  const Board board(8, 4, 25.0);  // the real photograph's board
  const std::vector<uint16_t>& table = CaltagCodeTable();
  for (int row = 0; row < 8; ++row) {
    for (int col = 0; col < 4; ++col) {
      EXPECT_EQ(board.MarkerIndex(row, col), row * 4 + col);
      EXPECT_EQ(board.MarkerCode(row, col), table[row * 4 + col]);
    }
  }
  EXPECT_EQ(board.MarkerCode(7, 0), 2278);  // README: top row 2278 ... 2473
  EXPECT_EQ(board.MarkerCode(7, 3), 2473);
  const Board offset(2, 3, 10.0, 100);
  EXPECT_EQ(offset.MarkerCode(0, 0), table[100]);
  EXPECT_EQ(offset.MarkerCode(1, 2), table[105]);
}

TEST(BoardTest, MarkerCornersRunCounterClockwiseFromBottomLeft) {
  const Board board(5, 7, 20.0);
  for (int row = 0; row < 5; ++row) {
    for (int col = 0; col < 7; ++col) {
      const std::array<int, 4> corners = board.MarkerCorners(row, col);
      EXPECT_EQ(corners[0], board.CornerId(row, col));
      EXPECT_EQ(corners[1], board.CornerId(row, col + 1));
      EXPECT_EQ(corners[2], board.CornerId(row + 1, col + 1));
      EXPECT_EQ(corners[3], board.CornerId(row + 1, col));
      // Positive (counter-clockwise) area of one square pitch^2.
      double twice_area = 0.0;
      for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d a = board.CornerPoint(corners[i]);
        const Eigen::Vector3d b = board.CornerPoint(corners[(i + 1) % 4]);
        twice_area += a.x() * b.y() - b.x() * a.y();
      }
      EXPECT_NEAR(0.5 * twice_area, 400.0, 1e-9);
    }
  }
}

TEST(BoardTest, WarpIsAParabolicSagOnEachAxis) {
  const Board board(15, 22, 50.8);
  const double w = board.width_mm();
  const double h = board.height_mm();
  const double sag[2] = {1.5, -0.7};
  constexpr double kTolerance = 1e-12;
  // Centre: both sags add.
  EXPECT_NEAR(BoardWarpHeight(sag, w, h, 0.5 * w, 0.5 * h), 1.5 - 0.7,
              kTolerance);
  // The four corners do not move.
  for (double x : {0.0, w}) {
    for (double y : {0.0, h}) {
      EXPECT_NEAR(BoardWarpHeight(sag, w, h, x, y), 0.0, kTolerance);
    }
  }
  // Each sag vanishes on the two edges across its axis: sag_x on the left
  // and right edges, sag_y on the bottom and top edges.
  const double only_x[2] = {1.5, 0.0};
  const double only_y[2] = {0.0, -0.7};
  for (double t = 0.0; t <= 1.0; t += 0.125) {
    EXPECT_NEAR(BoardWarpHeight(only_x, w, h, 0.0, t * h), 0.0, kTolerance);
    EXPECT_NEAR(BoardWarpHeight(only_x, w, h, w, t * h), 0.0, kTolerance);
    EXPECT_NEAR(BoardWarpHeight(only_y, w, h, t * w, 0.0), 0.0, kTolerance);
    EXPECT_NEAR(BoardWarpHeight(only_y, w, h, t * w, h), 0.0, kTolerance);
    // A parabola in x: 4 t (1 - t) sag_x along any row.
    EXPECT_NEAR(BoardWarpHeight(only_x, w, h, t * w, 0.3 * h),
                4.0 * t * (1.0 - t) * 1.5, kTolerance);
  }
  // On the board's corner grid.
  const BoardWarp warp{1.5, -0.7};
  EXPECT_FALSE(warp.IsFlat());
  EXPECT_TRUE(BoardWarp{}.IsFlat());
  const int centre = board.CornerId(0, 11);  // middle of the bottom edge
  EXPECT_NEAR(board.WarpedCornerPoint(centre, warp).z(), 1.5, kTolerance);
  EXPECT_EQ(board.WarpedCornerPoint(centre, warp).x(),
            board.CornerPoint(centre).x());
  EXPECT_EQ(board.WarpedCornerPoint(centre, BoardWarp{}).z(), 0.0);
}

TEST(BoardTest, JsonRoundTrip) {
  const ScopedTestDir dir;
  const std::string path = dir.File("board.json");
  const Board board(9, 13, 33.3333333333333, 17);
  WriteBoard(path, board);
  const Board back = ReadBoard(path);
  EXPECT_EQ(back.rows(), 9);
  EXPECT_EQ(back.cols(), 13);
  EXPECT_EQ(back.pitch_mm(), board.pitch_mm());
  EXPECT_EQ(back.first_code(), 17);

  const BoardWarp warp{0.123456789012345, -2.5e-3};
  const nlohmann::json json =
      nlohmann::json::parse(BoardWarpToJson(warp).dump());
  const BoardWarp warp_back = BoardWarpFromJson(JsonNode::Root(json, "w.json"));
  EXPECT_EQ(warp_back.sag_x_mm, warp.sag_x_mm);
  EXPECT_EQ(warp_back.sag_y_mm, warp.sag_y_mm);
}

TEST(BoardTest, FirstCodeDefaultsToZeroInFiles) {
  nlohmann::json json = BoardToJson(Board(3, 3, 10.0, 5));
  json.erase("first_code");
  EXPECT_EQ(BoardFromJson(JsonNode::Root(json, "b.json")).first_code(), 0);
}

TEST(BoardTest, OversizeOrDegenerateBoardsThrow) {
  EXPECT_NO_THROW(Board(1, 692, 10.0));
  EXPECT_THROW(Board(1, 693, 10.0), std::invalid_argument);
  EXPECT_THROW(Board(1, 692, 10.0, 1), std::invalid_argument);
  EXPECT_THROW(Board(30, 30, 10.0), std::invalid_argument);
  EXPECT_THROW(Board(0, 5, 10.0), std::invalid_argument);
  EXPECT_THROW(Board(5, 0, 10.0), std::invalid_argument);
  EXPECT_THROW(Board(5, 5, 0.0), std::invalid_argument);
  EXPECT_THROW(Board(5, 5, 10.0, -1), std::invalid_argument);
}

TEST(BoardTest, BoardFileErrorsNameTheFileAndKey) {
  nlohmann::json oversize = BoardToJson(Board(3, 3, 10.0));
  oversize["rows"] = 30;
  oversize["cols"] = 30;
  nlohmann::json bad_pitch = BoardToJson(Board(3, 3, 10.0));
  bad_pitch["pitch_mm"] = -1.0;
  nlohmann::json bad_format = BoardToJson(Board(3, 3, 10.0));
  bad_format["format"] = "omma.camera_unit";
  nlohmann::json overflow = BoardToJson(Board(3, 3, 10.0));
  overflow["rows"] = 100;
  overflow["cols"] = 100;
  overflow["first_code"] = 2147483000;  // first_code + rows * cols > 2^31
  nlohmann::json layout = BoardToJson(Board(3, 3, 10.0));
  layout["layout"] = "caltag-2";
  nlohmann::json unknown = BoardToJson(Board(3, 3, 10.0));
  unknown["pitch"] = 10.0;
  const struct {
    const nlohmann::json* json;
    std::string expected;
  } cases[] = {
      {&oversize, "board.json: rows, cols, first_code: board: 30 x 30"},
      {&bad_pitch, "board.json: pitch_mm: expected a number in (0, 1000]"},
      {&bad_format, "board.json: format: expected \"omma.board\""},
      {&overflow, "from code 2147483000 need more than the 692"},
      {&layout, "board.json: layout: expected \"caltag-1\""},
      {&unknown, "board.json: pitch: unknown key"}};
  for (const auto& c : cases) {
    try {
      BoardFromJson(JsonNode::Root(*c.json, "board.json"));
      ADD_FAILURE() << "loaded " << c.json->dump();
    } catch (const FormatError& e) {
      EXPECT_TRUE(Contains(e.what(), c.expected)) << e.what();
    }
  }
}

// Samples the centre of code cell (cell_row from the top, cell_col from the
// left) of marker (row, col).
bool CodeCellIsWhite(const Board& board, int row, int col, int cell_row,
                     int cell_col) {
  const double cell = board.pitch_mm() / 8.0;
  const double x = col * board.pitch_mm() + (cell_col + 0.5) * cell;
  const double y = (row + 1) * board.pitch_mm() - (cell_row + 0.5) * cell;
  return board.IsWhiteAt(x, y);
}

TEST(BoardTest, PrintedCodeCellsReadBackAsTheMarkerCode) {
  const Board board(8, 4, 25.0);
  for (int row = 0; row < board.rows(); ++row) {
    for (int col = 0; col < board.cols(); ++col) {
      uint16_t read = 0;
      for (int cell_row = 2; cell_row <= 5; ++cell_row) {
        for (int cell_col = 2; cell_col <= 5; ++cell_col) {
          read = static_cast<uint16_t>(
              (read << 1) |
              (CodeCellIsWhite(board, row, col, cell_row, cell_col) ? 1 : 0));
        }
      }
      EXPECT_EQ(read, board.MarkerCode(row, col)) << row << "," << col;
      // The two-cell plain border has the square's colour.
      for (int k = 0; k < 8; ++k) {
        for (const auto& [cell_row, cell_col] :
             {std::pair{0, k}, std::pair{1, k}, std::pair{k, 0},
              std::pair{k, 7}, std::pair{6, k}, std::pair{7, k}}) {
          EXPECT_EQ(CodeCellIsWhite(board, row, col, cell_row, cell_col),
                    !board.MarkerIsBlack(row, col));
        }
      }
    }
  }
}

TEST(BoardTest, EveryGridCornerIsASaddleOfThePrintedPattern) {
  const Board board(8, 4, 25.0);
  const double d = 0.1 * board.pitch_mm();  // inside the plain border cells
  for (int id = 0; id < board.CornerCount(); ++id) {
    const Eigen::Vector3d c = board.CornerPoint(id);
    const bool upper_right = board.IsWhiteAt(c.x() + d, c.y() + d);
    const bool upper_left = board.IsWhiteAt(c.x() - d, c.y() + d);
    const bool lower_left = board.IsWhiteAt(c.x() - d, c.y() - d);
    const bool lower_right = board.IsWhiteAt(c.x() + d, c.y() - d);
    EXPECT_EQ(upper_right, lower_left) << "corner " << id;
    EXPECT_EQ(upper_left, lower_right) << "corner " << id;
    EXPECT_NE(upper_right, upper_left) << "corner " << id;
  }
}

TEST(BoardTest, BorderBlocksFollowTheRealPhotograph) {
  // ../shared/data/caltag-real/test1.png (8 x 4): black blocks at the
  // top-left and bottom-right corners, none at the bottom-left; white paper
  // beyond the half-pitch border.
  const Board board(8, 4, 25.0);
  const double h = 0.25 * board.pitch_mm();
  EXPECT_FALSE(board.IsWhiteAt(-h, board.height_mm() + h));
  EXPECT_FALSE(board.IsWhiteAt(board.width_mm() + h, -h));
  EXPECT_TRUE(board.IsWhiteAt(-h, -h));
  EXPECT_TRUE(board.IsWhiteAt(board.width_mm() + h, board.height_mm() + h));
  EXPECT_FALSE(board.IsWhiteAt(0.5 * board.pitch_mm(), -h));  // below white
  EXPECT_TRUE(board.IsWhiteAt(1.5 * board.pitch_mm(), -h));   // below black
  EXPECT_TRUE(board.IsWhiteAt(-board.BorderMm() - 1.0, 10.0));
  EXPECT_TRUE(board.IsWhiteAt(10.0, board.height_mm() + board.BorderMm()));
}

}  // namespace
}  // namespace omma
