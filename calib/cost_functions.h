// Ceres cost functors of the global bundle adjustment. Each is a thin
// wrapper around the model's templated maths (model/lens/, pose.h,
// board.h); none copies it.
#ifndef OMMA_CALIB_COST_FUNCTIONS_H_
#define OMMA_CALIB_COST_FUNCTIONS_H_

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>

#include <Eigen/Core>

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

// The cost function of CornerReprojectionError for the model `lens`: the
// one run-time dispatch to the compile-time block sizes autodiff needs.
inline ceres::CostFunction* CreateCornerReprojectionError(
    LensModelId lens, const Eigen::Vector2d& observed,
    const Eigen::Vector3d& board_point, double width_mm, double height_mm,
    double sigma_px) {
  return VisitLensModel(lens, [&](auto model) -> ceres::CostFunction* {
    using Model = decltype(model);
    using Functor = CornerReprojectionError<Model>;
    return new ceres::AutoDiffCostFunction<Functor, 2, Model::kParameterCount,
                                           4, 3, 7, 2>(
        new Functor(observed, board_point, width_mm, height_mm, sigma_px));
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
    QuaternionRotatePoint(conjugate, eye_t, centre);
    const T unit_z[3] = {T(0), T(0), T(1)};
    T axis[3];
    QuaternionRotatePoint(conjugate, unit_z, axis);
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
