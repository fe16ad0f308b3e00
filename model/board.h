// A CALTag calibration board (layout 1, docs/caltag.md) and the smooth
// non-flatness of a printed board.
//
// Board frame: origin at the bottom-left outer grid corner, x along the
// columns, y up along the rows, z = x cross y out of the printed face;
// millimetres. Grid corners (grid_row, grid_col), 0 <= grid_row <= rows,
// 0 <= grid_col <= cols, counted from the bottom-left; corner id =
// grid_row * (cols + 1) + grid_col. Marker (row, col) spans grid corners
// (row, col) .. (row + 1, col + 1); it is black when row + col is odd and
// carries code table entry first_code + row * cols + col.
#ifndef OMMA_MODEL_BOARD_H_
#define OMMA_MODEL_BOARD_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "model/file_io.h"

namespace omma {

// Parabolic sag of a printed board along each board axis: the sag along x
// is zero on the left and right edges, the sag along y on the bottom and
// top edges; both vanish at the corners and add up at the centre. The
// displacement along the board normal is
//   z(x, y) = sag_x (1 - u^2) + sag_y (1 - v^2),
//   u = 2 x / width - 1,  v = 2 y / height - 1.
// Templated so a bundle adjustment can estimate the two sags.
template <typename T>
T BoardWarpHeight(const T sag[2], double width_mm, double height_mm,
                  double x_mm, double y_mm) {
  const double u = 2.0 * x_mm / width_mm - 1.0;
  const double v = 2.0 * y_mm / height_mm - 1.0;
  return sag[0] * (1.0 - u * u) + sag[1] * (1.0 - v * v);
}

struct BoardWarp {
  double sag_x_mm = 0.0;
  double sag_y_mm = 0.0;
  bool IsFlat() const { return sag_x_mm == 0.0 && sag_y_mm == 0.0; }
};

// The one board layout (brief section 5): "layout" in board.json.
inline constexpr char kCaltagLayout[] = "caltag-1";
// The largest marker side omma accepts (mm): a metre, far beyond any print.
inline constexpr double kMaxPitchMm = 1000.0;

class Board {
 public:
  // Throws std::invalid_argument when the board needs more codes than the
  // table holds or a dimension is not positive.
  Board(int rows, int cols, double pitch_mm, int first_code = 0);
  // The paper's A0 board: 15 x 22 markers of 50.8 mm.
  static Board PaperA0() { return Board(15, 22, 50.8); }

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  double pitch_mm() const { return pitch_mm_; }
  int first_code() const { return first_code_; }
  double width_mm() const { return cols_ * pitch_mm_; }
  double height_mm() const { return rows_ * pitch_mm_; }

  int CornerCount() const { return (rows_ + 1) * (cols_ + 1); }
  int CornerId(int grid_row, int grid_col) const {
    return grid_row * (cols_ + 1) + grid_col;
  }
  int CornerRow(int corner_id) const { return corner_id / (cols_ + 1); }
  int CornerCol(int corner_id) const { return corner_id % (cols_ + 1); }
  // The flat position of a corner in the board frame (z = 0).
  Eigen::Vector3d CornerPoint(int corner_id) const;
  // The position with the printed board's warp applied.
  Eigen::Vector3d WarpedCornerPoint(int corner_id, const BoardWarp& warp) const;

  int MarkerCount() const { return rows_ * cols_; }
  int MarkerIndex(int row, int col) const { return row * cols_ + col; }
  bool MarkerIsBlack(int row, int col) const { return (row + col) % 2 == 1; }
  uint16_t MarkerCode(int row, int col) const;
  // Corner ids of marker (row, col): bottom-left, bottom-right, top-right,
  // top-left.
  std::array<int, 4> MarkerCorners(int row, int col) const;

  // The printed pattern (docs/caltag.md): true where the flat board point
  // (x, y) mm is white. Inside the grid, marker (row, col) is 8 x 8 cells of
  // pitch / 8: a two-cell plain border in the square's colour around the
  // 4 x 4 code cells (cells 2..5), a cell white when its bit is 1; reading
  // the upright marker row by row from the top, left to right, gives bit 15
  // first. Around the grid, a half-pitch border continues the checkerboard
  // (the strip beside a white square is black, beside a black square white;
  // the four corner blocks follow the same parity), so that every grid
  // corner, the outer ones included, is an X-shaped saddle. Beyond that
  // border the paper is white.
  bool IsWhiteAt(double x_mm, double y_mm) const;
  // Half a pitch: how far the printed border reaches beyond the grid.
  double BorderMm() const { return 0.5 * pitch_mm_; }

 private:
  int rows_;
  int cols_;
  double pitch_mm_;
  int first_code_;
};

nlohmann::json BoardToJson(const Board& board);
Board BoardFromJson(const JsonNode& node);
void WriteBoard(const std::string& path, const Board& board);
Board ReadBoard(const std::string& path);

nlohmann::json BoardWarpToJson(const BoardWarp& warp);
BoardWarp BoardWarpFromJson(const JsonNode& node);

}  // namespace omma

#endif  // OMMA_MODEL_BOARD_H_
