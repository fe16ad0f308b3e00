// OpenCV's pinhole camera with its distortion (the formulas and the
// coefficient order of cv::projectPoints), for the first 5, 8 or 12
// coefficients; the models opencv5, opencv8 and opencv12 are this class
// with their names (model/lens/opencv*.h).
//
// Parameters: fx fy cx cy, then OpenCV's coefficients in its order
//   k1 k2 p1 p2 k3 | k4 k5 k6 (rational) | s1 s2 s3 s4 (thin prism).
// With x = X/Z, y = Y/Z, r2 = x^2 + y^2:
//   radial = (1 + k1 r2 + k2 r2^2 + k3 r2^3) / (1 + k4 r2 + k5 r2^2 + k6 r2^3)
//   xd = x radial + 2 p1 x y + p2 (r2 + 2 x^2) + s1 r2 + s2 r2^2
//   yd = y radial + p1 (r2 + 2 y^2) + 2 p2 x y + s3 r2 + s4 r2^2
//   u = fx xd + cx,  v = fy yd + cy,
// the terms a model does not have being zero. Defined for Z > 0 only.
#ifndef OMMA_MODEL_LENS_OPENCV_PINHOLE_H_
#define OMMA_MODEL_LENS_OPENCV_PINHOLE_H_

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>

#include "model/lens/lens_model.h"

namespace omma {

// Index of each OpenCV coefficient in the parameters of every model of
// this family (kK4 and later exist from opencv8, kS1 and later from
// opencv12).
enum OpenCvParameterIndex {
  kK1 = kCoreParameterCount,
  kK2,
  kP1,
  kP2,
  kK3,
  kK4,
  kK5,
  kK6,
  kS1,
  kS2,
  kS3,
  kS4
};

template <int kCoefficients>
struct OpenCvPinholeLens {
  static_assert(kCoefficients == 5 || kCoefficients == 8 || kCoefficients == 12,
                "OpenCV's pinhole distortion with 5, 8 or 12 coefficients");
  static constexpr int kParameterCount = kCoreParameterCount + kCoefficients;
  static constexpr OpenCvCounterpart kOpenCv = {OpenCvCounterpart::kPinhole,
                                                kCoefficients};
  static constexpr bool kRational = kCoefficients >= 8;
  static constexpr bool kThinPrism = kCoefficients >= 12;

  // Normalised undistorted (x, y) -> normalised distorted (xd, yd).
  template <typename T>
  static void Distort(const T* p, const T& x, const T& y, T* xd, T* yd) {
    const T x2 = x * x;
    const T y2 = y * y;
    const T xy = x * y;
    const T r2 = x2 + y2;
    const T r4 = r2 * r2;
    const T r6 = r4 * r2;
    T radial = T(1) + p[kK1] * r2 + p[kK2] * r4 + p[kK3] * r6;
    *xd = T(2) * p[kP1] * xy + p[kP2] * (r2 + T(2) * x2);
    *yd = p[kP1] * (r2 + T(2) * y2) + T(2) * p[kP2] * xy;
    if constexpr (kRational) {
      radial /= T(1) + p[kK4] * r2 + p[kK5] * r4 + p[kK6] * r6;
    }
    if constexpr (kThinPrism) {
      *xd += p[kS1] * r2 + p[kS2] * r4;
      *yd += p[kS3] * r2 + p[kS4] * r4;
    }
    *xd += x * radial;
    *yd += y * radial;
  }

  template <typename T>
  static bool Project(const T* p, const T point[3], T pixel[2]) {
    // Without a branch, so that a loop of projections vectorises.
    const T x = point[0] / point[2];
    const T y = point[1] / point[2];
    T xd, yd;
    Distort(p, x, y, &xd, &yd);
    pixel[0] = p[kFx] * xd + p[kCx];
    pixel[1] = p[kFy] * yd + p[kCy];
    return point[2] > T(0);
  }

  // Newton iteration on Distort() from the distorted point, with a
  // central-difference Jacobian; false when it does not converge to 1e-12
  // in normalised units (about 1e-9 px) within 50 steps.
  static bool Unproject(const double* p, const double pixel[2], double ray[3]) {
    const Eigen::Vector2d target((pixel[0] - p[kCx]) / p[kFx],
                                 (pixel[1] - p[kCy]) / p[kFy]);
    const auto distort = [&](const Eigen::Vector2d& u) {
      Eigen::Vector2d d;
      Distort(p, u.x(), u.y(), &d.x(), &d.y());
      return d;
    };
    constexpr double kTolerance = 1e-12;
    constexpr double kStep = 1e-7;  // central differences: error ~ kStep^2
    constexpr int kMaxIterations = 50;
    Eigen::Vector2d estimate = target;
    for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
      const Eigen::Vector2d residual = distort(estimate) - target;
      if (residual.norm() < kTolerance) {
        const double norm = std::sqrt(estimate.squaredNorm() + 1.0);
        ray[0] = estimate.x() / norm;
        ray[1] = estimate.y() / norm;
        ray[2] = 1.0 / norm;
        return true;
      }
      Eigen::Matrix2d jacobian;
      for (int j = 0; j < 2; ++j) {
        Eigen::Vector2d step = Eigen::Vector2d::Zero();
        step[j] = kStep;
        jacobian.col(j) =
            (distort(estimate + step) - distort(estimate - step)) / (2 * kStep);
      }
      const Eigen::FullPivLU<Eigen::Matrix2d> lu(jacobian);
      if (!lu.isInvertible()) return false;
      estimate -= lu.solve(residual);
    }
    return false;
  }
};

}  // namespace omma

#endif  // OMMA_MODEL_LENS_OPENCV_PINHOLE_H_
