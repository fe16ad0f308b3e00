// Test-only: a CALTag board (Board::IsWhiteAt) rendered through a pinhole
// camera the way an eye's upright sub-image shows it (sampled at
// `supersampling` x the resolution, Gaussian PSF, area-averaged to pixels,
// Gaussian noise, dark outside the sub-image disc), with the true corner
// projections.
#ifndef OMMA_TESTS_CALIB_CALTAG_RENDER_H_
#define OMMA_TESTS_CALIB_CALTAG_RENDER_H_

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "model/board.h"

namespace omma::testing {

// How the camera sees the board: the board point `centre_mm` (board frame)
// lies on the optical axis at `distance_mm`; the board is turned by
// `roll_deg` about the axis and its normal tilted by `tilt_deg` about the
// image direction `tilt_axis_deg`.
struct BoardView {
  double distance_mm = 2300.0;
  double tilt_deg = 0.0;
  double tilt_axis_deg = 0.0;
  double roll_deg = 0.0;
  Eigen::Vector2d centre_mm = Eigen::Vector2d::Zero();
};

struct RenderSettings {
  int size_px = 380;  // a sub-image window
  double focal_px = 1550.0;
  double psf_sigma_px = 0.7;
  double noise_sigma_dn = 2.0;  // in 8-bit grey levels
  double black_dn = 30.0;
  double white_dn = 220.0;
  double outside_dn = 6.0;      // beyond the disc
  double disc_radius_px = 0.0;  // 0: no disc, every pixel valid
  int supersampling = 4;
  bool sixteen_bit = false;  // grey levels * 256 in CV_16UC1
  uint32_t seed = 1;
};

struct RenderedBoard {
  cv::Mat image;                 // CV_8UC1 or CV_16UC1
  cv::Mat mask;                  // CV_8UC1, 255 inside the disc
  cv::Matx33d pixel_from_board;  // board (x_mm, y_mm, 1) -> pixels
  cv::Point2d disc_centre;
  double disc_radius_px = 0.0;

  cv::Point2d Project(const Eigen::Vector3d& board_mm) const {
    const cv::Vec3d p =
        pixel_from_board * cv::Vec3d(board_mm.x(), board_mm.y(), 1.0);
    return {p[0] / p[2], p[1] / p[2]};
  }
  // Inside the disc (or the image when there is none) by `margin_px`.
  bool Inside(const cv::Point2d& p, double margin_px) const {
    if (disc_radius_px > 0) {
      return cv::norm(p - disc_centre) <= disc_radius_px - margin_px;
    }
    return p.x >= margin_px && p.y >= margin_px &&
           p.x <= image.cols - 1 - margin_px &&
           p.y <= image.rows - 1 - margin_px;
  }
};

inline cv::Matx33d PixelFromBoard(const BoardView& view,
                                  const RenderSettings& settings) {
  const double deg = M_PI / 180.0;
  // Board axes seen from the front: x right, y up, z towards the camera.
  const Eigen::Matrix3d facing = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Vector3d tilt_axis(std::cos(view.tilt_axis_deg * deg),
                                  std::sin(view.tilt_axis_deg * deg), 0.0);
  const Eigen::Matrix3d rotation =
      (Eigen::AngleAxisd(view.roll_deg * deg, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(view.tilt_deg * deg, tilt_axis))
          .toRotationMatrix() *
      facing;
  const Eigen::Vector3d translation =
      Eigen::Vector3d(0, 0, view.distance_mm) -
      rotation * Eigen::Vector3d(view.centre_mm.x(), view.centre_mm.y(), 0);
  const double c = 0.5 * (settings.size_px - 1);
  const cv::Matx33d k(settings.focal_px, 0, c, 0, settings.focal_px, c, 0, 0,
                      1);
  const cv::Matx33d rt(rotation(0, 0), rotation(0, 1), translation.x(),
                       rotation(1, 0), rotation(1, 1), translation.y(),
                       rotation(2, 0), rotation(2, 1), translation.z());
  return k * rt;
}

// The white fraction of the board-aligned box [x - hx, x + hx] x
// [y - hy, y + hy] (mm): the printed pattern is constant over cells of
// pitch / 8, and a box narrower than a cell overlaps at most 2 x 2 cells.
inline double WhiteFraction(const Board& board, double x, double y, double hx,
                            double hy) {
  const double cell = board.pitch_mm() / 8.0;
  const auto split = [cell](double centre, double half, int* first) {
    *first = static_cast<int>(std::floor((centre - half) / cell));
    const double boundary = (*first + 1) * cell;
    return std::clamp((boundary - (centre - half)) / (2.0 * half), 0.0, 1.0);
  };
  int col0, row0;
  const double wx = split(x, hx, &col0);
  const double wy = split(y, hy, &row0);
  double white = 0.0;
  for (int dc = 0; dc < 2; ++dc) {
    for (int dr = 0; dr < 2; ++dr) {
      const double weight = (dc ? 1 - wx : wx) * (dr ? 1 - wy : wy);
      if (weight <= 0.0) continue;
      const bool is_white =
          board.IsWhiteAt((col0 + dc + 0.5) * cell, (row0 + dr + 0.5) * cell);
      white += weight * is_white;
    }
  }
  return white;
}

inline RenderedBoard RenderBoard(const Board& board, const BoardView& view,
                                 const RenderSettings& settings) {
  RenderedBoard rendered;
  rendered.pixel_from_board = PixelFromBoard(view, settings);
  const cv::Matx33d board_from_pixel = rendered.pixel_from_board.inv();
  const int s = settings.supersampling;
  const int fine_size = settings.size_px * s;
  // Each fine sample integrates its 1/s x 1/s pixel footprint, taken as
  // the board-aligned box around its image at the centre's scale (exact
  // for a board parallel to the sensor, where pixel-aligned edges would
  // otherwise be quantised to 1/s px).
  const double c = 0.5 * (settings.size_px - 1);
  const auto to_board = [&](double x, double y) {
    const cv::Vec3d b = board_from_pixel * cv::Vec3d(x, y, 1.0);
    return cv::Point2d(b[0] / b[2], b[1] / b[2]);
  };
  const cv::Point2d dx = to_board(c + 1, c) - to_board(c, c);
  const cv::Point2d dy = to_board(c, c + 1) - to_board(c, c);
  const double hx = 0.5 / s * (std::abs(dx.x) + std::abs(dy.x));
  const double hy = 0.5 / s * (std::abs(dx.y) + std::abs(dy.y));
  cv::Mat fine(fine_size, fine_size, CV_32FC1);
  for (int i = 0; i < fine_size; ++i) {
    // Fine sample i sits at pixel coordinate (i + 0.5) / s - 0.5.
    const double y = (i + 0.5) / s - 0.5;
    float* row = fine.ptr<float>(i);
    for (int k = 0; k < fine_size; ++k) {
      const double x = (k + 0.5) / s - 0.5;
      const cv::Vec3d b = board_from_pixel * cv::Vec3d(x, y, 1.0);
      const double white =
          b[2] <= 0 ? 1.0
                    : WhiteFraction(board, b[0] / b[2], b[1] / b[2], hx, hy);
      row[k] = static_cast<float>(
          settings.black_dn + white * (settings.white_dn - settings.black_dn));
    }
  }
  cv::GaussianBlur(fine, fine, cv::Size(0, 0), settings.psf_sigma_px * s);
  cv::Mat grey;
  cv::resize(fine, grey, cv::Size(settings.size_px, settings.size_px), 0, 0,
             cv::INTER_AREA);
  rendered.disc_centre = cv::Point2d(c, c);
  rendered.disc_radius_px = settings.disc_radius_px;
  rendered.mask = cv::Mat(grey.size(), CV_8UC1, cv::Scalar(255));
  std::mt19937 random(settings.seed);
  std::normal_distribution<float> noise(
      0.0f, static_cast<float>(settings.noise_sigma_dn));
  for (int y = 0; y < grey.rows; ++y) {
    for (int x = 0; x < grey.cols; ++x) {
      float& v = grey.at<float>(y, x);
      if (settings.disc_radius_px > 0 &&
          cv::norm(cv::Point2d(x, y) - rendered.disc_centre) >
              settings.disc_radius_px) {
        v = static_cast<float>(settings.outside_dn);
        rendered.mask.at<uint8_t>(y, x) = 0;
      }
      v += noise(random);
    }
  }
  if (settings.sixteen_bit) {
    grey.convertTo(rendered.image, CV_16UC1, 256.0);
  } else {
    grey.convertTo(rendered.image, CV_8UC1);
  }
  return rendered;
}

}  // namespace omma::testing

#endif  // OMMA_TESTS_CALIB_CALTAG_RENDER_H_
