// opencv12: the pinhole with OpenCV's rational and thin-prism distortion,
// k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4 (cv::CALIB_RATIONAL_MODEL |
// cv::CALIB_THIN_PRISM_MODEL; model/lens/opencv_pinhole.h has the
// formulas).
#ifndef OMMA_MODEL_LENS_OPENCV12_H_
#define OMMA_MODEL_LENS_OPENCV12_H_

#include <array>

#include "model/lens/opencv_pinhole.h"

namespace omma {

struct OpenCv12Lens : OpenCvPinholeLens<12> {
  static constexpr const char* kName = "opencv12";
  static constexpr const char* kDescription =
      "pinhole, rational and thin prism k1 k2 p1 p2 k3 k4 k5 k6 s1 s2 s3 s4 "
      "(CALIB_RATIONAL_MODEL | CALIB_THIN_PRISM_MODEL)";
  static constexpr std::array<const char*, kParameterCount> kParameterNames = {
      "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2",
      "k3", "k4", "k5", "k6", "s1", "s2", "s3", "s4"};
};

}  // namespace omma

#endif  // OMMA_MODEL_LENS_OPENCV12_H_
