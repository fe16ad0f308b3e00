// The one place that says which lens model an export carries, what the
// model is called in each format, and its parameters in the order the
// formats expect. Every writer in export/ takes the lens from here; the
// models themselves (and their OpenCV counterparts) are omma's registered
// lens models (model/lens_models.h), so a new model needs nothing here:
// each format carries it when its OpenCV counterpart says how, or refuses
// it by name.
#ifndef OMMA_EXPORT_LENS_EXPORT_H_
#define OMMA_EXPORT_LENS_EXPORT_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "model/calibration.h"
#include "model/eye_camera.h"
#include "model/lens_models.h"

namespace omma {

// mrcal's name of the model: "LENSMODEL_OPENCV5", "LENSMODEL_OPENCV8",
// "LENSMODEL_OPENCV12" for the OpenCV pinhole models (mrcal's OPENCVn are
// OpenCV's formulas and order). Throws std::invalid_argument for a model
// mrcal has no counterpart of.
std::string MrcalLensModelName(LensModelId model);
// The distortion coefficients' names in order, e.g. "k1 k2 p1 p2 k3".
std::string DistortionOrder(LensModelId model);

// One eye's lens as the formats write it: the core fx fy cx cy and the
// distortion coefficients in the model's (for the OpenCV models OpenCV's)
// order, in the eye's upright sub-image pixels.
struct ExportLens {
  LensModelId model;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  std::vector<double> distortion;

  Eigen::Matrix3d CameraMatrix() const;  // [fx 0 cx; 0 fy cy; 0 0 1]
};

// The model that carries every exported eye of `calibration`, one per
// export so that a file never mixes models: the eyes' model when they
// share one; for eyes of OpenCV pinhole models of different sizes, the
// largest (OpenCV's 5, 8 and 12 coefficients nest: the others are padded
// with zeros). Throws std::invalid_argument for eyes no one model carries.
LensModelId CalibrationLensModel(const Calibration& calibration,
                                 const std::vector<int>& eye_ids);

// `intrinsics` as `model` (an OpenCV pinhole eye padded with zeros to a
// larger OpenCV pinhole model). Throws std::invalid_argument when the
// model cannot carry the eye.
ExportLens LensForExport(const EyeIntrinsics& intrinsics, LensModelId model);

}  // namespace omma

#endif  // OMMA_EXPORT_LENS_EXPORT_H_
