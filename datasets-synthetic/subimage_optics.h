// The image model shared by the renderers of extended scenes (the CALTag
// sheet of raw_renderer.h, the 3D scenes of scene_renderer.h): per eye the
// ray table of its upright window, the optics (PSF, vignetting, field
// stop) and the exposure of the whole sensor through sensor_model.h.
//
// Everything is in the eye's UPRIGHT window pixels (the intrinsics'
// pixels; raw pixel = SubImage::UprightToRaw(upright pixel)):
//  - Ray table. Pixel (x, y) covers [x - 1/2, x + 1/2] x [y - 1/2, y + 1/2];
//    the ray of every pixel corner is unprojected once through the eye's
//    TRUE distorted model (EyeIntrinsics::Unproject), the one-off cost.
//    A renderer traces these rays (or rays mapped bilinearly between them:
//    the ray field is smooth, its curvature across one pixel far below
//    1e-3 px) into its scene and fills an irradiance window (electrons).
//  - Optics (Image). A Gaussian PSF of psf_sigma_px (cv::GaussianBlur over
//    the whole window, edges replicated), then vignetting
//    V(rho) = 1 / (1 + (rho / rho0)^2)^2, rho the distance from the disc
//    centre, rho0 = radius / sqrt(vignetting_edge^(-1/2) - 1) so that
//    V(radius) = vignetting_edge; then the field stop: only pixels whose
//    centre lies in the disc (SubImage::ContainsUpright) receive light.
//    The irradiance is needed only within IrradianceReach() of the disc
//    centre (the disc plus the PSF's reach).
//  - Sensor (Expose). The chain of sensor_model.h on every pixel: signal
//    inside the discs, background_e only in the dark gaps between them.
#ifndef OMMA_DATASETS_SYNTHETIC_SUBIMAGE_OPTICS_H_
#define OMMA_DATASETS_SYNTHETIC_SUBIMAGE_OPTICS_H_

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "datasets-synthetic/synthetic_config.h"
#include "model/camera_unit.h"

namespace omma {

// One eye's one-off tables.
struct EyeRayTable {
  int eye_id = 0;
  int size = 0;  // the window side S
  // Normalised undistorted (x/z, y/z) of the (S + 1)^2 pixel corners,
  // corner (i, j) at upright (i - 1/2, j - 1/2), row-major; NaN where the
  // unprojection fails.
  std::vector<Eigen::Vector2f> corner_rays;
  // Per upright row: the columns [first, last] whose centre lies in the
  // disc (first > last: none).
  std::vector<std::pair<int, int>> disc_span;
  Eigen::Vector2d disc_centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
  double inverse_rho0_squared = 0.0;  // vignetting: 1 / rho0^2

  int CornerCount() const { return size + 1; }
  // Corner (i, j): upright (i - 1/2, j - 1/2).
  const Eigen::Vector2f& Corner(int i, int j) const {
    return corner_rays[static_cast<size_t>(j) * (size + 1) + i];
  }
};

class SubImageOptics {
 public:
  // Builds every eye's ray table (parallel). Throws std::invalid_argument
  // for a bad config.
  SubImageOptics(const CameraUnit& truth, const RenderConfig& config);

  const CameraUnit& truth() const { return truth_; }
  const RenderConfig& config() const { return config_; }
  const EyeRayTable& rays(int eye_id) const;
  int EyeCount() const { return static_cast<int>(rays_.size()); }

  // V(rho) at upright (x, y).
  double Vignetting(const EyeRayTable& rays, double x, double y) const;
  // How far from the disc centre (upright px) a renderer must fill the
  // irradiance: the radius plus the PSF's reach plus one pixel.
  double IrradianceReach(const EyeRayTable& rays) const;
  // The optics in place: `window` (CV_32FC1, S x S) holds the irradiance
  // (electrons) and receives the signal: blurred, vignetted, zero outside
  // the disc.
  void Image(const EyeRayTable& rays, cv::Mat* window) const;

  // Exposes the sensor: eye id's window is windows[id - 1] (its signal,
  // from Image()); an eye without a window (empty, or beyond `windows`)
  // receives uniform_e * V inside its disc.
  cv::Mat Expose(const std::vector<cv::Mat>& windows, double uniform_e,
                 uint64_t noise_seed) const;

 private:
  CameraUnit truth_;
  RenderConfig config_;
  std::vector<EyeRayTable> rays_;  // rays_[id - 1]
  // The eyes whose window covers each raw row.
  std::vector<std::vector<int>> eyes_of_row_;
};

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_SUBIMAGE_OPTICS_H_
