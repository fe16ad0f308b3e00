// Corner observations: one row per grid corner seen by one eye in one
// exposure, in the eye's upright sub-image pixels (OpenCV convention).
//
// File format (docs/formats.md): CSV, first line exactly
//   exposure,eye,grid_row,grid_col,x_px,y_px
// then one row per observation; exposure is 0-based, eye is the eye id,
// grid_row/grid_col count board grid corners from the bottom-left. Rows are
// written sorted by (exposure, eye, grid_row, grid_col) with 6 decimals.
#ifndef OMMA_MODEL_OBSERVATIONS_H_
#define OMMA_MODEL_OBSERVATIONS_H_

#include <Eigen/Core>
#include <string>
#include <vector>

namespace omma {

// |x_px|, |y_px| bound of every observation file: far beyond any sensor,
// near enough that no fit overflows (datasets check the sub-image window).
inline constexpr double kMaxPixelCoordinate = 1e6;

struct Observation {
  int exposure = 0;
  int eye = 0;
  int grid_row = 0;
  int grid_col = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

bool ObservationLess(const Observation& a, const Observation& b);

// Sorts a copy by ObservationLess before writing.
std::string ObservationsToCsv(const std::vector<Observation>& observations);
void WriteObservations(const std::string& path,
                       const std::vector<Observation>& observations);
// Throws FormatError naming the file, the line and the column on a bad row
// (a field that is not a non-negative integer or a number within
// +-kMaxPixelCoordinate, a missing or extra column) and on a repeated
// (exposure, eye, grid_row, grid_col).
std::vector<Observation> ReadObservations(const std::string& path);
std::vector<Observation> ParseObservations(const std::string& text,
                                           const std::string& source_name);

}  // namespace omma

#endif  // OMMA_MODEL_OBSERVATIONS_H_
