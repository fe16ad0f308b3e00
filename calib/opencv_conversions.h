// Conversions between omma's model types and OpenCV's calibration types,
// shared by the zhang-pairs baseline and the global initialisation.
#ifndef OMMA_CALIB_OPENCV_CONVERSIONS_H_
#define OMMA_CALIB_OPENCV_CONVERSIONS_H_

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "model/eye_camera.h"
#include "model/pose.h"

namespace omma {

inline cv::Matx33d CameraMatrix(const EyeIntrinsics& intrinsics) {
  return {intrinsics.fx(),
          0.0,
          intrinsics.cx(),
          0.0,
          intrinsics.fy(),
          intrinsics.cy(),
          0.0,
          0.0,
          1.0};
}

// The distortion coefficients of an eye whose model has an OpenCV
// counterpart (model/lens/lens_model.h: the parameters after the core) as
// a 1 x N CV_64F row.
inline cv::Mat DistortionVector(const EyeIntrinsics& intrinsics) {
  const std::vector<double> d = intrinsics.Distortion();
  return cv::Mat(d, true).reshape(1, 1);
}

// cv::calibrateCamera's flags that select the distortion terms of an
// OpenCV pinhole model with `coefficients` coefficients (5, 8 or 12).
inline int PinholeDistortionFlags(int coefficients) {
  int flags = 0;
  if (coefficients >= 8) flags |= cv::CALIB_RATIONAL_MODEL;
  if (coefficients >= 12) flags |= cv::CALIB_THIN_PRISM_MODEL;
  return flags;
}

// The intrinsics of `model` from OpenCV's camera matrix and distortion
// coefficients (the model's own count).
inline EyeIntrinsics IntrinsicsFromCv(LensModelId model, const cv::Matx33d& k,
                                      const cv::Mat& distortion) {
  EyeIntrinsics::Parameters p(model.parameter_count(), 0.0);
  p[kFx] = k(0, 0);
  p[kFy] = k(1, 1);
  p[kCx] = k(0, 2);
  p[kCy] = k(1, 2);
  const cv::Mat d = distortion.reshape(1, 1);
  for (int i = kCoreParameterCount; i < model.parameter_count(); ++i) {
    p[i] = d.at<double>(0, i - kCoreParameterCount);
  }
  return EyeIntrinsics(model, p);
}

// OpenCV's rvec, tvec (CV_64F, 3 elements each) as b_from_a.
inline Pose PoseFromCv(const cv::Mat& rvec, const cv::Mat& tvec) {
  return Pose::FromRotationVector(
      Eigen::Vector3d(rvec.at<double>(0), rvec.at<double>(1),
                      rvec.at<double>(2)),
      Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1),
                      tvec.at<double>(2)));
}

}  // namespace omma

#endif  // OMMA_CALIB_OPENCV_CONVERSIONS_H_
