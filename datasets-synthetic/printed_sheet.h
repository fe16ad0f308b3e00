// The printed CALTag sheet: what `omma board` prints and what the raw-image
// renderer photographs, so that both show the same paper.
//
// Board frame coordinates (model/board.h), millimetres. The sheet holds
//  - the board pattern, Board::IsWhiteAt, out to its half-pitch border;
//  - white paper `margin_mm` wide around the border;
//  - an orientation mark in that margin: a black dot of radius margin / 4
//    centred in the margin's bottom-left corner square, at
//    (-border - margin / 2, -border - margin / 2), as on the CALTag
//    authors' sheets (shared/data/caltag-real/test1.png), so that a printed
//    sheet shows which corner is the board origin. No dot without a margin.
// Beyond the sheet there is no paper (Shade::kOffSheet).
#ifndef OMMA_DATASETS_SYNTHETIC_PRINTED_SHEET_H_
#define OMMA_DATASETS_SYNTHETIC_PRINTED_SHEET_H_

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "model/board.h"

namespace omma {

enum class Shade { kWhite, kBlack, kOffSheet };

class PrintedSheet {
 public:
  // 10 mm: the paper's A0 board (1168.4 x 812.8 mm with its border) then
  // fits an A0 sheet (1189 x 841 mm).
  static constexpr double kDefaultMarginMm = 10.0;
  // The pattern is made of square cells, 8 per marker side (CALTag layout
  // 1); the half-pitch border is 4 of them wide.
  static constexpr int kCellsPerMarker = 8;
  static constexpr int kBorderCells = kCellsPerMarker / 2;

  // Throws std::invalid_argument for a negative or non-finite margin.
  explicit PrintedSheet(const Board& board,
                        double margin_mm = kDefaultMarginMm);

  const Board& board() const { return board_; }
  double margin_mm() const { return margin_mm_; }
  // The sheet's extent: [min_x, max_x) x [min_y, max_y) in the board frame.
  double min_x_mm() const { return -board_.BorderMm() - margin_mm_; }
  double min_y_mm() const { return min_x_mm(); }
  double max_x_mm() const {
    return board_.width_mm() + board_.BorderMm() + margin_mm_;
  }
  double max_y_mm() const {
    return board_.height_mm() + board_.BorderMm() + margin_mm_;
  }
  double width_mm() const { return max_x_mm() - min_x_mm(); }
  double height_mm() const { return max_y_mm() - min_y_mm(); }

  bool HasMark() const { return margin_mm_ > 0.0; }
  Eigen::Vector2d MarkCentre() const;
  double MarkRadiusMm() const { return 0.25 * margin_mm_; }
  double CellMm() const { return board_.pitch_mm() / kCellsPerMarker; }

  Shade ShadeAt(double x_mm, double y_mm) const;

  // The shade of every point of the box [x0, x1] x [y0, y1] when it is
  // uniform; empty when the box may hold more than one shade (a cell edge,
  // the mark or the sheet's edge crosses it, or it spans many cells).
  // Conservative: an empty answer does not prove an edge.
  std::optional<Shade> UniformShadeIn(double x0, double y0, double x1,
                                      double y1) const;

 private:
  // The printed shade of cell (i, j), [i, i + 1) x [j, j + 1) cells from the
  // board origin: Board::IsWhiteAt at its centre, tabulated over the
  // printed area (grid and border); white paper beyond.
  bool CellIsWhite(int i, int j) const;

  Board board_;
  double margin_mm_;
  int first_cell_;              // the border's first cell index: -4
  int cells_x_, cells_y_;       // printed cells per row and column
  std::vector<uint8_t> white_;  // row-major from (first_cell_, first_cell_)
};

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_PRINTED_SHEET_H_
