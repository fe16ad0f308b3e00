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
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model/file_io.h"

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

// How measure/far_field.h matches a far-field photograph
// (MatchFarField's steps are described there).
struct FarFieldOptions {
  double grid_step_px = 16.0;
  int window_half = 10;  // h
  int search_px = 3;
  double min_zncc = 0.9;
  // a's windows flatter than this (DN of an 8-bit image; scaled for
  // 16-bit) have no texture to match.
  double min_texture_dn = 2.0;
  int max_iterations = 12;
  int threads = 1;     // how fast only; not in the record
  void Check() const;  // throws std::invalid_argument
};

// What a match found.
struct FarFieldStats {
  int grid_points = 0;      // a's pixels with a textured window
  int candidates = 0;       // (grid point, neighbour) inside b's disc
  int matched = 0;          // views kept
  int rejected_border = 0;  // best integer offset on the search's border
  int rejected_zncc = 0;    // refined ZNCC below min_zncc, or diverged
  int tracks = 0;
  double median_sigma_px = 0.0;
  double seconds = 0.0;
};

// Where a calibration's far-field tracks came from: the photograph, its
// flat field and the calibration that predicted the tracks (file names as
// given; "" for none), and the match's options and findings.
struct FarFieldSource {
  std::string image;
  std::string flat;
  std::string start;
  FarFieldOptions matching;
  FarFieldStats stats;
};

nlohmann::json FarFieldSourceToJson(const FarFieldSource& source);
// Every key required, none unknown (JsonNode::CheckNoUnknownKeys).
FarFieldSource FarFieldSourceFromJson(const JsonNode& node);

}  // namespace omma

#endif  // OMMA_MODEL_FAR_FIELD_H_
