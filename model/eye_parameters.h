// The parameters of one eye in which omma states every uncertainty (the
// calibration's covariances, their propagation into triangulated points):
//   theta = [intrinsics (the eye's lens model, its order), w (3), c (3)]
// about the eye's estimate:
//   intrinsics   added to the model's parameters;
//   w            a rotation vector (rad) in the rig frame:
//                rig_from_eye -> exp(w) * rig_from_eye;
//   c            the eye's optical centre in the rig frame (mm), added.
// This is the one definition: the layout (EyeParameterLayout), a step
// along one parameter (StepEyeParameter, for numerical derivatives) and
// the Jacobian from a solver's pose perturbation (EyePoseJacobian, for the
// bundle adjustment's covariance).
#ifndef OMMA_MODEL_EYE_PARAMETERS_H_
#define OMMA_MODEL_EYE_PARAMETERS_H_

#include <Eigen/Core>

#include "model/camera_unit.h"
#include "model/lens_models.h"
#include "model/pose.h"

namespace omma {

class EyeParameterLayout {
 public:
  explicit EyeParameterLayout(LensModelId model)
      : intrinsics_(model.parameter_count()) {}
  static EyeParameterLayout WithIntrinsics(int intrinsic_count) {
    return EyeParameterLayout(intrinsic_count);
  }

  int intrinsic_count() const { return intrinsics_; }
  int rotation() const { return intrinsics_; }      // first index of w
  int position() const { return intrinsics_ + 3; }  // first index of c
  int dimension() const { return intrinsics_ + 6; }

 private:
  explicit EyeParameterLayout(int intrinsic_count)
      : intrinsics_(intrinsic_count) {}
  int intrinsics_;
};

// `eye` moved by `step` along parameter k of theta (its layout's order).
Eye StepEyeParameter(const Eye& eye, int k, double step);

// d(w, c) / d(phi, dt) at eye_from_rig = (R, t), for the perturbation
// R -> exp(phi) R (phi a rotation vector in the eye frame) and t -> t + dt,
// the form of a solver's pose update. From rig_from_eye = R^T and
// c = -R^T t:
//   w = -R^T phi,   dc = -R^T [t]x phi - R^T dt,
// so the 6 x 6 matrix is [[-R^T, 0], [-R^T [t]x, -R^T]].
Eigen::Matrix<double, 6, 6> EyePoseJacobian(const Pose& eye_from_rig);

}  // namespace omma

#endif  // OMMA_MODEL_EYE_PARAMETERS_H_
