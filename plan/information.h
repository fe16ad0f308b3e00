// The information a calibration gets from board exposures, predicted
// before shooting them: the Gauss-Newton normal matrix of the global
// bundle adjustment (calib/global_ba.h) at the nominal unit, from the
// corners the simulator's visibility rule says each eye would see
// (datasets-synthetic/visibility.h), with each exposure's board pose
// eliminated by its Schur complement. No solve, no truth.
//
// Each corner's residual is the calibration's own: calib/cost_functions.h's
// CornerReprojectionError<Model> for the eye's lens model (VisitLensModel),
// its templated operator() evaluated on ceres::Jet with the eye's and the
// board's poses written as functions of the tangent parameters below, so
// that the planner and the calibration cannot model a corner differently.
//
// Parameters (ParameterLayout): per eye its EyeParameterLayout of its lens
// model (model/eye_parameters.h: intrinsics, rotation vector w of
// rig_from_eye in the rig, rig_from_eye -> exp(w) rig_from_eye, centre c in
// the rig, c -> c + dc; 15 for opencv5), in the convention of
// EyeUncertainty (model/calibration.h), so that the inverse is directly the
// calibration's predicted covariance; then the board's two sags
// (BoardWarpHeight), shared by all exposures. Each exposure's board pose
// is perturbed as rig_from_board -> exp(b_w) rig_from_board (b_w a
// rotation vector about the rig origin) and its translation by b_t.
// Residuals are whitened by the corner noise sigma.
#ifndef OMMA_PLAN_INFORMATION_H_
#define OMMA_PLAN_INFORMATION_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/board.h"
#include "model/calibration.h"
#include "model/camera_unit.h"
#include "model/eye_parameters.h"
#include "model/lens_models.h"
#include "model/pose.h"
#include "model/unit_design.h"

namespace omma {

// Where each eye's parameters and the warp's sit in the information
// matrix: the eyes in id order, each with its lens model's
// EyeParameterLayout, then the two sags.
class ParameterLayout {
 public:
  static constexpr int kWarpParameters = 2;
  explicit ParameterLayout(const CameraUnit& unit);

  int eyes() const { return static_cast<int>(eye_layouts_.size()); }
  int Size() const { return WarpColumn() + kWarpParameters; }
  int EyeColumn(int id) const { return eye_columns_[id - 1]; }
  int EyeDimension(int id) const { return EyeLayout(id).dimension(); }
  const EyeParameterLayout& EyeLayout(int id) const {
    return eye_layouts_[id - 1];
  }
  LensModelId EyeModel(int id) const { return eye_models_[id - 1]; }
  int WarpColumn() const { return eye_columns_.back(); }
  // Parameter k of eye id: its model's name ("fx", ..., "k1", ...), then
  // "w_x", "w_y", "w_z", "c_x", "c_y", "c_z".
  std::string ParameterName(int id, int k) const;

 private:
  std::vector<LensModelId> eye_models_;          // [id - 1]
  std::vector<EyeParameterLayout> eye_layouts_;  // [id - 1]
  std::vector<int> eye_columns_;  // [id - 1] the eye's first, then the warp's
};

// One eye's corners in one exposure: J^T J over them, split by blocks
// (e the eye's parameters, its layout's dimension d; b the board pose:
// b_w and b_t; w the two sags).
struct EyeInformation {
  int eye = 0;
  int corners = 0;
  Eigen::MatrixXd ee;                           // d x d
  Eigen::Matrix<double, Eigen::Dynamic, 6> eb;  // d x 6
  Eigen::Matrix<double, Eigen::Dynamic, 2> ew;  // d x 2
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
// (detectable corners of ViewFromEye) and their information, each eye in
// its own lens model; noise_px is the corner sigma per coordinate.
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
  std::vector<Eigen::MatrixXd> q_ee_;                           // [id - 1]
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, 2>> q_ew_;  // [id - 1]
  Eigen::Matrix2d q_ww_;
  Eigen::MatrixXd gram_;  // Q = W W^T when m >= kGramColumns, else empty
};

// The shell prior of the global method (calib/cost_functions.h,
// ShellPriorError: each eye's centre and optical axis against its nominal
// place, in units of the design's tolerances, the shell radius held) in
// these parameters: its J^T J at the nominal unit, the functor evaluated on
// ceres::Jet with the eye's pose a function of (w, dc) as above.
void AddShellPriorInformation(const CameraUnit& nominal,
                              const ShellTolerances& tolerances,
                              const ParameterLayout& layout,
                              Eigen::MatrixXd& info);

}  // namespace omma

#endif  // OMMA_PLAN_INFORMATION_H_
