// opencv8: the pinhole with OpenCV's rational distortion, k1 k2 p1 p2 k3
// k4 k5 k6 (cv::CALIB_RATIONAL_MODEL; model/lens/opencv_pinhole.h has the
// formulas).
#ifndef OMMA_MODEL_LENS_OPENCV8_H_
#define OMMA_MODEL_LENS_OPENCV8_H_

#include <array>

#include "model/lens/opencv_pinhole.h"

namespace omma {

struct OpenCv8Lens : OpenCvPinholeLens<8> {
  static constexpr const char* kName = "opencv8";
  static constexpr const char* kDescription =
      "pinhole, rational k1 k2 p1 p2 k3 k4 k5 k6 (CALIB_RATIONAL_MODEL)";
  static constexpr std::array<const char*, kParameterCount> kParameterNames = {
      "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
};

}  // namespace omma

#endif  // OMMA_MODEL_LENS_OPENCV8_H_
