#include "plan/information.h"

#include <ceres/jet.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "calib/cost_functions.h"
#include "datasets-synthetic/visibility.h"
#include "model/eye_camera.h"
#include "model/lens_models.h"

namespace omma {
namespace {

// The tangent coordinates of one eye's corners in one exposure, in the
// order of the Jets: the eye's EyeParameterLayout (intrinsics, w, dc),
// then the board's b_w and b_t, then the two sags.
template <typename Model>
struct ViewTangent {
  static constexpr int kEye = Model::kParameterCount + 6;
  static constexpr int kBoard = kEye;
  static constexpr int kWarp = kBoard + 6;
  static constexpr int kSize = kWarp + ParameterLayout::kWarpParameters;
  using Jet = ceres::Jet<double, kSize>;
  using Matrix = Eigen::Matrix<double, kSize, kSize>;
};

// The eye's pose moved by (w, dc) in the convention of EyeUncertainty
// (model/eye_parameters.h): rig_from_eye -> exp(w) rig_from_eye and
// c -> c + dc, so that
//   eye_from_rig = (R0 exp(-w), -R0 exp(-w) (c0 + dc)),
// as CornerReprojectionError's and ShellPriorError's eye_q (w, x, y, z)
// and eye_t.
template <typename T>
void MovedEyePose(const Pose& eye_from_rig, const T w[3], const T dc[3],
                  T eye_q[4], T eye_t[3]) {
  const Eigen::Quaterniond& q0 = eye_from_rig.rotation();
  const T nominal[4] = {T(q0.w()), T(q0.x()), T(q0.y()), T(q0.z())};
  const T minus_w[3] = {-w[0], -w[1], -w[2]};
  T turn[4];
  ceres::AngleAxisToQuaternion(minus_w, turn);
  ceres::QuaternionProduct(nominal, turn, eye_q);
  const Eigen::Vector3d c0 = eye_from_rig.InverseTranslation();
  const T minus_centre[3] = {-(c0.x() + dc[0]), -(c0.y() + dc[1]),
                             -(c0.z() + dc[2])};
  omma::QuaternionRotatePoint(eye_q, minus_centre, eye_t);
}

// The board's pose moved by (b_w, b_t): rig_from_board ->
// (exp(b_w) R_b, t_b + b_t), as CornerReprojectionError's board block
// (quaternion (w, x, y, z), translation).
template <typename T>
void MovedBoardPose(const Pose& rig_from_board, const T b_w[3], const T b_t[3],
                    T board[7]) {
  const Eigen::Quaterniond& q0 = rig_from_board.rotation();
  const T nominal[4] = {T(q0.w()), T(q0.x()), T(q0.y()), T(q0.z())};
  T turn[4];
  ceres::AngleAxisToQuaternion(b_w, turn);
  ceres::QuaternionProduct(turn, nominal, board);
  for (int i = 0; i < 3; ++i) {
    board[4 + i] = rig_from_board.translation()[i] + b_t[i];
  }
}

// J^T J of the whitened corner residuals of one eye's detectable corners
// in one exposure over ViewTangent<Model>'s coordinates, at zero tangent:
// CornerReprojectionError<Model> on Jets seeded at each coordinate. The
// Jacobian's rows are gathered kBatchRows at a time for the product.
template <typename Model>
int ViewNormalMatrix(const Eye& eye, const Board& board, const EyeView& view,
                     const Pose& rig_from_board, double noise_px,
                     typename ViewTangent<Model>::Matrix& jtj) {
  using Tangent = ViewTangent<Model>;
  using Jet = typename Tangent::Jet;
  constexpr int kIntrinsics = Model::kParameterCount;
  Jet intrinsics[kIntrinsics];
  for (int k = 0; k < kIntrinsics; ++k) {
    intrinsics[k] = Jet(eye.intrinsics.parameters()[k], k);
  }
  Jet w[3], dc[3], board_w[3], board_t[3], sag[2];
  for (int i = 0; i < 3; ++i) {
    w[i] = Jet(0.0, kIntrinsics + i);
    dc[i] = Jet(0.0, kIntrinsics + 3 + i);
    board_w[i] = Jet(0.0, Tangent::kBoard + i);
    board_t[i] = Jet(0.0, Tangent::kBoard + 3 + i);
  }
  for (int k = 0; k < 2; ++k) sag[k] = Jet(0.0, Tangent::kWarp + k);
  Jet eye_q[4], eye_t[3], board_pose[7];
  MovedEyePose(eye.eye_from_rig, w, dc, eye_q, eye_t);
  MovedBoardPose(rig_from_board, board_w, board_t, board_pose);

  constexpr int kBatchRows = 32;
  Eigen::Matrix<double, kBatchRows, Tangent::kSize, Eigen::RowMajor> rows;
  int filled = 0;
  int corners = 0;
  jtj.setZero();
  for (int id = 0; id < board.CornerCount(); ++id) {
    if (!view.visible[id] || !view.Detectable(board, id)) continue;
    const CornerReprojectionError<Model> corner(
        view.pixel[id], board.CornerPoint(id), board.width_mm(),
        board.height_mm(), noise_px);
    Jet residual[2];
    if (!corner(intrinsics, eye_q, eye_t, board_pose, sag, residual)) continue;
    rows.row(filled++) = residual[0].v.transpose();
    rows.row(filled++) = residual[1].v.transpose();
    ++corners;
    if (filled == kBatchRows) {
      jtj.noalias() += rows.transpose() * rows;
      filled = 0;
    }
  }
  if (filled > 0) {
    jtj.noalias() += rows.topRows(filled).transpose() * rows.topRows(filled);
  }
  return corners;
}

// The eye's corners of the exposure added to `out` (its EyeInformation
// and its share of the board's blocks).
template <typename Model>
void AddViewInformation(const Eye& eye, const Board& board, const EyeView& view,
                        const Pose& rig_from_board, double noise_px,
                        ExposureInformation& out) {
  using Tangent = ViewTangent<Model>;
  constexpr int kEye = Tangent::kEye;
  typename Tangent::Matrix jtj;
  const int corners =
      ViewNormalMatrix<Model>(eye, board, view, rig_from_board, noise_px, jtj);
  if (corners == 0) return;
  EyeInformation e;
  e.eye = eye.id;
  e.corners = corners;
  e.ee = jtj.template topLeftCorner<kEye, kEye>();
  e.eb = jtj.template block<kEye, 6>(0, Tangent::kBoard);
  e.ew = jtj.template block<kEye, 2>(0, Tangent::kWarp);
  out.bb += jtj.template block<6, 6>(Tangent::kBoard, Tangent::kBoard);
  out.bw += jtj.template block<6, 2>(Tangent::kBoard, Tangent::kWarp);
  out.ww += jtj.template block<2, 2>(Tangent::kWarp, Tangent::kWarp);
  out.corners += corners;
  out.eyes.push_back(std::move(e));
}

// The eye cannot see any of the board: the direction to the board centre
// is further off its axis than its half field plus the board's angular
// radius plus a margin for distortion and the disc.
bool CannotSee(const Eye& eye, const ShellConfig& shell,
               const PlacedBoard& placed, double half_diagonal_mm) {
  const Pose rig_from_eye = eye.eye_from_rig.Inverse();
  const Eigen::Vector3d centre = rig_from_eye.translation();
  const Eigen::Vector3d axis = rig_from_eye.RotationMatrix().col(2);
  const Eigen::Vector3d to_board = placed.centre_in_rig - centre;
  const double distance = to_board.norm();
  if (distance <= half_diagonal_mm) return false;
  const double off_axis =
      std::acos(std::clamp(to_board.dot(axis) / distance, -1.0, 1.0));
  constexpr double kMarginRad = 3.0 * M_PI / 180.0;
  return off_axis > DegToRad(shell.half_fov_deg) +
                        std::asin(half_diagonal_mm / distance) + kMarginRad;
}

}  // namespace

int ExposureInformation::MaxCornersPerEye() const {
  int best = 0;
  for (const EyeInformation& e : eyes) best = std::max(best, e.corners);
  return best;
}

std::vector<int> ExposureInformation::EyesWith(int min_corners) const {
  std::vector<int> ids;
  for (const EyeInformation& e : eyes) {
    if (e.corners >= min_corners) ids.push_back(e.eye);
  }
  return ids;
}

ExposureInformation ComputeExposureInformation(const CameraUnit& unit,
                                               const Board& board,
                                               const Pose& rig_from_board,
                                               double noise_px,
                                               double max_obliquity_rad) {
  ExposureInformation out;
  const PlacedBoard placed(board, BoardWarp{}, rig_from_board);
  const double half_diagonal =
      0.5 * std::hypot(board.width_mm(), board.height_mm());
  for (const Eye& eye : unit.eyes()) {
    if (CannotSee(eye, unit.shell(), placed, half_diagonal)) continue;
    const EyeView view = ViewFromEye(eye, placed, max_obliquity_rad);
    if (view.visible_count == 0) continue;
    VisitLensModel(eye.intrinsics.model(), [&](auto model) {
      AddViewInformation<decltype(model)>(eye, board, view, rig_from_board,
                                          noise_px, out);
    });
  }
  if (!out.eyes.empty()) {
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(out.bb);
    if (ldlt.info() == Eigen::Success && ldlt.vectorD().minCoeff() > 0) {
      out.bb_inverse = ldlt.solve(Eigen::Matrix<double, 6, 6>::Identity());
    } else {
      out.eyes.clear();  // the board pose is not fixed: no information
      out.corners = 0;
    }
  }
  return out;
}

void AddExposureInformation(const ExposureInformation& exposure,
                            const ParameterLayout& layout,
                            Eigen::MatrixXd& info) {
  const int warp = layout.WarpColumn();
  // U = [eb; wb] as rows at each eye's columns and the warp's.
  std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> k_ub;  // K eb^T
  k_ub.reserve(exposure.eyes.size());
  for (const EyeInformation& e : exposure.eyes) {
    const int c = layout.EyeColumn(e.eye);
    const int d = layout.EyeDimension(e.eye);
    if (e.ee.rows() != d) {
      throw std::invalid_argument(
          "the information of eye " + std::to_string(e.eye) + " has " +
          std::to_string(e.ee.rows()) + " parameters, its layout " +
          std::to_string(d));
    }
    info.block(c, c, d, d) += e.ee;
    info.block(c, warp, d, 2) += e.ew;
    info.block(warp, c, 2, d) += e.ew.transpose();
    k_ub.push_back(exposure.bb_inverse * e.eb.transpose());
  }
  info.block<2, 2>(warp, warp) += exposure.ww;
  const Eigen::Matrix<double, 6, 2> k_wb = exposure.bb_inverse * exposure.bw;
  for (size_t i = 0; i < exposure.eyes.size(); ++i) {
    const EyeInformation& a = exposure.eyes[i];
    const int ca = layout.EyeColumn(a.eye);
    const int da = static_cast<int>(a.ee.rows());
    for (size_t j = 0; j < exposure.eyes.size(); ++j) {
      const int cb = layout.EyeColumn(exposure.eyes[j].eye);
      info.block(ca, cb, da, k_ub[j].cols()).noalias() -= a.eb * k_ub[j];
    }
    const Eigen::Matrix<double, Eigen::Dynamic, 2> aw = a.eb * k_wb;
    info.block(ca, warp, da, 2) -= aw;
    info.block(warp, ca, 2, da) -= aw.transpose();
  }
  info.block<2, 2>(warp, warp) -= exposure.bw.transpose() * k_wb;
}

FirstOrderGain::FirstOrderGain(const ParameterLayout& layout,
                               const Eigen::MatrixXd& w)
    : layout_(layout), w_(w) {
  const auto w_warp = w.middleRows(layout.WarpColumn(), 2);
  q_ww_ = w_warp * w_warp.transpose();
  for (int id = 1; id <= layout.eyes(); ++id) {
    const auto w_eye =
        w.middleRows(layout.EyeColumn(id), layout.EyeDimension(id));
    q_ee_.push_back(w_eye * w_eye.transpose());
    q_ew_.push_back(w_eye * w_warp.transpose());
  }
  if (w.cols() >= kGramColumns) {
    gram_ = Eigen::MatrixXd::Zero(w.rows(), w.rows());
    gram_.selfadjointView<Eigen::Lower>().rankUpdate(w);
    gram_.triangularView<Eigen::StrictlyUpper>() = gram_.transpose();
  }
}

double FirstOrderGain::operator()(const ExposureInformation& exposure) const {
  // trace(W^T S W) = <S, Q> for the block-diagonal part, minus the
  // board's Schur term.
  double gain = exposure.ww.cwiseProduct(q_ww_).sum();
  for (const EyeInformation& e : exposure.eyes) {
    gain += e.ee.cwiseProduct(q_ee_[e.eye - 1]).sum() +
            2.0 * e.ew.cwiseProduct(q_ew_[e.eye - 1]).sum();
  }
  return gain - (gram_.size() > 0 ? SchurTermFromGram(exposure)
                                  : SchurTermFromW(exposure));
}

double FirstOrderGain::SchurTermFromW(
    const ExposureInformation& exposure) const {
  Eigen::Matrix<double, 6, Eigen::Dynamic> z =
      exposure.bw * w_.middleRows(layout_.WarpColumn(), 2);
  for (const EyeInformation& e : exposure.eyes) {
    z.noalias() +=
        e.eb.transpose() * w_.middleRows(layout_.EyeColumn(e.eye), e.eb.rows());
  }
  return z.cwiseProduct(exposure.bb_inverse * z).sum();
}

double FirstOrderGain::SchurTermFromGram(
    const ExposureInformation& exposure) const {
  // The exposure's blocks: (first column, M_a).
  std::vector<std::pair<int, Eigen::Matrix<double, 6, Eigen::Dynamic>>> blocks;
  blocks.reserve(exposure.eyes.size() + 1);
  blocks.emplace_back(layout_.WarpColumn(), exposure.bw);
  for (const EyeInformation& e : exposure.eyes) {
    blocks.emplace_back(layout_.EyeColumn(e.eye), e.eb.transpose());
  }
  Eigen::Matrix<double, 6, 6> zz = Eigen::Matrix<double, 6, 6>::Zero();
  for (const auto& [column_b, m_b] : blocks) {
    Eigen::Matrix<double, 6, Eigen::Dynamic> r =
        Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, m_b.cols());
    for (const auto& [column_a, m_a] : blocks) {
      r.noalias() +=
          m_a * gram_.block(column_a, column_b, m_a.cols(), m_b.cols());
    }
    zz.noalias() += r * m_b.transpose();
  }
  return exposure.bb_inverse.cwiseProduct(zz).sum();
}

void AddShellPriorInformation(const CameraUnit& nominal,
                              const ShellTolerances& tolerances,
                              const ParameterLayout& layout,
                              Eigen::MatrixXd& info) {
  using Jet = ceres::Jet<double, 6>;  // (w, dc)
  const Jet radius(nominal.shell().radius_mm);
  for (const Eye& eye : nominal.eyes()) {
    const NominalEye& place = nominal.Layout().Eye(eye.id);
    const Eigen::Matrix3d rig_from_eye =
        place.eye_from_rig.RotationMatrix().transpose();
    const ShellPriorError prior(
        place.axis, rig_from_eye.col(0), rig_from_eye.col(1),
        tolerances.position_sigma_mm, DegToRad(tolerances.axis_sigma_deg));
    Jet w[3], dc[3], eye_q[4], eye_t[3];
    for (int i = 0; i < 3; ++i) {
      w[i] = Jet(0.0, i);
      dc[i] = Jet(0.0, 3 + i);
    }
    MovedEyePose(eye.eye_from_rig, w, dc, eye_q, eye_t);
    Jet residual[5];
    prior(eye_q, eye_t, &radius, residual);
    Eigen::Matrix<double, 6, 6> jtj = Eigen::Matrix<double, 6, 6>::Zero();
    for (const Jet& r : residual) jtj.noalias() += r.v * r.v.transpose();
    const int c =
        layout.EyeColumn(eye.id) + layout.EyeLayout(eye.id).rotation();
    info.block<6, 6>(c, c) += jtj;
  }
}

ParameterLayout::ParameterLayout(const CameraUnit& unit) {
  int column = 0;
  for (const Eye& eye : unit.eyes()) {
    eye_models_.push_back(eye.intrinsics.model());
    eye_layouts_.emplace_back(eye.intrinsics.model());
    eye_columns_.push_back(column);
    column += eye_layouts_.back().dimension();
  }
  eye_columns_.push_back(column);
}

std::string ParameterLayout::ParameterName(int id, int k) const {
  const EyeParameterLayout& eye = EyeLayout(id);
  const char* axes[3] = {"x", "y", "z"};
  if (k < eye.rotation()) return EyeModel(id).parameter_name(k);
  if (k < eye.position()) return std::string("w_") + axes[k - eye.rotation()];
  return std::string("c_") + axes[k - eye.position()];
}

}  // namespace omma
