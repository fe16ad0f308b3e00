// The eye of another lens model that images like a given one: every
// parameter of the target model fitted by least squares to the given
// eye's projection of the rays through a grid over its disc. For a target
// that contains the source (OpenCV's 5, 8 and 12 coefficients nest) the
// answer is the source itself, zero padded; otherwise it is the closest
// eye the model has (e.g. opencv5's tangential terms have no
// counterpart in a Kannala-Brandt fisheye).
#ifndef OMMA_MODEL_LENS_FIT_H_
#define OMMA_MODEL_LENS_FIT_H_

#include <Eigen/Core>

#include "model/eye_camera.h"
#include "model/lens_models.h"

namespace omma {

struct LensFit {
  EyeIntrinsics intrinsics;
  // Over the fit's rays: RMS and largest |fitted(ray) - source(ray)| (px).
  double rms_px = 0.0;
  double max_px = 0.0;
};

// Over the disc of `radius_px` around `centre_px` (upright pixels; a 6 px
// grid and 360 rim points), by Levenberg-Marquardt (ceres::TinySolver, the
// header-only dense solver, with autodiff Jacobians). Throws
// std::invalid_argument when the source eye cannot unproject its disc.
LensFit FitLensModel(const EyeIntrinsics& source, LensModelId target,
                     const Eigen::Vector2d& centre_px, double radius_px);

}  // namespace omma

#endif  // OMMA_MODEL_LENS_FIT_H_
