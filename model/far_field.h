// Far-field tracks: one direction at infinity seen by several eyes, from a
// photograph of a scene so far away that adjacent eyes see it without
// parallax (a skyline kilometres away, or a target through a collimator).
// Such a track ties the eyes' intrinsics and rotations together with no
// board pose and no translation: at infinity a point's pixel in eye e is
//   project_e(R_e d),   d the unit direction in the rig frame,
// R_e the rotation of eye_from_rig. The global solve estimates d beside the
// eyes (calib/global_ba.h); measure/far_field.h finds the tracks.
#ifndef OMMA_MODEL_FAR_FIELD_H_
#define OMMA_MODEL_FAR_FIELD_H_

#include <Eigen/Core>
#include <vector>

namespace omma {

struct FarFieldView {
  int eye = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // upright px
  double sigma_px = 0.0;  // per coordinate, of this view's pixel
};

// Two or more views of one direction, each eye at most once.
struct FarFieldTrack {
  std::vector<FarFieldView> views;
};

}  // namespace omma

#endif  // OMMA_MODEL_FAR_FIELD_H_
