// kb4: the equidistant Kannala-Brandt fisheye with four terms, the model of
// OpenCV's fisheye module (cv::fisheye, no skew) and of Kalibr's
// "equidistant" distortion.
//
// Parameters: fx fy cx cy k1 k2 k3 k4. For a point (X, Y, Z) at the angle
// theta = atan2(sqrt(X^2 + Y^2), Z) from the optical axis:
//   theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8)
//   (xd, yd) = theta_d / sqrt(X^2 + Y^2) * (X, Y)
//   u = fx xd + cx,  v = fy yd + cy.
// Unlike the pinhole models it images rays at and beyond 90 degrees; a
// point exactly behind the eye (on the negative axis) and the origin have
// no image.
#ifndef OMMA_MODEL_LENS_KB4_H_
#define OMMA_MODEL_LENS_KB4_H_

#include <array>
#include <cmath>

#include "model/lens/lens_model.h"

namespace omma {

struct Kb4Lens {
  static constexpr const char* kName = "kb4";
  static constexpr const char* kDescription =
      "fisheye, equidistant Kannala-Brandt k1 k2 k3 k4 (cv::fisheye)";
  static constexpr int kParameterCount = kCoreParameterCount + 4;
  static constexpr std::array<const char*, kParameterCount> kParameterNames = {
      "fx", "fy", "cx", "cy", "k1", "k2", "k3", "k4"};
  static constexpr OpenCvCounterpart kOpenCv = {OpenCvCounterpart::kFisheye, 4};
  enum Index { kK1 = kCoreParameterCount, kK2, kK3, kK4 };

  // theta_d(theta) and its derivative.
  template <typename T>
  static T DistortedAngle(const T* p, const T& theta) {
    const T t2 = theta * theta;
    return theta *
           (T(1) + t2 * (p[kK1] + t2 * (p[kK2] + t2 * (p[kK3] + t2 * p[kK4]))));
  }
  static double DistortedAngleSlope(const double* p, double theta) {
    const double t2 = theta * theta;
    return 1.0 +
           t2 * (3.0 * p[kK1] +
                 t2 * (5.0 * p[kK2] + t2 * (7.0 * p[kK3] + t2 * 9.0 * p[kK4])));
  }

  template <typename T>
  static bool Project(const T* p, const T point[3], T pixel[2]) {
    using std::atan2;
    using std::sqrt;
    const T r2 = point[0] * point[0] + point[1] * point[1];
    T xd, yd;
    // Near the axis theta_d / r -> 1 / Z (the k terms vanish as theta^3):
    // the limit, which also keeps the derivatives finite there.
    if (r2 <= T(kAxisRatio2) * point[2] * point[2]) {
      if (!(point[2] > T(0))) return false;
      xd = point[0] / point[2];
      yd = point[1] / point[2];
    } else {
      const T r = sqrt(r2);
      const T scale = DistortedAngle(p, atan2(r, point[2])) / r;
      xd = point[0] * scale;
      yd = point[1] * scale;
    }
    pixel[0] = p[kFx] * xd + p[kCx];
    pixel[1] = p[kFy] * yd + p[kCy];
    return true;
  }

  // theta from theta_d by Newton's method (theta_d is monotonic where the
  // lens images); false where its slope is not positive, beyond 180
  // degrees, or without convergence to 1e-14 rad within 50 steps.
  static bool Unproject(const double* p, const double pixel[2], double ray[3]) {
    const double xd = (pixel[0] - p[kCx]) / p[kFx];
    const double yd = (pixel[1] - p[kCy]) / p[kFy];
    const double theta_d = std::sqrt(xd * xd + yd * yd);
    if (theta_d < 1e-300) {
      ray[0] = 0.0;
      ray[1] = 0.0;
      ray[2] = 1.0;
      return true;
    }
    double theta = theta_d;
    constexpr int kMaxIterations = 50;
    for (int iteration = 0;; ++iteration) {
      if (iteration == kMaxIterations) return false;
      const double slope = DistortedAngleSlope(p, theta);
      if (!(slope > 0)) return false;
      const double step = (DistortedAngle(p, theta) - theta_d) / slope;
      theta -= step;
      if (!(theta >= 0 && theta < M_PI)) return false;
      if (std::abs(step) < 1e-14) break;
    }
    const double s = std::sin(theta) / theta_d;
    ray[0] = xd * s;
    ray[1] = yd * s;
    ray[2] = std::cos(theta);
    return true;
  }

 private:
  // (r / Z)^2 below which the on-axis limit is used: 1e-20, a 1e-10 rad
  // angle, where the omitted theta^2 / 3 terms are below 1e-20.
  static constexpr double kAxisRatio2 = 1e-20;
};

}  // namespace omma

#endif  // OMMA_MODEL_LENS_KB4_H_
