// Which board corners an eye truly sees in one exposure: the single
// definition shared by the exposure planner and the corner simulator.
#ifndef OMMA_DATASETS_SYNTHETIC_VISIBILITY_H_
#define OMMA_DATASETS_SYNTHETIC_VISIBILITY_H_

#include <Eigen/Core>
#include <vector>

#include "model/board.h"
#include "model/camera_unit.h"
#include "model/pose.h"

namespace omma {

// The board of one exposure in the rig frame.
struct PlacedBoard {
  PlacedBoard(const Board& board, const BoardWarp& warp,
              const Pose& rig_from_board);
  const Board* board;
  Pose rig_from_board;
  std::vector<Eigen::Vector3d> corners_in_rig;  // warped, by corner id
  Eigen::Vector3d normal_in_rig;                // board +z, out of the print
  Eigen::Vector3d centre_in_rig;
};

struct EyeView {
  // Per corner id: visible, and where it projects (upright pixels, true
  // noise-free position; valid only where visible).
  std::vector<char> visible;
  std::vector<Eigen::Vector2d> pixel;
  int visible_count = 0;
  // Markers whose four corners are all visible.
  std::vector<char> whole_marker;
  int whole_marker_count = 0;
  // A corner a detector can find: a corner of at least one whole marker.
  bool Detectable(const Board& board, int corner_id) const;
};

// A corner is visible when it is in front of the eye, its projection lies
// inside the sub-image disc and is the image of its own ray (the model's
// unprojection returns it: a lens model whose image turns back beyond some
// field angle would otherwise show points far outside the field as
// ghosts), the printed face is towards the eye, and the angle between the
// board normal and the ray to the eye is at most max_obliquity_rad.
EyeView ViewFromEye(const Eye& eye, const PlacedBoard& placed,
                    double max_obliquity_rad);

// A cheap necessary condition for a view with many whole markers: the eye's
// optical axis meets the board plane in front of the eye, within the board
// rectangle grown by margin_mm.
bool AxisHitsBoard(const Eye& eye, const PlacedBoard& placed, double margin_mm);

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_VISIBILITY_H_
