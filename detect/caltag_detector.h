// The CALTag corner detector (layout 1, docs/caltag.md) for one image.
//
// Steps (after the original authors' outline; docs/detection.md has the
// details and the measured accuracy and speed):
//  1. grey levels scaled to [0, 1] between robust black and white levels of
//     the valid pixels; dark / bright pixels by an adaptive threshold (the
//     mean of the valid pixels in a square window);
//  2. quad candidates: outer contours of dark and of bright regions (eroded
//     by one pixel so that squares touching at a corner separate) that hold
//     a hole (a marker's code), approximated by 4-gons whose sides are
//     refitted as lines;
//  3. the 4 x 4 code cells sampled through each quad's homography; a marker
//     is accepted when exactly one of its four rotations is a valid
//     codeword (CRC) on this board and the board colour of that marker
//     matches the quad's;
//  4. markers whose corners disagree with a RANSAC homography from the grid
//     to the image fitted to all decoded markers' corners are dropped;
//  5. every grid corner of a decoded marker is refined to sub-pixel
//     (cv::cornerSubPix, a window inside the corner's plain-border X);
//     missing corners near refined ones (outer border corners, corners
//     beside unreadable or cut markers) are predicted by a homography
//     fitted to the refined corners around them and refined the same way,
//     round after round;
//  6. each refined corner is validated: on an ellipse around it (a circle
//     on the board) the four quadrants must show the board's colours at
//     that corner with enough contrast and exactly four black/white
//     transitions; at the end, a corner must also lie near the homography
//     fitted to its neighbours. A corner that fails any test is left out.
//
// Pixels follow OpenCV's convention (centre of the first pixel = (0, 0));
// grid corners are (grid_row, grid_col) as in model/board.h, grid_row
// counted up from the board's bottom edge, the outer border included.
#ifndef OMMA_DETECT_CALTAG_DETECTOR_H_
#define OMMA_DETECT_CALTAG_DETECTOR_H_

#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "model/board.h"

namespace omma {

struct CaltagDetectorOptions {
  // Adaptive threshold window, px (odd, >= 3); 0 picks
  // max(31, min(width, height) / 5) rounded to odd. It should span about
  // two markers or more.
  int threshold_window_px = 0;
  // A pixel is dark (bright) when below (above) its window's mean by more
  // than this fraction of the black-to-white range.
  double threshold_offset = 0.03;
  // Quads with a side shorter than this are not markers, px; nor are
  // quads with a side longer than this fraction of the image's smaller
  // dimension.
  double min_marker_side_px = 10.0;
  double max_marker_side_fraction = 0.5;
  // The code cells must differ from the square's own colour by this
  // fraction of the black-to-white range at least (the code's contrast).
  double min_marker_contrast = 0.25;
  // Every code cell must lie this fraction of the code's contrast away from
  // the bit threshold (midway between the two colours); else the marker's
  // bits are unclear and it is rejected.
  double min_bit_margin = 0.1;
  // A decoded marker is kept when each of its corners lies within this
  // fraction of its side of the grid-to-image homography fitted (RANSAC)
  // to all decoded markers. A wrong id or orientation is a full side off.
  double marker_consistency_tolerance = 0.25;
  // Fewer consistent markers than this and nothing is reported.
  int min_markers = 2;
  // Refinement half-window as a fraction of the distance from the corner
  // to the nearest code cell (a quarter pitch along the square's diagonal
  // on the board, projected); the window stays inside the X of plain
  // border cells.
  double refinement_window_fraction = 0.55;
  // Bounds of the half-window, px; near the mask it shrinks down to the
  // lower bound, below which the corner is left out.
  int min_refinement_window_px = 3;
  int max_refinement_window_px = 20;
  // Gaussian sigma of the image the refinement sees, px: a sharp image's
  // gradients are sampled too coarsely and pull the corners towards pixel
  // centres (pixel locking).
  double refinement_smoothing_px = 1.0;
  // A refined corner may move this fraction of the local pitch from its
  // estimate at most.
  double max_refinement_shift = 0.12;
  // Missing corners are predicted from refined corners at most this many
  // grid steps away (Chebyshev distance), with at least
  // min_prediction_support of them spanning two rows and two columns.
  int prediction_radius = 2;
  int min_prediction_support = 5;
  // Validation ellipse radius on the board, as a fraction of the pitch
  // (inside the plain-border X, whose cells reach a quarter pitch).
  double validation_radius = 0.14;
  // On the validation ellipse, the mean of the arcs that must be white
  // and the mean of those that must be black (the board's colours around
  // the corner) differ by this fraction of the black-to-white range at
  // least.
  double min_corner_contrast = 0.25;
  // A validated corner is dropped when it lies farther than this fraction
  // of the pitch from the homography fitted to the refined corners around
  // it (prediction_radius, min_prediction_support).
  double max_neighbour_residual = 0.04;
  // Refinement windows and validation ellipses keep this distance from the
  // image border and from invalid (masked) pixels, px.
  double mask_margin_px = 1.0;

  // Throws std::invalid_argument naming the option.
  void Check() const;
};

// Why a quad candidate was not accepted as a marker.
enum class MarkerRejection {
  kOutsideImage,    // a corner too near the border or the mask
  kLowContrast,     // the code cells hardly differ from the square
  kUnclearBits,     // a code cell lies too near the bit threshold
  kNoValidCode,     // no rotation passes the CRC
  kSeveralOnBoard,  // more than one rotation is on the board
  kNotOnBoard,      // a valid code that this board does not carry
  kWrongColour,     // the board's marker has the other colour
  kDuplicate,       // another quad decoded to the same marker
  kInconsistent,    // disagrees with the other markers' homography
  kTooFewMarkers,   // fewer than min_markers consistent markers
};
constexpr int kMarkerRejectionCount = 10;
std::string MarkerRejectionName(MarkerRejection reason);

struct CaltagDetectionStats {
  int quad_candidates = 0;  // 4-gons with a hole, both colours
  int markers_decoded = 0;  // accepted markers
  // Rejected quad candidates and decoded markers, indexed by
  // MarkerRejection.
  std::array<int, kMarkerRejectionCount> markers_rejected{};
  int corners_from_markers = 0;  // corners estimated from decoded markers
  int corners_predicted = 0;     // missing corners predicted (in the image)
  int corners_refined = 0;       // refinement stayed near the estimate
  int corners_off_grid = 0;      // validated, but off their neighbours' grid
  int corners_validated = 0;     // passed validation and the grid: the output

  int MarkersRejected() const;
  int MarkersRejected(MarkerRejection reason) const {
    return markers_rejected[static_cast<int>(reason)];
  }
};

struct CaltagCorner {
  int grid_row = 0;  // 0 .. board rows, from the bottom edge
  int grid_col = 0;  // 0 .. board cols, from the left edge
  cv::Point2d position_px;
  bool predicted = false;  // not a corner of a decoded marker
};

struct CaltagMarker {
  int row = 0;  // marker (row, col) of the board
  int col = 0;
  // Quad corners before refinement, in Board::MarkerCorners order:
  // bottom-left, bottom-right, top-right, top-left (of the board).
  std::array<cv::Point2d, 4> corners_px;
};

struct CaltagDetection {
  std::vector<CaltagCorner> corners;  // sorted by corner id
  std::vector<CaltagMarker> markers;  // accepted markers, by marker index
  CaltagDetectionStats stats;
};

// Detects the grid corners of `board` in `image` (one channel 8 or 16 bit
// unsigned or 32-bit float, or 3 / 4 channel BGR(A) 8 or 16 bit). `mask`,
// when not empty, is CV_8UC1 of the image's size, non-zero where pixels are
// valid (e.g. a sub-image's disc); corners are reported only where their
// refinement window and validation ellipse lie on valid pixels. The board's
// pitch is not used. Throws std::invalid_argument for an empty image, an
// unsupported type or a mask that does not fit. Thread-safe; each thread
// keeps its scratch images (about 32 bytes per pixel) for the next call,
// except after images of more than 4 Mpx.
CaltagDetection DetectCaltag(const cv::Mat& image, const Board& board,
                             const CaltagDetectorOptions& options = {},
                             const cv::Mat& mask = cv::Mat());

}  // namespace omma

#endif  // OMMA_DETECT_CALTAG_DETECTOR_H_
