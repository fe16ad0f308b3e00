// The rig's viewing sphere as one image (the paper's reconstructed image,
// Fig. 12b) and the eyes' sub-images on it.
//
// Projection: azimuthal equidistant about the rig's +z axis. Panorama
// pixel (u, v) (OpenCV convention, centre of the first pixel at 0, 0) has
// the direction
//   theta = pixel_angle * |(u, v) - (c, c)|,   phi = atan2(v - c, u - c),
//   d = (sin theta cos phi, sin theta sin phi, cos theta)   (rig frame),
// c = (size - 1) / 2: u runs along rig x and v along rig y, as in the
// centre eye's upright image, so the panorama looks like one wide-angle
// upright image of the scene. pixel_angle is the eyes' angular resolution,
// 1 / (mean focal length in px), so a panorama pixel is about an eye pixel.
//
// Cells: every direction belongs to the eye whose view centre (the rig
// direction of its sub-image disc centre, rotation only) is nearest, the
// reference eye n2 of the paper's measurement unit ("the sampled pixels
// are near the centres of the sub-images"); pixels outside that eye's disc
// belong to none. A panorama pixel samples its eye at infinity: at the
// upright pixel x2 = project(eye_from_rig rotation * d), so the mapping
// does not depend on the depth (the eyes' 68 mm offsets from the rig's
// origin show as parallax at the cells' edges for near objects, which the
// depth-aware blend of the reconstructed image removes).
#ifndef OMMA_MEASURE_PANORAMA_H_
#define OMMA_MEASURE_PANORAMA_H_

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "model/calibration.h"
#include "model/camera_unit.h"
#include "model/lens_models.h"

namespace omma {

struct PanoramaGeometry {
  double pixel_angle_rad = 0.0;
  int size = 0;  // square side, px

  double Centre() const { return 0.5 * (size - 1); }
  Eigen::Vector3d Direction(double u, double v) const;
  // The panorama pixel of a direction (any length, not the origin).
  Eigen::Vector2d Pixel(const Eigen::Vector3d& direction) const;
};

// One eye's geometry in the calibration, float copies for the inner loops.
struct EyeGeometry {
  int id = 0;
  bool calibrated = false;
  Eigen::Matrix3d rig_from_eye = Eigen::Matrix3d::Identity();  // rotation
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // optical centre, rig
  Eigen::Vector3d view_centre = Eigen::Vector3d::UnitZ();  // unit, rig
  double view_radius_rad = 0.0;  // angle from view centre to the disc edge
  // The eye's lens model and its parameters (fx fy cx cy first), and the
  // parameters as floats for the depth map's inner loop.
  LensModelId lens_model;
  std::vector<double> intrinsics;
  std::vector<float> intrinsics_f;
  Eigen::Vector2d disc_centre = Eigen::Vector2d::Zero();  // upright px
  double disc_radius = 0.0;
  int window_size = 0;
};

// Unit rays (eye frame) of every upright pixel of an eye's window: exact
// unprojections (EyeIntrinsics::Unproject) on a grid of `step` px,
// bilinearly interpolated between (the ray field is smooth: over an 8 px
// cell the error, reprojected, is about 1e-3 px at most; 1.02e-3 px at
// the small unit's disc edges, tests/measure/panorama_test.cc).
class EyeRayGrid {
 public:
  EyeRayGrid() = default;
  EyeRayGrid(const EyeIntrinsics& intrinsics, int window_size, int step = 8);
  // The unit ray through upright pixel (x, y), x, y in [0, window_size - 1].
  Eigen::Vector3f Ray(double x, double y) const;

 private:
  int step_ = 8;
  int nodes_ = 0;                            // per side
  std::vector<Eigen::Vector3f> nodes_rays_;  // normalised, row-major
};

class Panorama {
 public:
  Panorama() = default;
  // The geometry of every eye and the cells. Eyes that are not calibrated
  // own no pixel.
  explicit Panorama(const Calibration& calibration, int threads = 1);

  const PanoramaGeometry& geometry() const { return geometry_; }
  const EyeGeometry& eye(int id) const {
    return eyes_[static_cast<size_t>(id - 1)];
  }
  int EyeCount() const { return static_cast<int>(eyes_.size()); }
  const EyeRayGrid& rays(int id) const {
    return rays_[static_cast<size_t>(id - 1)];
  }

  // Per panorama pixel: the owning eye (CV_16SC1, 0 for none) and its
  // upright pixel x2 (CV_32FC2).
  const cv::Mat& owner() const { return owner_; }
  const cv::Mat& upright() const { return upright_; }
  // The panorama pixels owned by `id` (row-major).
  const std::vector<int>& PixelsOf(int id) const {
    return pixels_of_[static_cast<size_t>(id - 1)];
  }
  // The rig-frame point (mm) at `range_mm` from the optical centre of
  // pixel (u, v)'s owner along the owner's ray through x2 (the depth map's
  // convention, depth_map.h); the pixel must have an owner.
  Eigen::Vector3d PointAt(int u, int v, double range_mm) const;
  // True when the rig direction d is nearer eye id's view centre than any
  // neighbour's (the cell test for an eye's own pixels).
  bool InCell(int id, const Eigen::Vector3d& direction) const;
  // The layout's neighbours of an eye.
  const std::vector<int>& neighbours(int id) const {
    return neighbours_[static_cast<size_t>(id - 1)];
  }

 private:
  // owner_ and upright_: every pixel's nearest view centre among its
  // coarse grid cell's candidates, where the pixel lies in that eye's disc.
  void AssignOwners(const std::vector<std::vector<int>>& candidates,
                    int threads);

  PanoramaGeometry geometry_;
  std::vector<EyeGeometry> eyes_;
  std::vector<EyeRayGrid> rays_;
  std::vector<std::vector<int>> neighbours_;  // layout neighbours
  cv::Mat owner_;
  cv::Mat upright_;
  std::vector<std::vector<int>> pixels_of_;
};

// The upright pixel where eye `eye` sees the direction d_eye (eye frame),
// or nothing behind it.
std::optional<Eigen::Vector2d> ProjectInEye(const EyeGeometry& eye,
                                            const Eigen::Vector3d& d_eye);
bool InsideDisc(const EyeGeometry& eye, const Eigen::Vector2d& upright,
                double margin_px);

// Eye `sub`'s upright window from a raw image (upright (x, y) is raw
// (window_x + S - 1 - x, window_y + S - 1 - y)), as float DN.
cv::Mat UprightWindow(const cv::Mat& raw, const SubImage& sub);

// Bilinear sample at (x, y) of float pixels, `stride` floats per row; the
// caller keeps (x, y) within [0, cols - 1) x [0, rows - 1).
inline float SampleBilinear(const float* pixels, size_t stride, float x,
                            float y) {
  const int x0 = static_cast<int>(x);
  const int y0 = static_cast<int>(y);
  const float fx = x - x0, fy = y - y0;
  const float* r0 = pixels + static_cast<size_t>(y0) * stride + x0;
  const float* r1 = r0 + stride;
  const float top = r0[0] + fx * (r0[1] - r0[0]);
  const float bottom = r1[0] + fx * (r1[1] - r1[0]);
  return top + fy * (bottom - top);
}
inline float SampleBilinear(const cv::Mat& image, float x, float y) {
  return SampleBilinear(image.ptr<float>(0), image.step1(), x, y);
}

// The reconstructed image (8-bit, the panorama's size): every panorama
// pixel blends the eyes that see its point, each sampled bilinearly in its
// upright sub-image and weighted (1 - (rho / R)^2)^2 by its distance rho
// from the disc centre (R the radius), so seams fade. The point is the
// depth map's where `range_mm` (the owning eye's range, CV_32FC1, NaN
// where none) has one, else the direction at infinity. The grey levels are
// scaled so the 99.5th percentile of the covered pixels reads 250.
cv::Mat ReconstructImage(const Panorama& panorama,
                         const std::vector<cv::Mat>& upright_images,
                         const cv::Mat& range_mm, int threads = 1);

}  // namespace omma

#endif  // OMMA_MEASURE_PANORAMA_H_
