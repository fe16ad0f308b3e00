#include "datasets-synthetic/visibility.h"

#include <cmath>

namespace omma {

PlacedBoard::PlacedBoard(const Board& board_in, const BoardWarp& warp,
                         const Pose& pose)
    : board(&board_in), rig_from_board(pose) {
  corners_in_rig.reserve(board_in.CornerCount());
  for (int id = 0; id < board_in.CornerCount(); ++id) {
    corners_in_rig.push_back(pose * board_in.WarpedCornerPoint(id, warp));
  }
  normal_in_rig = pose.rotation() * Eigen::Vector3d::UnitZ();
  centre_in_rig = pose * Eigen::Vector3d(0.5 * board_in.width_mm(),
                                         0.5 * board_in.height_mm(), 0.0);
}

bool EyeView::Detectable(const Board& board, int corner_id) const {
  const int row = board.CornerRow(corner_id);
  const int col = board.CornerCol(corner_id);
  for (int r = row - 1; r <= row; ++r) {
    for (int c = col - 1; c <= col; ++c) {
      if (r < 0 || c < 0 || r >= board.rows() || c >= board.cols()) continue;
      if (whole_marker[board.MarkerIndex(r, c)]) return true;
    }
  }
  return false;
}

namespace {

// A lens model whose image turns back beyond some field angle (a strong
// rational denominator 1 + k4 r^2 + ... through zero) gives a point far
// outside the field a pixel inside the disc, a ghost that no real lens
// shows there: a pixel is an image of the point only when the model's
// unprojection of it returns the point's own ray.
constexpr double kMaxRoundTripRad = 1e-6;

bool ImageOfItsRay(const EyeIntrinsics& intrinsics,
                   const Eigen::Vector3d& point_in_eye,
                   const Eigen::Vector2d& pixel) {
  const std::optional<Eigen::Vector3d> ray = intrinsics.Unproject(pixel);
  return ray && ray->normalized().dot(point_in_eye.normalized()) >=
                    std::cos(kMaxRoundTripRad);
}

}  // namespace

EyeView ViewFromEye(const Eye& eye, const PlacedBoard& placed,
                    double max_obliquity_rad) {
  const Board& board = *placed.board;
  const int corner_count = board.CornerCount();
  EyeView view;
  view.visible.assign(corner_count, 0);
  view.pixel.resize(corner_count);
  const Eigen::Vector3d eye_centre = eye.eye_from_rig.InverseTranslation();
  const double min_cos = std::cos(max_obliquity_rad);
  const Eigen::Vector2d disc_centre = eye.sub_image.UprightCentre();
  const double radius2 = eye.sub_image.radius_px * eye.sub_image.radius_px;
  for (int id = 0; id < corner_count; ++id) {
    const Eigen::Vector3d& x = placed.corners_in_rig[id];
    const Eigen::Vector3d to_eye = eye_centre - x;
    const double cos_view = to_eye.dot(placed.normal_in_rig) / to_eye.norm();
    if (cos_view < min_cos) continue;  // back face or too oblique
    const Eigen::Vector3d in_eye = eye.eye_from_rig * x;
    const std::optional<Eigen::Vector2d> pixel = eye.intrinsics.Project(in_eye);
    if (!pixel || (*pixel - disc_centre).squaredNorm() > radius2) continue;
    if (!ImageOfItsRay(eye.intrinsics, in_eye, *pixel)) continue;
    view.visible[id] = 1;
    view.pixel[id] = *pixel;
    ++view.visible_count;
  }
  view.whole_marker.assign(board.MarkerCount(), 0);
  for (int r = 0; r < board.rows(); ++r) {
    for (int c = 0; c < board.cols(); ++c) {
      bool whole = true;
      for (int corner : board.MarkerCorners(r, c))
        whole &= view.visible[corner];
      if (whole) {
        view.whole_marker[board.MarkerIndex(r, c)] = 1;
        ++view.whole_marker_count;
      }
    }
  }
  return view;
}

bool AxisHitsBoard(const Eye& eye, const PlacedBoard& placed,
                   double margin_mm) {
  const Pose rig_from_eye = eye.eye_from_rig.Inverse();
  const Eigen::Vector3d origin = rig_from_eye.translation();
  const Eigen::Vector3d axis =
      rig_from_eye.rotation() * Eigen::Vector3d::UnitZ();
  const double denominator = axis.dot(placed.normal_in_rig);
  if (std::abs(denominator) < 1e-9) return false;
  const double distance =
      (placed.centre_in_rig - origin).dot(placed.normal_in_rig) / denominator;
  if (distance <= 0) return false;
  const Eigen::Vector3d hit_in_board =
      placed.rig_from_board.Inverse() * (origin + distance * axis);
  const Board& board = *placed.board;
  return hit_in_board.x() >= -margin_mm &&
         hit_in_board.x() <= board.width_mm() + margin_mm &&
         hit_in_board.y() >= -margin_mm &&
         hit_in_board.y() <= board.height_mm() + margin_mm;
}

}  // namespace omma
