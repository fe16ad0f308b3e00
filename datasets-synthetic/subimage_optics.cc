#include "datasets-synthetic/subimage_optics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "datasets-synthetic/sensor_model.h"
#include "model/parallel.h"

namespace omma {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// OpenCV's float Gaussian kernel reaches 4 sigma, so the irradiance is
// filled this far beyond the disc (plus one pixel): the blur at the disc's
// edge reads rendered pixels.
constexpr double kCornerPsfReachSigmas = 4.0;

EyeRayTable BuildEyeRayTable(const Eye& eye, double vignetting_edge) {
  const SubImage& sub = eye.sub_image;
  EyeRayTable rays;
  rays.eye_id = eye.id;
  rays.size = sub.window_size;
  rays.disc_centre = sub.UprightCentre();
  rays.radius = sub.radius_px;
  // V(radius) = vignetting_edge: (1 + radius^2 / rho0^2)^-2 = edge.
  rays.inverse_rho0_squared = (1.0 / std::sqrt(vignetting_edge) - 1.0) /
                              (sub.radius_px * sub.radius_px);
  const int corners = rays.CornerCount();
  rays.corner_rays.resize(static_cast<size_t>(corners) * corners);
  for (int j = 0; j < corners; ++j) {
    for (int k = 0; k < corners; ++k) {
      const std::optional<Eigen::Vector3d> ray =
          eye.intrinsics.Unproject(Eigen::Vector2d(k - 0.5, j - 0.5));
      // The table holds the ray's point on the plane z = 1.
      rays.corner_rays[static_cast<size_t>(j) * corners + k] =
          ray && ray->z() > 0
              ? Eigen::Vector2f(static_cast<float>(ray->x() / ray->z()),
                                static_cast<float>(ray->y() / ray->z()))
              : Eigen::Vector2f(kNaN, kNaN);
    }
  }
  rays.disc_span.assign(static_cast<size_t>(rays.size), {0, -1});
  for (int y = 0; y < rays.size; ++y) {
    auto& span = rays.disc_span[static_cast<size_t>(y)];
    for (int x = 0; x < rays.size; ++x) {
      if (!sub.ContainsUpright(Eigen::Vector2d(x, y))) continue;
      if (span.first > span.second) span.first = x;
      span.second = x;
    }
  }
  return rays;
}

}  // namespace

SubImageOptics::SubImageOptics(const CameraUnit& truth,
                               const RenderConfig& config)
    : truth_(truth), config_(config) {
  config.Check();
  rays_.resize(static_cast<size_t>(truth.EyeCount()));
  ParallelFor(rays_.size(), HardwareThreads(), [&](size_t i) {
    rays_[i] = BuildEyeRayTable(truth_.eyes()[i], config.vignetting_edge);
  });
  const int height = truth.sensor().height_px;
  eyes_of_row_.resize(static_cast<size_t>(height));
  for (const Eye& eye : truth.eyes()) {
    const SubImage& sub = eye.sub_image;
    for (int r = std::max(0, sub.window_y);
         r < std::min(height, sub.window_y + sub.window_size); ++r) {
      eyes_of_row_[static_cast<size_t>(r)].push_back(eye.id);
    }
  }
}

const EyeRayTable& SubImageOptics::rays(int eye_id) const {
  if (eye_id < 1 || eye_id > EyeCount()) {
    throw std::out_of_range("no eye " + std::to_string(eye_id));
  }
  return rays_[static_cast<size_t>(eye_id - 1)];
}

double SubImageOptics::Vignetting(const EyeRayTable& rays, double x,
                                  double y) const {
  const double rho2 = (Eigen::Vector2d(x, y) - rays.disc_centre).squaredNorm();
  const double a = 1.0 + rho2 * rays.inverse_rho0_squared;
  return 1.0 / (a * a);
}

double SubImageOptics::IrradianceReach(const EyeRayTable& rays) const {
  return rays.radius + kCornerPsfReachSigmas * config_.psf_sigma_px + 1.0;
}

void SubImageOptics::Image(const EyeRayTable& rays, cv::Mat* window) const {
  if (config_.psf_sigma_px > 0.0) {
    cv::GaussianBlur(*window, *window, cv::Size(), config_.psf_sigma_px,
                     config_.psf_sigma_px, cv::BORDER_REPLICATE);
  }
  for (int y = 0; y < rays.size; ++y) {
    float* row = window->ptr<float>(y);
    const auto& span = rays.disc_span[static_cast<size_t>(y)];
    for (int x = 0; x < rays.size; ++x) {
      row[x] = x < span.first || x > span.second
                   ? 0.0f
                   : static_cast<float>(row[x] * Vignetting(rays, x, y));
    }
  }
}

cv::Mat SubImageOptics::Expose(const std::vector<cv::Mat>& windows,
                               double uniform_e, uint64_t noise_seed) const {
  const int width = truth_.sensor().width_px;
  const int height = truth_.sensor().height_px;
  const auto row_signal = [&](int row, double* signal) {
    for (int id : eyes_of_row_[static_cast<size_t>(row)]) {
      const size_t index = static_cast<size_t>(id - 1);
      const EyeRayTable& rays = rays_[index];
      const SubImage& sub = truth_.eye(id).sub_image;
      // SubImage::RawToUpright for whole pixels: upright (x, y) is raw
      // (window_x + S - 1 - x, window_y + S - 1 - y).
      const int last = rays.size - 1;
      const int y = sub.window_y + last - row;
      const auto& span = rays.disc_span[static_cast<size_t>(y)];
      const float* window = index < windows.size() && !windows[index].empty()
                                ? windows[index].ptr<float>(y)
                                : nullptr;
      for (int x = span.first; x <= span.second; ++x) {
        const int column = sub.window_x + last - x;
        if (column < 0 || column >= width) continue;
        signal[column] =
            window != nullptr ? window[x] : uniform_e * Vignetting(rays, x, y);
      }
    }
  };
  return ExposeSensor(width, height, config_.sensor, noise_seed, row_signal);
}

}  // namespace omma
