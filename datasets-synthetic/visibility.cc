#include "datasets-synthetic/visibility.h"

#include <algorithm>
#include <cmath>
#include <optional>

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
// unprojection of it returns the point's own ray. The unprojection (a
// Newton solve) is needed only beyond the disc's edge as the eye sees it:
// a point nearer the axis than the edge's smallest angle (sampled at
// kEdgeSamples azimuths, less kEdgeMargin for the angles between them) is
// on the model's own branch, as a ghost lies beyond the fold and so beyond
// the edge.
class ImageTest {
 public:
  explicit ImageTest(const Eye& eye) : eye_(eye) {}

  bool IsImage(const Eigen::Vector3d& point_in_eye,
               const Eigen::Vector2d& pixel) {
    const Eigen::Vector3d direction = point_in_eye.normalized();
    if (direction.z() > InsideCos()) return true;
    const std::optional<Eigen::Vector3d> ray = eye_.intrinsics.Unproject(pixel);
    return ray &&
           ray->normalized().dot(direction) >= std::cos(kMaxRoundTripRad);
  }

 private:
  static constexpr double kMaxRoundTripRad = 1e-6;
  static constexpr int kEdgeSamples = 6;
  static constexpr double kEdgeMargin = 0.98;

  // cos of kEdgeMargin times the edge's smallest angle from the axis; 1
  // (no point is inside) when an edge pixel has no unprojection.
  double InsideCos() {
    if (inside_cos_ <= 1.0) return inside_cos_;
    const Eigen::Vector2d centre = eye_.sub_image.UprightCentre();
    double largest_cos = -1.0;
    for (int k = 0; k < kEdgeSamples; ++k) {
      const double phi = 2.0 * M_PI * k / kEdgeSamples;
      const std::optional<Eigen::Vector3d> ray = eye_.intrinsics.Unproject(
          centre + eye_.sub_image.radius_px *
                       Eigen::Vector2d(std::cos(phi), std::sin(phi)));
      if (!ray) {
        inside_cos_ = 1.0;
        return inside_cos_;
      }
      largest_cos = std::max(largest_cos, ray->normalized().z());
    }
    inside_cos_ = std::cos(kEdgeMargin * std::acos(std::min(1.0, largest_cos)));
    return inside_cos_;
  }

  const Eye& eye_;
  double inside_cos_ = 2.0;  // not yet computed
};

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
  ImageTest image_test(eye);
  for (int id = 0; id < corner_count; ++id) {
    const Eigen::Vector3d& x = placed.corners_in_rig[id];
    const Eigen::Vector3d to_eye = eye_centre - x;
    const double cos_view = to_eye.dot(placed.normal_in_rig) / to_eye.norm();
    if (cos_view < min_cos) continue;  // back face or too oblique
    const Eigen::Vector3d in_eye = eye.eye_from_rig * x;
    const std::optional<Eigen::Vector2d> pixel = eye.intrinsics.Project(in_eye);
    if (!pixel || (*pixel - disc_centre).squaredNorm() > radius2) continue;
    if (!image_test.IsImage(in_eye, *pixel)) continue;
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
