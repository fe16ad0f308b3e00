// What every lens model of omma is, and the conventions they share.
//
// A lens model maps a point in the eye frame (x right, y down, z along the
// optical axis, mm) to a pixel of the eye's upright sub-image, and a pixel
// back to the unit ray it comes from. Each model is one small class with
// only static members, in its own header under model/lens/, registered in
// model/lens_models.h (the one list of models):
//
//   static constexpr const char* kName;         // "opencv5", in files, flags
//   static constexpr const char* kDescription;  // one line for --help, docs
//   static constexpr int kParameterCount;
//   static constexpr std::array<const char*, kParameterCount> kParameterNames;
//   static constexpr OpenCvCounterpart kOpenCv;  // see below
//   template <typename T>                        // double or ceres::Jet
//   static bool Project(const T* parameters, const T point[3], T pixel[2]);
//   static bool Unproject(const double* parameters, const double pixel[2],
//                         double ray[3]);      // |ray| = 1
//
// Project returns false for a point the model cannot image (behind a
// pinhole eye), and `pixel` then means nothing (a model may write it, to
// stay free of branches); Unproject returns false when no ray reaches the
// pixel or its iteration does not converge. Every model is written once,
// in templated form, so that Ceres' automatic differentiation, the
// simulator and every measurement use the same maths.
//
// Every model starts with the same four "core" parameters, fx fy cx cy
// (pixels): the focal lengths and the principal point, so that code that
// needs only a pinhole (initial guesses, plots, exports' camera matrices)
// reads them the same way whatever the model.
#ifndef OMMA_MODEL_LENS_LENS_MODEL_H_
#define OMMA_MODEL_LENS_LENS_MODEL_H_

namespace omma {

// The core parameters, first in every model.
enum CoreParameterIndex { kFx = 0, kFy, kCx, kCy };
constexpr int kCoreParameterCount = 4;

// How OpenCV (and the formats that follow it) call the same model, so that
// calib/ can run OpenCV's calibration on it and export/ can write it:
//   kPinhole: cv::calibrateCamera / cv::projectPoints with the model's
//     `coefficients` distortion coefficients in OpenCV's order, which are
//     exactly the model's parameters after the core;
//   kFisheye: cv::fisheye (equidistant Kannala-Brandt), D = the parameters
//     after the core;
//   kNone: OpenCV has no such model.
struct OpenCvCounterpart {
  enum Family { kNone, kPinhole, kFisheye };
  Family family = kNone;
  int coefficients = 0;
};

}  // namespace omma

#endif  // OMMA_MODEL_LENS_LENS_MODEL_H_
