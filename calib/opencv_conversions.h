// Conversions between omma's model types and OpenCV's calibration types,
// shared by the zhang-pairs baseline and the global initialisation.
#ifndef OMMA_CALIB_OPENCV_CONVERSIONS_H_
#define OMMA_CALIB_OPENCV_CONVERSIONS_H_

#include <opencv2/core.hpp>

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

// k1 k2 p1 p2 k3 as a 1 x 5 CV_64F row.
inline cv::Mat DistortionVector(const EyeIntrinsics& intrinsics) {
  const std::array<double, 5> d = intrinsics.OpenCvDistortion();
  return (cv::Mat_<double>(1, 5) << d[0], d[1], d[2], d[3], d[4]);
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
