#include "datasets-synthetic/printed_sheet.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace omma {
namespace {

// UniformShadeIn checks the cells under a box one by one up to this many;
// a larger box is reported as possibly mixed.
constexpr int kMaxCellsChecked = 16;

}  // namespace

PrintedSheet::PrintedSheet(const Board& board, double margin_mm)
    : board_(board),
      margin_mm_(margin_mm),
      first_cell_(-kBorderCells),
      cells_x_(board.cols() * kCellsPerMarker + 2 * kBorderCells),
      cells_y_(board.rows() * kCellsPerMarker + 2 * kBorderCells) {
  if (!(margin_mm >= 0.0) || !std::isfinite(margin_mm)) {
    throw std::invalid_argument(
        "printed sheet: margin_mm: expected a finite number >= 0, got " +
        std::to_string(margin_mm));
  }
  const double cell = CellMm();
  white_.resize(static_cast<size_t>(cells_x_) * cells_y_);
  for (int j = 0; j < cells_y_; ++j) {
    for (int i = 0; i < cells_x_; ++i) {
      white_[static_cast<size_t>(j) * cells_x_ + i] = board.IsWhiteAt(
          (first_cell_ + i + 0.5) * cell, (first_cell_ + j + 0.5) * cell);
    }
  }
}

bool PrintedSheet::CellIsWhite(int i, int j) const {
  i -= first_cell_;
  j -= first_cell_;
  if (i < 0 || j < 0 || i >= cells_x_ || j >= cells_y_) return true;
  return white_[static_cast<size_t>(j) * cells_x_ + i] != 0;
}

Eigen::Vector2d PrintedSheet::MarkCentre() const {
  const double offset = -board_.BorderMm() - 0.5 * margin_mm_;
  return {offset, offset};
}

Shade PrintedSheet::ShadeAt(double x_mm, double y_mm) const {
  if (x_mm < min_x_mm() || y_mm < min_y_mm() || x_mm >= max_x_mm() ||
      y_mm >= max_y_mm()) {
    return Shade::kOffSheet;
  }
  if (HasMark()) {
    const Eigen::Vector2d from_mark =
        Eigen::Vector2d(x_mm, y_mm) - MarkCentre();
    if (from_mark.squaredNorm() <= MarkRadiusMm() * MarkRadiusMm()) {
      return Shade::kBlack;
    }
  }
  const double cell = CellMm();
  return CellIsWhite(static_cast<int>(std::floor(x_mm / cell)),
                     static_cast<int>(std::floor(y_mm / cell)))
             ? Shade::kWhite
             : Shade::kBlack;
}

std::optional<Shade> PrintedSheet::UniformShadeIn(double x0, double y0,
                                                  double x1, double y1) const {
  if (x1 < min_x_mm() || y1 < min_y_mm() || x0 >= max_x_mm() ||
      y0 >= max_y_mm()) {
    return Shade::kOffSheet;
  }
  if (x0 < min_x_mm() || y0 < min_y_mm() || x1 >= max_x_mm() ||
      y1 >= max_y_mm()) {
    return std::nullopt;  // the sheet's edge crosses the box
  }
  if (HasMark()) {
    const Eigen::Vector2d c = MarkCentre();
    const double r = MarkRadiusMm();
    if (x1 >= c.x() - r && x0 <= c.x() + r && y1 >= c.y() - r &&
        y0 <= c.y() + r) {
      return std::nullopt;
    }
  }
  // The pattern is constant on square cells of pitch / 8 anchored at the
  // board origin (markers, code cells and the border all align with them;
  // beyond the border the paper is white): the box is uniform when every
  // cell it touches has the same shade.
  const double cell = CellMm();
  const int i0 = static_cast<int>(std::floor(x0 / cell));
  const int i1 = static_cast<int>(std::floor(x1 / cell));
  const int j0 = static_cast<int>(std::floor(y0 / cell));
  const int j1 = static_cast<int>(std::floor(y1 / cell));
  if ((i1 - i0 + 1) * (j1 - j0 + 1) > kMaxCellsChecked) return std::nullopt;
  const bool white = CellIsWhite(i0, j0);
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      if (CellIsWhite(i, j) != white) return std::nullopt;
    }
  }
  return white ? Shade::kWhite : Shade::kBlack;
}

}  // namespace omma
