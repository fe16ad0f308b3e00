#include "model/board.h"

#include <stdexcept>

#include "model/caltag_codes.h"

namespace omma {

Board::Board(int rows, int cols, double pitch_mm, int first_code)
    : rows_(rows), cols_(cols), pitch_mm_(pitch_mm), first_code_(first_code) {
  if (rows < 1 || cols < 1 || !(pitch_mm > 0) || first_code < 0) {
    throw std::invalid_argument(
        "board: rows and cols must be >= 1, pitch_mm > 0, first_code >= 0");
  }
  const int available = static_cast<int>(CaltagCodeTable().size());
  if (first_code + rows * cols > available) {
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

nlohmann::json BoardToJson(const Board& board) {
  return {{"format", "omma.board"},
          {"version", 1},
          {"layout", "caltag-1"},
          {"rows", board.rows()},
          {"cols", board.cols()},
          {"pitch_mm", board.pitch_mm()},
          {"first_code", board.first_code()}};
}

Board BoardFromJson(const JsonNode& node) {
  node.CheckFormat("omma.board", 1);
  const int rows = node.IntAtLeast("rows", 1);
  const int cols = node.IntAtLeast("cols", 1);
  const double pitch = node.NumberAbove("pitch_mm", 0.0);
  const int first_code =
      node.Has("first_code") ? node.IntAtLeast("first_code", 0) : 0;
  try {
    return Board(rows, cols, pitch, first_code);
  } catch (const std::invalid_argument& e) {
    node.Fail(e.what());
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
  warp.sag_x_mm = node.Number("sag_x_mm");
  warp.sag_y_mm = node.Number("sag_y_mm");
  return warp;
}

}  // namespace omma
