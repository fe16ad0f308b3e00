// Ceres cost functors of the global bundle adjustment. Each is a thin
// wrapper around the model's templated maths (model/lens/, pose.h,
// board.h); none copies it.
#ifndef OMMA_CALIB_COST_FUNCTIONS_H_
#define OMMA_CALIB_COST_FUNCTIONS_H_

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <ceres/jet.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "model/board.h"
#include "model/lens_models.h"
#include "model/pose.h"

namespace omma {

// Reprojection of one board corner seen by one eye in one exposure, for
// the eye's lens model `Model` (model/lens/).
// Parameter blocks:
//   intrinsics[Model::kParameterCount]   the model's parameters
//   eye_q[4], eye_t[3]   eye_from_rig, quaternion (w, x, y, z), mm
//   board[7]             rig_from_board of the exposure: quaternion
//                        (w, x, y, z) then translation (mm), one block so
//                        that the Schur complement can eliminate it
//   warp[2]              board sag along x and y (mm), BoardWarpHeight
// Residual[2]: (projected - observed pixel) / sigma, whitened by the a
// priori corner noise so that it weighs against the priors correctly.
template <typename Model>
struct CornerReprojectionError {
  CornerReprojectionError(const Eigen::Vector2d& observed,
                          const Eigen::Vector3d& board_point,
                          double board_width_mm, double board_height_mm,
                          double sigma_px)
      : observed(observed),
        board_point(board_point),
        width_mm(board_width_mm),
        height_mm(board_height_mm),
        inverse_sigma(1.0 / sigma_px) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* eye_q, const T* eye_t,
                  const T* board, const T* warp, T* residual) const {
    const T in_board[3] = {T(board_point.x()), T(board_point.y()),
                           BoardWarpHeight(warp, width_mm, height_mm,
                                           board_point.x(), board_point.y())};
    T in_rig[3], in_eye[3], pixel[2];
    TransformPoint(board, board + 4, in_board, in_rig);
    TransformPoint(eye_q, eye_t, in_rig, in_eye);
    if (!Model::Project(intrinsics, in_eye, pixel)) return false;
    residual[0] = (pixel[0] - T(observed.x())) * inverse_sigma;
    residual[1] = (pixel[1] - T(observed.y())) * inverse_sigma;
    return true;
  }

  Eigen::Vector2d observed;
  Eigen::Vector3d board_point;
  double width_mm;
  double height_mm;
  double inverse_sigma;
};

// d(R(q) p)/dq (3 x 4, q = (w, x, y, z) in that order) of
// QuaternionRotatePoint's polynomial  f = p + 2 w g + 2 v x g,  g = v x p,
// v = (x, y, z):
//   df/dw = 2 g,   df/dv = -2 w [p]x - 2 [g]x - 2 [v]x [p]x,
// with [a]x b = a x b. Exact for any q, so that a manifold's tangent
// directions see the same derivative as autodiff of the polynomial.
Eigen::Matrix<double, 3, 4> QuaternionRotatePointJacobian(
    const double q[4], const Eigen::Vector3d& p);

// R(q) of QuaternionRotatePoint as a matrix (its columns are the images of
// the unit vectors).
Eigen::Matrix3d QuaternionRotationMatrix(const double q[4]);

// CornerReprojectionError's residual with its Jacobians split into the
// pose part and the projection part: the board and eye transforms are
// differentiated analytically (QuaternionRotatePointJacobian, the warp's
// height is linear in the sags), and only Model::Project is differentiated
// by autodiff, over its Model::kParameterCount + 3 inputs (the intrinsics
// and the point in the eye), instead of the 25 (opencv5) to 32 inputs of
// the whole chain; the chain rule joins them. Same residual, same
// parameter blocks and Jacobians (to rounding) as
// ceres::AutoDiffCostFunction<CornerReprojectionError<Model>, ...>, which
// tests/calib/cost_functions_test.cc checks.
// SplitCorner holds the maths (a plain value, so that a view's block keeps
// many); SplitCornerReprojectionCost is its one-corner cost function.
template <typename Model>
class SplitCorner {
 public:
  static constexpr int kIntrinsics = Model::kParameterCount;

  explicit SplitCorner(const CornerReprojectionError<Model>& corner)
      : corner_(corner) {
    // dh / d(sag_x, sag_y): the height at unit sags (it is linear in them).
    const double unit_x[2] = {1.0, 0.0}, unit_y[2] = {0.0, 1.0};
    height_by_sag_ = {
        BoardWarpHeight(unit_x, corner.width_mm, corner.height_mm,
                        corner.board_point.x(), corner.board_point.y()),
        BoardWarpHeight(unit_y, corner.width_mm, corner.height_mm,
                        corner.board_point.x(), corner.board_point.y())};
  }

  // As ceres::CostFunction::Evaluate with the blocks (intrinsics, eye_q,
  // eye_t, board, warp).
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const {
    const double* intrinsics = parameters[0];
    const double* eye_q = parameters[1];
    const double* eye_t = parameters[2];
    const double* board = parameters[3];
    const double* warp = parameters[4];
    const double in_board[3] = {
        corner_.board_point.x(), corner_.board_point.y(),
        warp[0] * height_by_sag_[0] + warp[1] * height_by_sag_[1]};
    double in_rig[3], in_eye[3];
    TransformPoint(board, board + 4, in_board, in_rig);
    TransformPoint(eye_q, eye_t, in_rig, in_eye);
    const double inverse_sigma = corner_.inverse_sigma;
    if (jacobians == nullptr) {
      double pixel[2];
      if (!Model::Project(intrinsics, in_eye, pixel)) return false;
      residuals[0] = (pixel[0] - corner_.observed.x()) * inverse_sigma;
      residuals[1] = (pixel[1] - corner_.observed.y()) * inverse_sigma;
      return true;
    }
    // The projection part: autodiff over (intrinsics, in_eye).
    using Jet = ceres::Jet<double, kIntrinsics + 3>;
    Jet intrinsics_jet[kIntrinsics], point_jet[3], pixel_jet[2];
    for (int k = 0; k < kIntrinsics; ++k) {
      intrinsics_jet[k] = Jet(intrinsics[k], k);
    }
    for (int i = 0; i < 3; ++i) point_jet[i] = Jet(in_eye[i], kIntrinsics + i);
    if (!Model::Project(intrinsics_jet, point_jet, pixel_jet)) return false;
    residuals[0] = (pixel_jet[0].a - corner_.observed.x()) * inverse_sigma;
    residuals[1] = (pixel_jet[1].a - corner_.observed.y()) * inverse_sigma;
    Eigen::Matrix<double, 2, 3> by_point;  // d residual / d in_eye
    for (int r = 0; r < 2; ++r) {
      by_point.row(r) =
          pixel_jet[r].v.template tail<3>().transpose() * inverse_sigma;
    }
    if (jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 2, kIntrinsics, Eigen::RowMajor>> j(
          jacobians[0]);
      for (int r = 0; r < 2; ++r) {
        j.row(r) = pixel_jet[r].v.template head<kIntrinsics>().transpose() *
                   inverse_sigma;
      }
    }
    // The pose part: in_eye = R_e in_rig + t_e, in_rig = R_b in_board + t_b.
    const Eigen::Map<const Eigen::Vector3d> rig(in_rig);
    if (jacobians[1] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> j(jacobians[1]);
      j = by_point * QuaternionRotatePointJacobian(eye_q, rig);
    }
    if (jacobians[2] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j(jacobians[2]);
      j = by_point;
    }
    if (jacobians[3] == nullptr && jacobians[4] == nullptr) return true;
    const Eigen::Matrix<double, 2, 3> by_rig =
        by_point * QuaternionRotationMatrix(eye_q);
    if (jacobians[3] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> j(jacobians[3]);
      j.template leftCols<4>() =
          by_rig * QuaternionRotatePointJacobian(
                       board, Eigen::Map<const Eigen::Vector3d>(in_board));
      j.template rightCols<3>() = by_rig;
    }
    if (jacobians[4] != nullptr) {
      // d in_rig / d sag = R_b e_z dh/dsag.
      const Eigen::Vector2d by_height =
          by_rig * QuaternionRotationMatrix(board).col(2);
      Eigen::Map<Eigen::Matrix<double, 2, 2, Eigen::RowMajor>> j(jacobians[4]);
      j.col(0) = by_height * height_by_sag_[0];
      j.col(1) = by_height * height_by_sag_[1];
    }
    return true;
  }

 private:
  CornerReprojectionError<Model> corner_;
  std::array<double, 2> height_by_sag_;
};

template <typename Model>
class SplitCornerReprojectionCost
    : public ceres::SizedCostFunction<2, Model::kParameterCount, 4, 3, 7, 2> {
 public:
  explicit SplitCornerReprojectionCost(
      const CornerReprojectionError<Model>& corner)
      : corner_(corner) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    return corner_.Evaluate(parameters, residuals, jacobians);
  }

 private:
  SplitCorner<Model> corner_;
};

// The cost function of one corner for the model `lens`: the run-time
// dispatch to the compile-time block sizes. `split` (the default) takes
// SplitCornerReprojectionCost, otherwise autodiff of the whole
// CornerReprojectionError (the reference the split is tested against).
// The global solve puts its corners in view blocks (ViewReprojectionCost
// below); the one-corner costs are the units its tests check.
inline ceres::CostFunction* CreateCornerReprojectionError(
    LensModelId lens, const Eigen::Vector2d& observed,
    const Eigen::Vector3d& board_point, double width_mm, double height_mm,
    double sigma_px, bool split = true) {
  return VisitLensModel(lens, [&](auto model) -> ceres::CostFunction* {
    using Model = decltype(model);
    using Functor = CornerReprojectionError<Model>;
    const Functor corner(observed, board_point, width_mm, height_mm, sigma_px);
    if (split) return new SplitCornerReprojectionCost<Model>(corner);
    return new ceres::AutoDiffCostFunction<Functor, 2, Model::kParameterCount,
                                           4, 3, 7, 2>(new Functor(corner));
  });
}

// Reprojection of a far-field track's direction in one eye
// (model/far_field.h): at infinity the eye's translation drops out, so
//   pixel = Model::Project(R(eye_q) d).
// Parameter blocks:
//   intrinsics[Model::kParameterCount]   the model's parameters
//   eye_q[4]        eye_from_rig's quaternion (w, x, y, z)
//   direction[3]    the track's unit direction in the rig frame (on
//                   ceres::SphereManifold<3>, eliminated like the boards)
// Residual[2]: (projected - observed pixel) / sigma.
template <typename Model>
struct FarFieldReprojectionError {
  FarFieldReprojectionError(const Eigen::Vector2d& observed, double sigma_px)
      : observed(observed), inverse_sigma(1.0 / sigma_px) {}

  template <typename T>
  bool operator()(const T* intrinsics, const T* eye_q, const T* direction,
                  T* residual) const {
    T in_eye[3], pixel[2];
    omma::QuaternionRotatePoint(eye_q, direction, in_eye);
    if (!Model::Project(intrinsics, in_eye, pixel)) return false;
    residual[0] = (pixel[0] - T(observed.x())) * inverse_sigma;
    residual[1] = (pixel[1] - T(observed.y())) * inverse_sigma;
    return true;
  }

  Eigen::Vector2d observed;
  double inverse_sigma;
};

inline ceres::CostFunction* CreateFarFieldReprojectionError(
    LensModelId lens, const Eigen::Vector2d& observed, double sigma_px) {
  return VisitLensModel(lens, [&](auto model) -> ceres::CostFunction* {
    using Model = decltype(model);
    using Functor = FarFieldReprojectionError<Model>;
    return new ceres::AutoDiffCostFunction<Functor, 2, Model::kParameterCount,
                                           4, 3>(
        new Functor(observed, sigma_px));
  });
}

// Huber's loss per corner inside a residual block of many corners, as
// Ceres applies a loss to a block of its own: for the corner's whitened
// residual r, s = |r|^2 and scale b, rho(s) = s (s <= b^2) or
// 2 b sqrt(s) - b^2, rho'(s) = b / sqrt(s). Ceres' corrector for
// rho'' <= 0 (Huber's everywhere) scales the residual and the Jacobian rows
// by sqrt(rho') and counts the cost as rho(s) / 2. The scaled residual
// carries rho' s of it; the rest, rho(s) - rho' s = b sqrt(s) - b^2 >= 0,
// is `slack`, which the block sums into one last residual sqrt(sum slack)
// with a zero Jacobian row. So the block's cost, gradient and Gauss-Newton
// matrix are those of per-corner Ceres loss functions.
struct CornerHuber {
  double scale = 1.0;  // sqrt(rho'(s))
  double slack = 0.0;  // rho(s) - rho'(s) s
};
CornerHuber CornerHuberTerms(double b, double s);

// The residual blocks of the global solve: every corner of one view (an
// eye in an exposure) in one block, so that Ceres' per-block work (the
// Schur eliminator's cells and locks, the program's bookkeeping) is paid
// once per view instead of once per corner. Rows 2i, 2i + 1 are corner i
// (whitened, with CornerHuberTerms' scale); the last row is the loss's
// slack.
class ViewCost : public ceres::CostFunction {
 public:
  int corner_count() const { return (num_residuals() - 1) / 2; }
  // The corners' whitened residuals without the loss, 2 per corner.
  virtual bool Residuals(double const* const* parameters,
                         double* residuals) const = 0;
};

// SplitCorner for each corner of a view, stacked (the same parameter
// blocks as SplitCornerReprojectionCost), with Huber's loss per corner
// when huber_scale > 0 (whitened units).
template <typename Model>
class ViewReprojectionCost : public ViewCost {
 public:
  static constexpr int kSizes[5] = {Model::kParameterCount, 4, 3, 7, 2};

  ViewReprojectionCost(
      const std::vector<CornerReprojectionError<Model>>& corners,
      double huber_scale)
      : huber_scale_(huber_scale) {
    set_num_residuals(2 * static_cast<int>(corners.size()) + 1);
    mutable_parameter_block_sizes()->assign(kSizes, kSizes + 5);
    corners_.reserve(corners.size());
    for (const CornerReprojectionError<Model>& c : corners) {
      corners_.emplace_back(c);
    }
  }

  bool Residuals(double const* const* parameters,
                 double* residuals) const override {
    for (size_t i = 0; i < corners_.size(); ++i) {
      if (!corners_[i].Evaluate(parameters, residuals + 2 * i, nullptr)) {
        return false;
      }
    }
    return true;
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    double* corner_jacobians[5] = {nullptr, nullptr, nullptr, nullptr, nullptr};
    double slack = 0.0;
    for (size_t i = 0; i < corners_.size(); ++i) {
      double* r = residuals + 2 * i;
      for (int k = 0; jacobians != nullptr && k < 5; ++k) {
        corner_jacobians[k] = jacobians[k] == nullptr
                                  ? nullptr
                                  : jacobians[k] + 2 * i * kSizes[k];
      }
      if (!corners_[i].Evaluate(
              parameters, r,
              jacobians == nullptr ? nullptr : corner_jacobians)) {
        return false;
      }
      if (huber_scale_ <= 0) continue;
      const CornerHuber huber =
          CornerHuberTerms(huber_scale_, r[0] * r[0] + r[1] * r[1]);
      if (huber.scale == 1.0) continue;
      slack += huber.slack;
      r[0] *= huber.scale;
      r[1] *= huber.scale;
      for (int k = 0; jacobians != nullptr && k < 5; ++k) {
        if (corner_jacobians[k] == nullptr) continue;
        for (int c = 0; c < 2 * kSizes[k]; ++c) {
          corner_jacobians[k][c] *= huber.scale;
        }
      }
    }
    const size_t last = 2 * corners_.size();
    residuals[last] = std::sqrt(slack);
    for (int k = 0; jacobians != nullptr && k < 5; ++k) {
      if (jacobians[k] == nullptr) continue;
      std::fill_n(jacobians[k] + last * kSizes[k], kSizes[k], 0.0);
    }
    return true;
  }

 private:
  std::vector<SplitCorner<Model>> corners_;
  double huber_scale_;
};

// One corner of a view for CreateViewReprojectionCost.
struct ViewCorner {
  Eigen::Vector2d observed;
  Eigen::Vector3d board_point;
};

// The view cost of `corners` for the model `lens` (the run-time dispatch to
// the compile-time block sizes, as CreateCornerReprojectionError).
inline ViewCost* CreateViewReprojectionCost(
    LensModelId lens, const std::vector<ViewCorner>& corners, double width_mm,
    double height_mm, double sigma_px, double huber_scale) {
  return VisitLensModel(lens, [&](auto model) -> ViewCost* {
    using Model = decltype(model);
    std::vector<CornerReprojectionError<Model>> errors;
    errors.reserve(corners.size());
    for (const ViewCorner& c : corners) {
      errors.emplace_back(c.observed, c.board_point, width_mm, height_mm,
                          sigma_px);
    }
    return new ViewReprojectionCost<Model>(errors, huber_scale);
  });
}

// The spherical-shell prior of one eye: its optical centre and optical
// axis against its nominal place, in units of the manufacturing spread.
// Parameter blocks: eye_q[4], eye_t[3] (eye_from_rig), radius[1] (the
// shell radius in mm, constant unless estimated).
// With R, t of eye_from_rig: centre c = -R^T t, axis a = R^T e_z.
// Residual[5]:
//   (c - radius * n) / position_sigma          (3, rig axes)
//   (a . u, a . v) / axis_sigma                (2)
// where n is the nominal axis and u, v the nominal eye x and y axes in the
// rig (a . u is the axis tilt about v, to first order).
struct ShellPriorError {
  ShellPriorError(const Eigen::Vector3d& nominal_axis,
                  const Eigen::Vector3d& nominal_x,
                  const Eigen::Vector3d& nominal_y, double position_sigma_mm,
                  double axis_sigma_rad)
      : n(nominal_axis),
        u(nominal_x),
        v(nominal_y),
        position_sigma(position_sigma_mm),
        axis_sigma(axis_sigma_rad) {}

  template <typename T>
  bool operator()(const T* eye_q, const T* eye_t, const T* radius,
                  T* residual) const {
    // R^T x is the rotation by the conjugate quaternion.
    const T conjugate[4] = {eye_q[0], -eye_q[1], -eye_q[2], -eye_q[3]};
    T centre[3];
    omma::QuaternionRotatePoint(conjugate, eye_t, centre);
    const T unit_z[3] = {T(0), T(0), T(1)};
    T axis[3];
    omma::QuaternionRotatePoint(conjugate, unit_z, axis);
    for (int i = 0; i < 3; ++i) {
      residual[i] = (-centre[i] - radius[0] * n[i]) / position_sigma;
    }
    residual[3] =
        (axis[0] * u[0] + axis[1] * u[1] + axis[2] * u[2]) / axis_sigma;
    residual[4] =
        (axis[0] * v[0] + axis[1] * v[1] + axis[2] * v[2]) / axis_sigma;
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& nominal_axis,
                                     const Eigen::Vector3d& nominal_x,
                                     const Eigen::Vector3d& nominal_y,
                                     double position_sigma_mm,
                                     double axis_sigma_rad) {
    return new ceres::AutoDiffCostFunction<ShellPriorError, 5, 4, 3, 1>(
        new ShellPriorError(nominal_axis, nominal_x, nominal_y,
                            position_sigma_mm, axis_sigma_rad));
  }

  Eigen::Vector3d n, u, v;
  double position_sigma;
  double axis_sigma;
};

}  // namespace omma

#endif  // OMMA_CALIB_COST_FUNCTIONS_H_
