#include "model/board.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "model/caltag_codes.h"

namespace omma {

Board::Board(int rows, int cols, double pitch_mm, int first_code)
    : rows_(rows), cols_(cols), pitch_mm_(pitch_mm), first_code_(first_code) {
  if (rows < 1 || cols < 1 || !(pitch_mm > 0 && pitch_mm <= kMaxPitchMm) ||
      first_code < 0) {
    throw std::invalid_argument(
        "board: rows and cols must be >= 1, pitch_mm in (0, " +
        FormatNumber(kMaxPitchMm) + "], first_code >= 0");
  }
  // In 64 bits: rows x cols of any two ints, plus first_code, fits.
  const long long available = static_cast<long long>(CaltagCodeTable().size());
  if (first_code + static_cast<long long>(rows) * cols > available) {
    throw std::invalid_argument("board: " + std::to_string(rows) + " x " +
                                std::to_string(cols) + " markers from code " +
                                std::to_string(first_code) +
                                " need more than "
                                "the " +
                                std::to_string(available) + " CALTag codes");
  }
}

Eigen::Vector3d Board::CornerPoint(int corner_id) const {
  return {CornerCol(corner_id) * pitch_mm_, CornerRow(corner_id) * pitch_mm_,
          0.0};
}

Eigen::Vector3d Board::WarpedCornerPoint(int corner_id,
                                         const BoardWarp& warp) const {
  Eigen::Vector3d p = CornerPoint(corner_id);
  const double sag[2] = {warp.sag_x_mm, warp.sag_y_mm};
  p.z() = BoardWarpHeight(sag, width_mm(), height_mm(), p.x(), p.y());
  return p;
}

uint16_t Board::MarkerCode(int row, int col) const {
  return CaltagCodeTable()[first_code_ + MarkerIndex(row, col)];
}

std::array<int, 4> Board::MarkerCorners(int row, int col) const {
  return {CornerId(row, col), CornerId(row, col + 1),
          CornerId(row + 1, col + 1), CornerId(row + 1, col)};
}

bool Board::IsWhiteAt(double x_mm, double y_mm) const {
  const double u = x_mm / pitch_mm_;  // in pitches from the left grid edge
  const double v = y_mm / pitch_mm_;  // from the bottom grid edge
  if (u < -0.5 || v < -0.5 || u >= cols_ + 0.5 || v >= rows_ + 0.5) {
    return true;
  }
  const int col = static_cast<int>(std::floor(u));
  const int row = static_cast<int>(std::floor(v));
  const bool square_black = ((row + col) % 2 + 2) % 2 == 1;
  if (row < 0 || col < 0 || row >= rows_ || col >= cols_) return !square_black;
  // Cell indices inside the marker: cell_col from the left, cell_row from
  // the top (the marker's upright reading order).
  const int cell_col = std::min(7, static_cast<int>((u - col) * 8.0));
  const int cell_row = std::min(7, static_cast<int>((row + 1 - v) * 8.0));
  const bool in_code =
      cell_col >= 2 && cell_col <= 5 && cell_row >= 2 && cell_row <= 5;
  if (!in_code) return !square_black;
  const int bit = 15 - ((cell_row - 2) * 4 + (cell_col - 2));
  return ((MarkerCode(row, col) >> bit) & 1) == 1;
}

nlohmann::json BoardToJson(const Board& board) {
  return {{"format", "omma.board"},
          {"version", 1},
          {"layout", kCaltagLayout},
          {"rows", board.rows()},
          {"cols", board.cols()},
          {"pitch_mm", board.pitch_mm()},
          {"first_code", board.first_code()}};
}

Board BoardFromJson(const JsonNode& node) {
  node.CheckFormat("omma.board", 1);
  if (node.Has("layout") && node.String("layout") != kCaltagLayout) {
    node["layout"].Fail(std::string("expected \"") + kCaltagLayout +
                        "\" (the only layout omma prints and detects), got \"" +
                        node.String("layout") + "\"");
  }
  const int rows = node.IntAtLeast("rows", 1);
  const int cols = node.IntAtLeast("cols", 1);
  const double pitch =
      node.Number("pitch_mm", NumberRange::AboveAtMost(0.0, kMaxPitchMm));
  const int first_code =
      node.Has("first_code") ? node.IntAtLeast("first_code", 0) : 0;
  node.CheckNoUnknownKeys();
  try {
    return Board(rows, cols, pitch, first_code);
  } catch (const std::invalid_argument& e) {
    throw FormatError(node.file() + ": rows, cols, first_code: " + e.what());
  }
}

void WriteBoard(const std::string& path, const Board& board) {
  WriteJsonFile(path, BoardToJson(board));
}

Board ReadBoard(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  return BoardFromJson(JsonNode::Root(json, path));
}

nlohmann::json BoardWarpToJson(const BoardWarp& warp) {
  return {{"model", "parabolic-sag"},
          {"sag_x_mm", warp.sag_x_mm},
          {"sag_y_mm", warp.sag_y_mm}};
}

BoardWarp BoardWarpFromJson(const JsonNode& node) {
  BoardWarp warp;
  const NumberRange sag = NumberRange::In(-kMaxPitchMm, kMaxPitchMm);
  warp.sag_x_mm = node.Number("sag_x_mm", sag);
  warp.sag_y_mm = node.Number("sag_y_mm", sag);
  return warp;
}

}  // namespace omma
