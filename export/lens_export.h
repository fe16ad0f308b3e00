// The one place that says which lens model an eye is exported as, what
// the model is called in each format, and its parameters in the order the
// formats expect. Every writer in export/ takes the lens from here, so a
// new omma lens model is added here once and every format either carries
// it or refuses it.
#ifndef OMMA_EXPORT_LENS_EXPORT_H_
#define OMMA_EXPORT_LENS_EXPORT_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/calibration.h"
#include "model/eye_camera.h"

namespace omma {

// The lens models omma's eyes have today (model/eye_camera.h), both
// OpenCV's pinhole with its distortion in OpenCV's formulas and order:
enum class LensModel {
  // k1 k2 p1 p2 k3: Brown-Conrady, every estimate.
  kOpenCv5,
  // k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4: with OpenCV's rational and
  // thin-prism terms, which only simulated true eyes carry ("unmodelled").
  kOpenCv12,
};

// "opencv5", "opencv12": the name in omma's exports.
std::string LensModelName(LensModel model);
// mrcal's name of the same model, "LENSMODEL_OPENCV5" / "LENSMODEL_OPENCV12".
std::string MrcalLensModelName(LensModel model);
// The distortion coefficients' names in order, e.g. "k1 k2 p1 p2 k3".
std::string DistortionOrder(LensModel model);

// One eye's lens as the formats write it: u = fx xd + cx, v = fy yd + cy
// with (xd, yd) the distorted normalised coordinates (eye_camera.h), in the
// eye's upright sub-image pixels.
struct ExportLens {
  LensModel model = LensModel::kOpenCv5;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  std::vector<double> distortion;  // OpenCV's order, 5 or 12 values

  Eigen::Matrix3d CameraMatrix() const;  // [fx 0 cx; 0 fy cy; 0 0 1]
};

// The model that carries every exported eye of `calibration`: opencv12 when
// any eye has unmodelled terms, else opencv5. One model per export, so a
// file never mixes models.
LensModel CalibrationLensModel(const Calibration& calibration,
                               const std::vector<int>& eye_ids);

// `intrinsics` as `model` (opencv12 pads an opencv5 eye with zeros).
// Throws std::invalid_argument when the model cannot carry the eye
// (opencv5 for an eye with unmodelled terms).
ExportLens LensForExport(const EyeIntrinsics& intrinsics, LensModel model);

}  // namespace omma

#endif  // OMMA_EXPORT_LENS_EXPORT_H_
