// opencv5: the pinhole with Brown-Conrady distortion k1 k2 p1 p2 k3,
// OpenCV's default model (model/lens/opencv_pinhole.h has the formulas).
// The model of every file without a "lens_model" key.
#ifndef OMMA_MODEL_LENS_OPENCV5_H_
#define OMMA_MODEL_LENS_OPENCV5_H_

#include <array>

#include "model/lens/opencv_pinhole.h"

namespace omma {

struct OpenCv5Lens : OpenCvPinholeLens<5> {
  static constexpr const char* kName = "opencv5";
  static constexpr const char* kDescription =
      "pinhole, Brown-Conrady k1 k2 p1 p2 k3 (OpenCV's default)";
  static constexpr std::array<const char*, kParameterCount> kParameterNames = {
      "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"};
};

}  // namespace omma

#endif  // OMMA_MODEL_LENS_OPENCV5_H_
