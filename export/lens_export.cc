#include "export/lens_export.h"

#include <stdexcept>

namespace omma {

std::string LensModelName(LensModel model) {
  return model == LensModel::kOpenCv5 ? "opencv5" : "opencv12";
}

std::string MrcalLensModelName(LensModel model) {
  return model == LensModel::kOpenCv5 ? "LENSMODEL_OPENCV5"
                                      : "LENSMODEL_OPENCV12";
}

std::string DistortionOrder(LensModel model) {
  return model == LensModel::kOpenCv5 ? "k1 k2 p1 p2 k3"
                                      : "k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4";
}

Eigen::Matrix3d ExportLens::CameraMatrix() const {
  Eigen::Matrix3d k;
  k << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
  return k;
}

LensModel CalibrationLensModel(const Calibration& calibration,
                               const std::vector<int>& eye_ids) {
  for (int id : eye_ids) {
    if (calibration.unit.eye(id).intrinsics.HasUnmodelledTerms()) {
      return LensModel::kOpenCv12;
    }
  }
  return LensModel::kOpenCv5;
}

ExportLens LensForExport(const EyeIntrinsics& intrinsics, LensModel model) {
  if (model == LensModel::kOpenCv5 && intrinsics.HasUnmodelledTerms()) {
    throw std::invalid_argument(
        "lens model opencv5 cannot carry an eye with rational or thin-prism "
        "terms (k4..k6, s1..s4); it needs opencv12");
  }
  ExportLens lens;
  lens.model = model;
  lens.fx = intrinsics.fx();
  lens.fy = intrinsics.fy();
  lens.cx = intrinsics.cx();
  lens.cy = intrinsics.cy();
  for (double c : intrinsics.OpenCvDistortion()) lens.distortion.push_back(c);
  if (model == LensModel::kOpenCv12) {
    // omma keeps the unmodelled terms as k4 k5 k6 s1 s2 s3 s4, which is
    // OpenCV's order after k3.
    for (double c : intrinsics.unmodelled()) lens.distortion.push_back(c);
  }
  return lens;
}

}  // namespace omma
