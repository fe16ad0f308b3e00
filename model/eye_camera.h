// One eye's intrinsics: a lens model (model/lens_models.h) and its
// parameters, in the eye's upright (flipped) sub-image pixels. The maths of
// each model lives in its header under model/lens/; this class holds the
// model chosen at run time (from a file or a flag) and dispatches to it.
#ifndef OMMA_MODEL_EYE_CAMERA_H_
#define OMMA_MODEL_EYE_CAMERA_H_

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "model/lens_models.h"

namespace omma {

class EyeIntrinsics {
 public:
  // The model's parameters in its order (first fx fy cx cy); always
  // model().parameter_count() values.
  using Parameters = std::vector<double>;

  // opencv5 with every parameter zero.
  EyeIntrinsics();
  // Throws std::invalid_argument when `parameters` has not the model's
  // count.
  EyeIntrinsics(LensModelId model, Parameters parameters);
  // Focal length f, principal point (cx, cy) and no distortion, in `model`
  // (its distortion parameters zero).
  static EyeIntrinsics Pinhole(double f, double cx, double cy,
                               LensModelId model = LensModelId());

  LensModelId model() const { return model_; }
  double fx() const { return parameters_[kFx]; }
  double fy() const { return parameters_[kFy]; }
  double cx() const { return parameters_[kCx]; }
  double cy() const { return parameters_[kCy]; }
  const Parameters& parameters() const { return parameters_; }
  // Values may change, the size may not.
  Parameters& mutable_parameters() { return parameters_; }
  // This eye's fx fy cx cy in `model`, its distortion parameters zero (a
  // start for calibrating in that model).
  EyeIntrinsics WithoutDistortion(LensModelId model) const;
  // The parameters after the core (for the OpenCV models, OpenCV's
  // distortion coefficients in its order).
  std::vector<double> Distortion() const;

  // Point in the eye frame (mm) -> pixel; empty where the model cannot
  // image the point (behind a pinhole eye).
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point) const;

  // Pixel -> the unit ray (|ray| = 1) it comes from; empty when no ray
  // reaches it or the model's iteration does not converge (lens_model.h).
  std::optional<Eigen::Vector3d> Unproject(const Eigen::Vector2d& pixel) const;

 private:
  LensModelId model_;
  Parameters parameters_;
};

}  // namespace omma

#endif  // OMMA_MODEL_EYE_CAMERA_H_
