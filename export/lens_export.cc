#include "export/lens_export.h"

#include <stdexcept>

namespace omma {
namespace {

// True when an eye of model `eye` is exactly an eye of model `carrier`
// (the same model, or OpenCV pinhole models with no more coefficients).
bool Carries(LensModelId carrier, LensModelId eye) {
  if (carrier == eye) return true;
  const OpenCvCounterpart c = carrier.opencv();
  const OpenCvCounterpart e = eye.opencv();
  return c.family == OpenCvCounterpart::kPinhole && c.family == e.family &&
         e.coefficients <= c.coefficients;
}

}  // namespace

std::string MrcalLensModelName(LensModelId model) {
  if (model.opencv().family != OpenCvCounterpart::kPinhole) {
    throw std::invalid_argument(
        std::string("mrcal has no lens model for omma's ") + model.name() +
        " (" + model.description() + "); export it as opencv");
  }
  return "LENSMODEL_OPENCV" + std::to_string(model.opencv().coefficients);
}

std::string DistortionOrder(LensModelId model) {
  return model.DistortionNames();
}

Eigen::Matrix3d ExportLens::CameraMatrix() const {
  Eigen::Matrix3d k;
  k << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
  return k;
}

LensModelId CalibrationLensModel(const Calibration& calibration,
                                 const std::vector<int>& eye_ids) {
  if (eye_ids.empty()) return LensModelId();
  LensModelId model = calibration.unit.eye(eye_ids.front()).intrinsics.model();
  for (int id : eye_ids) {
    const LensModelId eye = calibration.unit.eye(id).intrinsics.model();
    if (Carries(model, eye)) continue;
    if (!Carries(eye, model)) {
      throw std::invalid_argument(
          std::string("the exported eyes have lens models ") + model.name() +
          " and " + eye.name() + " (eye " + std::to_string(id) +
          "), which no one model carries");
    }
    model = eye;
  }
  return model;
}

ExportLens LensForExport(const EyeIntrinsics& intrinsics, LensModelId model) {
  if (!Carries(model, intrinsics.model())) {
    throw std::invalid_argument(std::string("lens model ") + model.name() +
                                " cannot carry an eye of lens model " +
                                intrinsics.model().name());
  }
  ExportLens lens;
  lens.model = model;
  lens.fx = intrinsics.fx();
  lens.fy = intrinsics.fy();
  lens.cx = intrinsics.cx();
  lens.cy = intrinsics.cy();
  lens.distortion = intrinsics.Distortion();
  lens.distortion.resize(model.parameter_count() - kCoreParameterCount, 0.0);
  return lens;
}

}  // namespace omma
