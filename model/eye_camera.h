// One eye: a pinhole with Brown-Conrady distortion in OpenCV's order and
// formulas, in the eye's upright (flipped) sub-image pixels.
//
// Estimated parameters (the layout of every intrinsics parameter block):
//   [fx, fy, cx, cy, k1, k2, p1, p2, k3]
// Unmodelled terms, used only by the simulator's true eyes (zero in every
// estimate), also OpenCV's: rational k4 k5 k6 and thin prism s1 s2 s3 s4:
//   [k4, k5, k6, s1, s2, s3, s4]
//
// With x = X/Z, y = Y/Z, r2 = x^2 + y^2:
//   radial = (1 + k1 r2 + k2 r2^2 + k3 r2^3) / (1 + k4 r2 + k5 r2^2 + k6 r2^3)
//   xd = x radial + 2 p1 x y + p2 (r2 + 2 x^2) + s1 r2 + s2 r2^2
//   yd = y radial + p1 (r2 + 2 y^2) + 2 p2 x y + s3 r2 + s4 r2^2
//   u = fx xd + cx,  v = fy yd + cy.
#ifndef OMMA_MODEL_EYE_CAMERA_H_
#define OMMA_MODEL_EYE_CAMERA_H_

#include <Eigen/Core>
#include <array>
#include <optional>

namespace omma {

constexpr int kIntrinsicParameterCount = 9;
constexpr int kUnmodelledParameterCount = 7;

enum IntrinsicIndex { kFx = 0, kFy, kCx, kCy, kK1, kK2, kP1, kP2, kK3 };

// Normalised undistorted (x, y) -> normalised distorted (xd, yd).
// `unmodelled` may be null (all zero).
template <typename T>
void Distort(const T* intrinsics, const T* unmodelled, const T& x, const T& y,
             T* xd, T* yd) {
  const T& k1 = intrinsics[kK1];
  const T& k2 = intrinsics[kK2];
  const T& p1 = intrinsics[kP1];
  const T& p2 = intrinsics[kP2];
  const T& k3 = intrinsics[kK3];
  const T x2 = x * x;
  const T y2 = y * y;
  const T xy = x * y;
  const T r2 = x2 + y2;
  const T r4 = r2 * r2;
  const T r6 = r4 * r2;
  T radial = T(1) + k1 * r2 + k2 * r4 + k3 * r6;
  *xd = T(2) * p1 * xy + p2 * (r2 + T(2) * x2);
  *yd = p1 * (r2 + T(2) * y2) + T(2) * p2 * xy;
  if (unmodelled != nullptr) {
    radial /=
        T(1) + unmodelled[0] * r2 + unmodelled[1] * r4 + unmodelled[2] * r6;
    *xd += unmodelled[3] * r2 + unmodelled[4] * r4;
    *yd += unmodelled[5] * r2 + unmodelled[6] * r4;
  }
  *xd += x * radial;
  *yd += y * radial;
}

// Point in the eye frame (mm) -> pixel, for a point the caller knows to
// lie in front of the eye (Z > 0): no check, no branch, so loops over
// many points vectorise.
template <typename T>
void ProjectInFront(const T* intrinsics, const T* unmodelled,
                    const T point_in_eye[3], T pixel[2]) {
  const T x = point_in_eye[0] / point_in_eye[2];
  const T y = point_in_eye[1] / point_in_eye[2];
  T xd, yd;
  Distort(intrinsics, unmodelled, x, y, &xd, &yd);
  pixel[0] = intrinsics[kFx] * xd + intrinsics[kCx];
  pixel[1] = intrinsics[kFy] * yd + intrinsics[kCy];
}

// Point in the eye frame (mm) -> pixel. Returns false, leaving `pixel`
// untouched, for points not in front of the eye (Z <= 0).
template <typename T>
bool ProjectToPixel(const T* intrinsics, const T* unmodelled,
                    const T point_in_eye[3], T pixel[2]) {
  if (!(point_in_eye[2] > T(0))) return false;
  ProjectInFront(intrinsics, unmodelled, point_in_eye, pixel);
  return true;
}

class EyeIntrinsics {
 public:
  using Parameters = std::array<double, kIntrinsicParameterCount>;
  using Unmodelled = std::array<double, kUnmodelledParameterCount>;

  EyeIntrinsics() : parameters_{}, unmodelled_{} {}
  explicit EyeIntrinsics(const Parameters& parameters,
                         const Unmodelled& unmodelled = Unmodelled{})
      : parameters_(parameters), unmodelled_(unmodelled) {}
  static EyeIntrinsics Pinhole(double f, double cx, double cy);

  double fx() const { return parameters_[kFx]; }
  double fy() const { return parameters_[kFy]; }
  double cx() const { return parameters_[kCx]; }
  double cy() const { return parameters_[kCy]; }
  const Parameters& parameters() const { return parameters_; }
  Parameters& mutable_parameters() { return parameters_; }
  const Unmodelled& unmodelled() const { return unmodelled_; }
  Unmodelled& mutable_unmodelled() { return unmodelled_; }
  bool HasUnmodelledTerms() const;

  // The five distortion coefficients in OpenCV's order k1 k2 p1 p2 k3.
  std::array<double, 5> OpenCvDistortion() const;

  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point) const;

  // Pixel -> ray direction with z = 1 (normalised undistorted coordinates),
  // by Newton iteration on Distort(); empty when it does not converge to
  // 1e-12 in normalised units (about 1e-9 px) within 50 steps.
  std::optional<Eigen::Vector3d> Unproject(const Eigen::Vector2d& pixel) const;

 private:
  Parameters parameters_;
  Unmodelled unmodelled_;
};

}  // namespace omma

#endif  // OMMA_MODEL_EYE_CAMERA_H_
