#include "plan/information.h"

#include <ceres/jet.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "datasets-synthetic/visibility.h"
#include "model/eye_camera.h"
#include "model/lens_models.h"

namespace omma {
namespace {

// Tangent coordinates of one corner's pixel: the eye's 15 parameters
// (EyeUncertainty), the board pose (rotation vector about the rig origin,
// translation) and the two sags.
constexpr int kCornerDerivatives = kPlannedEyeParameters + 6 + 2;
using Jet = ceres::Jet<double, kCornerDerivatives>;

// The fixed geometry of one (eye, exposure).
struct ViewGeometry {
  Eigen::Matrix3d eye_from_rig_rotation;  // R0
  Eigen::Vector3d centre;                 // c0, the eye's centre in the rig
  Eigen::Matrix3d rig_from_board_rotation;
  Eigen::Vector3d rig_from_board_translation;
  double width_mm = 0.0;
  double height_mm = 0.0;
};

// The pixel of board point (x, y) (on the warped board) with every
// parameter as a jet seeded at its tangent index:
//   p_board = (x, y, BoardWarpHeight(sag)),
//   p_rig   = exp(b_w) R_b p_board + t_b + b_t,
//   p_eye   = R0 exp(-w) (p_rig - c0 - dc)   (StepEyeParameter's
//             convention: rig_from_eye -> exp(w) rig_from_eye),
// projected by opencv5 (kPlannedEyeParameters).
bool CornerPixel(const ViewGeometry& g, const EyeIntrinsics& intrinsics,
                 double x_mm, double y_mm, Jet pixel[2]) {
  Jet parameters[kCornerDerivatives];
  for (int k = 0; k < kCornerDerivatives; ++k) {
    parameters[k] = Jet(0.0, k);
  }
  for (int k = 0; k < OpenCv5Lens::kParameterCount; ++k) {
    parameters[k].a = intrinsics.parameters()[k];
  }
  const Jet* in = parameters;
  const Jet* w = parameters + 9;
  const Jet* dc = parameters + 12;
  const Jet* board_w = parameters + 15;
  const Jet* board_t = parameters + 18;
  const Jet* sag = parameters + 21;
  const Jet height = BoardWarpHeight(sag, g.width_mm, g.height_mm, x_mm, y_mm);
  Jet on_board[3];
  for (int i = 0; i < 3; ++i) {
    on_board[i] = g.rig_from_board_rotation(i, 0) * x_mm +
                  g.rig_from_board_rotation(i, 1) * y_mm +
                  g.rig_from_board_rotation(i, 2) * height;
  }
  Jet in_rig[3];
  ceres::AngleAxisRotatePoint(board_w, on_board, in_rig);
  Jet relative[3];
  for (int i = 0; i < 3; ++i) {
    relative[i] = in_rig[i] + g.rig_from_board_translation[i] + board_t[i] -
                  g.centre[i] - dc[i];
  }
  const Jet minus_w[3] = {-w[0], -w[1], -w[2]};
  Jet turned[3];
  ceres::AngleAxisRotatePoint(minus_w, relative, turned);
  Jet in_eye[3];
  for (int i = 0; i < 3; ++i) {
    in_eye[i] = g.eye_from_rig_rotation(i, 0) * turned[0] +
                g.eye_from_rig_rotation(i, 1) * turned[1] +
                g.eye_from_rig_rotation(i, 2) * turned[2];
  }
  return OpenCv5Lens::Project(in, in_eye, pixel);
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
  ViewGeometry g;
  g.rig_from_board_rotation = rig_from_board.RotationMatrix();
  g.rig_from_board_translation = rig_from_board.translation();
  g.width_mm = board.width_mm();
  g.height_mm = board.height_mm();
  const double weight = 1.0 / (noise_px * noise_px);
  for (const Eye& eye : unit.eyes()) {
    if (eye.intrinsics.model() != LensModelId::Of<OpenCv5Lens>()) {
      throw std::invalid_argument(
          "the planner works at a nominal unit of opencv5 eyes; eye " +
          std::to_string(eye.id) + " is " + eye.intrinsics.model().name());
    }
    if (CannotSee(eye, unit.shell(), placed, half_diagonal)) continue;
    const EyeView view = ViewFromEye(eye, placed, max_obliquity_rad);
    if (view.visible_count == 0) continue;
    g.eye_from_rig_rotation = eye.eye_from_rig.RotationMatrix();
    g.centre = eye.eye_from_rig.Inverse().translation();
    Eigen::Matrix<double, kCornerDerivatives, kCornerDerivatives> jtj =
        Eigen::Matrix<double, kCornerDerivatives, kCornerDerivatives>::Zero();
    int corners = 0;
    for (int id = 0; id < board.CornerCount(); ++id) {
      if (!view.visible[id] || !view.Detectable(board, id)) continue;
      const Eigen::Vector3d p = board.CornerPoint(id);
      Jet pixel[2];
      if (!CornerPixel(g, eye.intrinsics, p.x(), p.y(), pixel)) continue;
      jtj.noalias() += pixel[0].v * pixel[0].v.transpose();
      jtj.noalias() += pixel[1].v * pixel[1].v.transpose();
      ++corners;
    }
    if (corners == 0) continue;
    jtj *= weight;
    EyeInformation e;
    e.eye = eye.id;
    e.corners = corners;
    e.ee = jtj.topLeftCorner<15, 15>();
    e.eb = jtj.block<15, 6>(0, 15);
    e.ew = jtj.block<15, 2>(0, 21);
    out.bb += jtj.block<6, 6>(15, 15);
    out.bw += jtj.block<6, 2>(15, 21);
    out.ww += jtj.block<2, 2>(21, 21);
    out.corners += corners;
    out.eyes.push_back(e);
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
  std::vector<Eigen::Matrix<double, 6, kPlannedEyeParameters>> k_ub;  // K eb^T
  for (const EyeInformation& e : exposure.eyes) {
    const int c = layout.EyeColumn(e.eye);
    info.block<15, 15>(c, c) += e.ee;
    info.block<15, 2>(c, warp) += e.ew;
    info.block<2, 15>(warp, c) += e.ew.transpose();
    k_ub.push_back(exposure.bb_inverse * e.eb.transpose());
  }
  info.block<2, 2>(warp, warp) += exposure.ww;
  const Eigen::Matrix<double, 6, 2> k_wb = exposure.bb_inverse * exposure.bw;
  for (size_t i = 0; i < exposure.eyes.size(); ++i) {
    const EyeInformation& a = exposure.eyes[i];
    const int ca = layout.EyeColumn(a.eye);
    for (size_t j = 0; j < exposure.eyes.size(); ++j) {
      const int cb = layout.EyeColumn(exposure.eyes[j].eye);
      info.block<15, 15>(ca, cb).noalias() -= a.eb * k_ub[j];
    }
    const Eigen::Matrix<double, 15, 2> aw = a.eb * k_wb;
    info.block<15, 2>(ca, warp) -= aw;
    info.block<2, 15>(warp, ca) -= aw.transpose();
  }
  info.block<2, 2>(warp, warp) -= exposure.bw.transpose() * k_wb;
}

FirstOrderGain::FirstOrderGain(const ParameterLayout& layout,
                               const Eigen::MatrixXd& w)
    : layout_(layout), w_(w) {
  const auto w_warp = w.middleRows(layout.WarpColumn(), 2);
  q_ww_ = w_warp * w_warp.transpose();
  for (int id = 1; id <= layout.eyes; ++id) {
    const auto w_eye =
        w.middleRows(layout.EyeColumn(id), kPlannedEyeParameters);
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
    z.noalias() += e.eb.transpose() * w_.middleRows(layout_.EyeColumn(e.eye),
                                                    kPlannedEyeParameters);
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
  const double position = 1.0 / std::pow(tolerances.position_sigma_mm, 2);
  const double axis = 1.0 / std::pow(DegToRad(tolerances.axis_sigma_deg), 2);
  for (const Eye& eye : nominal.eyes()) {
    const int c = layout.EyeColumn(eye.id);
    const Eigen::Matrix3d rig_from_eye =
        eye.eye_from_rig.RotationMatrix().transpose();
    const Eigen::Vector3d u = rig_from_eye.col(0);
    const Eigen::Vector3d v = rig_from_eye.col(1);
    info.block<3, 3>(c + 9, c + 9) +=
        axis * (u * u.transpose() + v * v.transpose());
    info.block<3, 3>(c + 12, c + 12) += position * Eigen::Matrix3d::Identity();
  }
}

}  // namespace omma
