// Synthetic raw compound images for the sub-image extraction tests and
// benchmark (not the simulator's renderer): discs at the layout's centres
// moved by a sensor mounting (shift, rotation about the sensor centre),
// each a flat field or a random checkerboard with CALTag-like code cells,
// with vignetting, Gaussian noise, an anti-aliased rim, dark gaps.
//
// Pixel value = pedestal + white * coverage * (1 - vignetting rho^2) *
// texture + noise, rho = distance / radius, coverage = clamp(radius -
// distance + 1/2, 0, 1) (a 1 px linear ramp centred on the true edge, so the
// half level lies on the circle), optionally blurred by a Gaussian PSF,
// rounded and clipped to the bit depth.
#ifndef OMMA_TESTS_CALIB_SYNTHETIC_RAW_IMAGE_H_
#define OMMA_TESTS_CALIB_SYNTHETIC_RAW_IMAGE_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "model/shell_layout.h"

namespace omma::testing {

struct RawImageSpec {
  Eigen::Vector2d shift_px = Eigen::Vector2d::Zero();
  double rotation_deg = 0.0;    // about the sensor centre
  double disc_radius_px = 0.0;  // 0: the layout's
  int bit_depth = 16;           // 8 or 16
  double pedestal_dn = 400.0;   // the dark level
  double white_dn = 40000.0;    // a white disc centre above the pedestal
  double noise_dn = 25.0;       // Gaussian, 1 sigma
  double vignetting = 0.5;      // relative fall-off at the rim
  bool textured = false;
  // Textured: the share of discs the board only grazes; they are lit over a
  // segment of 15-30 % of their area beyond a random chord, dark elsewhere.
  double mostly_dark_share = 0.25;
  double black_reflectance = 0.06;  // black squares and cells
  // What a mostly dark disc shows beyond the board (relative to white).
  double background_reflectance = 0.0;
  // Gaussian blur (the optics' PSF) of the light before the noise; 0: none.
  double blur_sigma_px = 0.0;
  std::vector<int> blacked_out_eyes;
  // Extra displacement of single eyes' discs (raw px), on top of the
  // mounting.
  std::map<int, Eigen::Vector2d> displaced_eyes;
  // Lit discs where the layout has no eye: (centre, radius).
  std::vector<std::pair<Eigen::Vector2d, double>> stray_discs;
  unsigned seed = 1;
};

// Where the discs really are: per eye (index id - 1), raw pixels.
struct RawImageTruth {
  std::vector<Eigen::Vector2d> centres;
  double radius_px = 0.0;
};

struct DiscTexture {
  bool textured = false;
  double square_px = 36.0;
  Eigen::Matrix2d board_from_raw = Eigen::Matrix2d::Identity();
  Eigen::Vector2d phase = Eigen::Vector2d::Zero();
  unsigned code_seed = 0;
  bool segment_only = false;  // lit only where normal . (p - c) > distance
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();
  double distance = 0.0;
};

// A checkerboard whose squares carry a 4 x 4 block of random code cells
// (cells 2..5 of 8), like CALTag markers.
inline double Reflectance(const DiscTexture& t, const Eigen::Vector2d& local,
                          double black, double background) {
  if (!t.textured) return 1.0;
  if (t.segment_only && t.normal.dot(local) <= t.distance) return background;
  const Eigen::Vector2d b = t.board_from_raw * local + t.phase;
  const double col = std::floor(b.x() / t.square_px);
  const double row = std::floor(b.y() / t.square_px);
  const bool square_white =
      (static_cast<int64_t>(col) + static_cast<int64_t>(row)) % 2 == 0;
  const int cx =
      static_cast<int>(std::floor(8.0 * (b.x() / t.square_px - col)));
  const int cy =
      static_cast<int>(std::floor(8.0 * (b.y() / t.square_px - row)));
  bool white = square_white;
  if (cx >= 2 && cx <= 5 && cy >= 2 && cy <= 5) {
    const uint64_t h = (static_cast<uint64_t>(col + 1e6) * 73856093u) ^
                       (static_cast<uint64_t>(row + 1e6) * 19349663u) ^
                       (static_cast<uint64_t>(cx * 8 + cy) * 83492791u) ^
                       t.code_seed;
    white = ((h * 2654435761u) >> 7) & 1u;
  }
  return white ? 1.0 : black;
}

inline DiscTexture RandomTexture(const RawImageSpec& spec, double radius,
                                 std::mt19937* rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  DiscTexture t;
  t.textured = spec.textured;
  t.square_px = 25.0 + 20.0 * uniform(*rng);
  t.board_from_raw =
      Eigen::Rotation2Dd(M_PI * uniform(*rng)).toRotationMatrix();
  t.phase = {2.0 * t.square_px * uniform(*rng),
             2.0 * t.square_px * uniform(*rng)};
  t.code_seed = static_cast<unsigned>((*rng)());
  t.segment_only = uniform(*rng) < spec.mostly_dark_share;
  const double azimuth = 2.0 * M_PI * uniform(*rng);
  t.normal = {std::cos(azimuth), std::sin(azimuth)};
  // A chord at 0.35 .. 0.55 r leaves 28 .. 15 % of the disc lit.
  t.distance = (0.35 + 0.2 * uniform(*rng)) * radius;
  return t;
}

inline void AddDisc(const Eigen::Vector2d& centre, double radius,
                    const DiscTexture& texture, const RawImageSpec& spec,
                    cv::Mat* signal) {
  const int x0 =
      std::max(0, static_cast<int>(std::floor(centre.x() - radius - 1)));
  const int x1 = std::min(signal->cols - 1,
                          static_cast<int>(std::ceil(centre.x() + radius + 1)));
  const int y0 =
      std::max(0, static_cast<int>(std::floor(centre.y() - radius - 1)));
  const int y1 = std::min(signal->rows - 1,
                          static_cast<int>(std::ceil(centre.y() + radius + 1)));
  for (int y = y0; y <= y1; ++y) {
    float* row = signal->ptr<float>(y);
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector2d local = Eigen::Vector2d(x, y) - centre;
      const double distance = local.norm();
      const double coverage = std::clamp(radius - distance + 0.5, 0.0, 1.0);
      if (coverage <= 0.0) continue;
      const double rho = std::min(1.0, distance / radius);
      row[x] += static_cast<float>(
          spec.white_dn * coverage * (1.0 - spec.vignetting * rho * rho) *
          Reflectance(texture, local, spec.black_reflectance,
                      spec.background_reflectance));
    }
  }
}

inline cv::Mat RenderRawImage(const ShellLayout& layout,
                              const RawImageSpec& spec,
                              RawImageTruth* truth = nullptr) {
  const SensorConfig& sensor = layout.sensor();
  const double radius = spec.disc_radius_px > 0.0 ? spec.disc_radius_px
                                                  : sensor.subimage_radius_px;
  const Eigen::Vector2d pivot(0.5 * (sensor.width_px - 1),
                              0.5 * (sensor.height_px - 1));
  const Eigen::Rotation2Dd rotation(spec.rotation_deg * M_PI / 180.0);
  std::mt19937 rng(spec.seed);
  cv::Mat signal(sensor.height_px, sensor.width_px, CV_32FC1,
                 cv::Scalar(spec.pedestal_dn));
  RawImageTruth local_truth;
  local_truth.radius_px = radius;
  for (const NominalEye& eye : layout.Eyes()) {
    Eigen::Vector2d centre =
        pivot + rotation * (eye.sub_image.centre_px - pivot) + spec.shift_px;
    const auto displaced = spec.displaced_eyes.find(eye.id);
    if (displaced != spec.displaced_eyes.end()) centre += displaced->second;
    local_truth.centres.push_back(centre);
    const DiscTexture texture = RandomTexture(spec, radius, &rng);
    const bool blacked_out =
        std::find(spec.blacked_out_eyes.begin(), spec.blacked_out_eyes.end(),
                  eye.id) != spec.blacked_out_eyes.end();
    if (!blacked_out) AddDisc(centre, radius, texture, spec, &signal);
  }
  for (const auto& [centre, stray_radius] : spec.stray_discs) {
    AddDisc(centre, stray_radius, DiscTexture{}, spec, &signal);
  }
  if (spec.blur_sigma_px > 0.0) {
    cv::GaussianBlur(signal, signal, cv::Size(), spec.blur_sigma_px);
  }
  cv::Mat noise(signal.size(), CV_32FC1);
  cv::RNG cv_rng(spec.seed);
  cv_rng.fill(noise, cv::RNG::NORMAL, 0.0, spec.noise_dn);
  signal += noise;
  cv::Mat raw;
  signal.convertTo(raw, spec.bit_depth == 8 ? CV_8UC1 : CV_16UC1);
  if (truth) *truth = std::move(local_truth);
  return raw;
}

}  // namespace omma::testing

#endif  // OMMA_TESTS_CALIB_SYNTHETIC_RAW_IMAGE_H_
