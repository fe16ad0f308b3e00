// The information a calibration gets from board exposures, predicted
// before shooting them: the Gauss-Newton normal matrix of the global
// bundle adjustment (calib/global_ba.h) at the nominal unit, from the
// corners the simulator's visibility rule says each eye would see
// (datasets-synthetic/visibility.h), with each exposure's board pose
// eliminated by its Schur complement. No solve, no truth.
//
// Parameters (ParameterLayout): per eye its 15 parameters in the order and
// convention of EyeUncertainty (model/calibration.h: intrinsics, rotation
// vector of rig_from_eye in the rig, centre in the rig), so that the
// inverse is directly the calibration's predicted covariance; then the
// board's two sags (BoardWarpHeight), shared by all exposures. Residuals
// are whitened by the corner noise sigma.
#ifndef OMMA_PLAN_INFORMATION_H_
#define OMMA_PLAN_INFORMATION_H_

#include <Eigen/Core>
#include <vector>

#include "model/board.h"
#include "model/calibration.h"
#include "model/camera_unit.h"
#include "model/lens/opencv5.h"
#include "model/pose.h"
#include "model/unit_design.h"

namespace omma {

// The planner works at the nominal unit, whose eyes are opencv5 without
// distortion (the design's model): each eye's parameters are its 9
// intrinsics, w (3) and c (3) (model/eye_parameters.h).
constexpr int kPlannedEyeParameters = OpenCv5Lens::kParameterCount + 6;

struct ParameterLayout {
  int eyes = 0;
  static constexpr int kWarpParameters = 2;
  int Size() const { return kPlannedEyeParameters * eyes + kWarpParameters; }
  int EyeColumn(int id) const { return kPlannedEyeParameters * (id - 1); }
  int WarpColumn() const { return kPlannedEyeParameters * eyes; }
};

using Matrix15 =
    Eigen::Matrix<double, kPlannedEyeParameters, kPlannedEyeParameters>;

// One eye's corners in one exposure: J^T J over them, split by blocks
// (e eye, b board pose: rotation vector and translation in the rig, w the
// two sags).
struct EyeInformation {
  int eye = 0;
  int corners = 0;
  Matrix15 ee = Matrix15::Zero();
  Eigen::Matrix<double, kPlannedEyeParameters, 6> eb =
      Eigen::Matrix<double, kPlannedEyeParameters, 6>::Zero();
  Eigen::Matrix<double, kPlannedEyeParameters, 2> ew =
      Eigen::Matrix<double, kPlannedEyeParameters, 2>::Zero();
};

struct ExposureInformation {
  std::vector<EyeInformation> eyes;  // ascending ids, eyes with corners
  Eigen::Matrix<double, 6, 6> bb = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 2> bw = Eigen::Matrix<double, 6, 2>::Zero();
  Eigen::Matrix2d ww = Eigen::Matrix2d::Zero();
  // bb^-1 (the board pose is fixed by the exposure's own corners).
  Eigen::Matrix<double, 6, 6> bb_inverse = Eigen::Matrix<double, 6, 6>::Zero();
  int corners = 0;
  int MaxCornersPerEye() const;
  // Eyes with at least min_corners corners.
  std::vector<int> EyesWith(int min_corners) const;
};

// The corners every eye of `unit` sees of the flat board at rig_from_board
// (detectable corners of ViewFromEye) and their information; noise_px is
// the corner sigma per coordinate.
ExposureInformation ComputeExposureInformation(const CameraUnit& unit,
                                               const Board& board,
                                               const Pose& rig_from_board,
                                               double noise_px,
                                               double max_obliquity_rad);

// info += the exposure's information with its board pose eliminated:
//   S = [ee ew; we ww] - [eb; wb] bb^-1 [eb; wb]^T   (dense, symmetric).
void AddExposureInformation(const ExposureInformation& exposure,
                            const ParameterLayout& layout,
                            Eigen::MatrixXd& info);

// The first-order decrease of trace(G^T info^-1 G) when an exposure is
// added, given W = info^-1 G: trace(W^T S W) (S as above). The diagonal
// blocks of Q = W W^T (per eye, eye-warp and warp) are computed once per W
// and shared by every exposure scored against it. The board's Schur term
// is trace(Z^T K Z) = <K, Z Z^T> with Z = sum_a M_a W_a over the
// exposure's blocks a (M_e = eb^T for its eyes, M_w = bw; K = bb^-1):
// with few columns (m) as Z itself (6 x m per eye), with many as
// Z Z^T = sum_ab M_a Q_ab M_b^T from the whole of Q (formed once per W
// when m >= kGramColumns), whose cost does not grow with m.
class FirstOrderGain {
 public:
  static constexpr int kGramColumns = 512;
  FirstOrderGain(const ParameterLayout& layout, const Eigen::MatrixXd& w);
  double operator()(const ExposureInformation& exposure) const;

 private:
  double SchurTermFromW(const ExposureInformation& exposure) const;
  double SchurTermFromGram(const ExposureInformation& exposure) const;

  ParameterLayout layout_;
  const Eigen::MatrixXd& w_;
  std::vector<Matrix15> q_ee_;
  std::vector<Eigen::Matrix<double, kPlannedEyeParameters, 2>> q_ew_;
  Eigen::Matrix2d q_ww_;
  Eigen::MatrixXd gram_;  // Q = W W^T when m >= kGramColumns, else empty
};

// The shell prior of the global method (calib/cost_functions.h,
// ShellPriorError) in these parameters: each eye's centre against its
// nominal place, sigma position_sigma_mm per rig axis, and its optical
// axis a against the nominal axis n, residuals (a . u, a . v) / sigma_axis
// with u, v the nominal eye x and y axes; a rotation w of the eye moves a
// by w x a, so d(a . u)/dw = (n x u)^T = v^T and d(a . v)/dw = -u^T: the
// prior's rotation information is (u u^T + v v^T) / sigma_axis^2 (none
// about the axis itself).
void AddShellPriorInformation(const CameraUnit& nominal,
                              const ShellTolerances& tolerances,
                              const ParameterLayout& layout,
                              Eigen::MatrixXd& info);

}  // namespace omma

#endif  // OMMA_PLAN_INFORMATION_H_
