// Observations regrouped as views: the corners one eye saw in one exposure,
// with the board points they belong to. Shared by every calibration method.
#ifndef OMMA_CALIB_VIEWS_H_
#define OMMA_CALIB_VIEWS_H_

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "model/board.h"
#include "model/eye_camera.h"
#include "model/observations.h"
#include "model/pose.h"

namespace omma {

struct View {
  int exposure = 0;
  int eye = 0;
  std::vector<int> corner_ids;          // ascending board corner ids
  std::vector<Eigen::Vector2d> pixels;  // upright pixels, same order
  int whole_markers = 0;  // markers with all four corners in this view

  // Index of corner_id in this view, or -1.
  int Find(int corner_id) const;
};

// The views of a dataset by eye. A view of two or more corners that all
// lie within half a pixel of their mean (a broken detection: distinct
// corners never image there) is left out.
class ViewIndex {
 public:
  ViewIndex(const Board& board, const std::vector<Observation>& observations,
            int eye_count);

  // All views of an eye, by exposure.
  const std::vector<View>& ViewsOfEye(int eye) const {
    return by_eye_.at(eye - 1);
  }
  // The view of (eye, exposure), or null.
  const View* Find(int eye, int exposure) const;
  const Board& board() const { return board_; }
  // How many views were left out as degenerate.
  int degenerate_views() const { return degenerate_views_; }

 private:
  Board board_;
  int degenerate_views_ = 0;
  std::vector<std::vector<View>> by_eye_;  // [eye - 1], sorted by exposure
};

// Sum of squared reprojection residual components of a view for an eye
// seeing the (flat) board at eye_from_board; corners behind the eye count
// as missing.
struct ReprojectionSum {
  double sum_squared = 0.0;
  int corners = 0;
  // Per-component RMS, see model/calibration.h.
  double Rms() const;
};
ReprojectionSum ReprojectView(const EyeIntrinsics& intrinsics,
                              const Pose& eye_from_board, const View& view,
                              const Board& board);

// What an eye's views hold in the exposures `posed` marks (posed[exposure]
// != 0; those with a board pose): their corners, and how many of the views
// have at least `min_view_corners` corners.
struct EyeSupport {
  int corners = 0;
  int views = 0;
};
EyeSupport SupportOfEye(const ViewIndex& index, int eye,
                        const std::vector<char>& posed, int min_view_corners);

// Corner ids seen in both views, ascending.
std::vector<int> CommonCorners(const View& a, const View& b);

// The groups of `eyes` that shared board views connect: two eyes are
// linked when both have a view of at least `min_view_corners` corners in
// one exposure (the board's pose in that exposure ties their poses
// together), and a group is closed under links. Each group ascending, the
// groups by their first eye; an eye with no such view is a group of its
// own.
std::vector<std::vector<int>> ConnectedEyeGroups(const ViewIndex& index,
                                                 const std::vector<int>& eyes,
                                                 int min_view_corners);

// Without a prior on the eye poses only shared board views place one eye
// against another: `eyes` must form one group (ConnectedEyeGroups), or
// every group but `gauge_eye`'s has a free pose. Empty when they do; else
// the groups, listed ("2 groups: eyes 1; eyes 2-19 (with the gauge's eye
// 19)").
std::string SeparateGroupsProblem(const ViewIndex& index,
                                  const std::vector<int>& eyes, int gauge_eye,
                                  int min_view_corners);

}  // namespace omma

#endif  // OMMA_CALIB_VIEWS_H_
