#include "measure/sub_image_levels.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "image/raw_image.h"
#include "measure/panorama.h"
#include "model/file_io.h"
#include "model/parallel.h"

namespace omma {
namespace {

// Flat-field pixels at or below this level (8-bit DN) are outside the
// discs.
constexpr double kMinFlatDn = 8.0;
// Smoothing of the flat field (px, Gaussian sigma).
constexpr double kFlatSmoothingPx = 3.0;

// The flat field (as CV_32F) smoothed inside the discs: the vignetting is
// smooth, the flat's photon noise is not (0.7 % per pixel at 20000 e-), so
// a Gaussian of kFlatSmoothingPx normalised by the smoothed disc mask
// (the field stop's edge stays sharp) divides out the one without adding
// the other.
cv::Mat SmoothFlatField(const cv::Mat& flat, double threshold) {
  if (flat.empty()) return cv::Mat();
  cv::Mat level, mask, smooth_level, smooth_mask;
  flat.convertTo(level, CV_32F);
  cv::Mat lit = level > threshold;
  lit.convertTo(mask, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(level.mul(mask), smooth_level, cv::Size(), kFlatSmoothingPx);
  cv::GaussianBlur(mask, smooth_mask, cv::Size(), kFlatSmoothingPx);
  cv::Mat out = cv::Mat::zeros(level.size(), CV_32F);
  cv::Mat ratio = smooth_level / cv::max(smooth_mask, 1e-6);
  ratio.copyTo(out, lit);
  return out;
}

}  // namespace

void CheckSubImagesMatch(const cv::Mat& raw, const CameraUnit& unit,
                         const std::string& image_name) {
  constexpr int kSamples = 48;
  constexpr double kInsidePx = 3.0, kOutsidePx = 4.0;
  const double dn_scale = raw.depth() == CV_16U ? 257.0 : 1.0;
  const auto level = [&](const Eigen::Vector2d& p) {
    const int x = static_cast<int>(std::lround(p.x()));
    const int y = static_cast<int>(std::lround(p.y()));
    return raw.depth() == CV_16U ? static_cast<double>(raw.at<uint16_t>(y, x))
                                 : static_cast<double>(raw.at<uint8_t>(y, x));
  };
  int eyes = 0, showing = 0;
  for (const Eye& eye : unit.eyes()) {
    const Eigen::Vector2d& c = eye.sub_image.centre_px;
    const double r = eye.sub_image.radius_px;
    double inside = 0.0, outside = 0.0, outside2 = 0.0;
    int samples = 0;
    for (int k = 0; k < kSamples; ++k) {
      const double a = 2.0 * M_PI * k / kSamples;
      const Eigen::Vector2d dir(std::cos(a), std::sin(a));
      const Eigen::Vector2d pin = c + (r - kInsidePx) * dir;
      const Eigen::Vector2d pout = c + (r + kOutsidePx) * dir;
      if (pout.x() < 0 || pout.y() < 0 || pout.x() > raw.cols - 1 ||
          pout.y() > raw.rows - 1 || pin.x() < 0 || pin.y() < 0 ||
          pin.x() > raw.cols - 1 || pin.y() > raw.rows - 1) {
        continue;
      }
      inside += level(pin);
      const double o = level(pout);
      outside += o;
      outside2 += o * o;
      ++samples;
    }
    if (samples < kSamples / 2) continue;
    ++eyes;
    inside /= samples;
    outside /= samples;
    const double spread =
        std::sqrt(std::max(0.0, outside2 / samples - outside * outside));
    if (inside - outside > std::max(2.0 * dn_scale, 3.0 * spread)) ++showing;
  }
  if (eyes == 0 || 2 * showing < eyes) {
    throw FormatError(
        image_name + ": only " + std::to_string(showing) + " of " +
        std::to_string(eyes) +
        " sub-image discs show their edge where the calibration puts them "
        "(expected a raw image of the calibrated unit; is the calibration "
        "of another unit?)");
  }
}

std::vector<cv::Mat> FlatCorrectedSubImages(
    const CameraUnit& unit, const cv::Mat& raw, const std::string& image_name,
    const cv::Mat& flat, const std::string& flat_name, int threads) {
  CheckRawImage(raw, unit.sensor().width_px, unit.sensor().height_px,
                image_name, "the calibration's sensor");
  if (!flat.empty()) {
    CheckRawImage(flat, unit.sensor().width_px, unit.sensor().height_px,
                  flat_name, "the calibration's sensor");
  }
  CheckSubImagesMatch(raw, unit, image_name);
  const double dn_scale = raw.depth() == CV_16U ? 257.0 : 1.0;
  std::vector<cv::Mat> levels(static_cast<size_t>(unit.EyeCount()));
  ParallelFor(levels.size(), threads, [&](size_t i) {
    const SubImage& sub = unit.eyes()[i].sub_image;
    const cv::Mat window = UprightWindow(raw, sub);
    levels[i] = flat.empty() ? window
                             : FlatDarkCorrection(
                                   SmoothFlatField(UprightWindow(flat, sub),
                                                   kMinFlatDn * dn_scale),
                                   cv::Mat(), flat_name, "")
                                   .ApplyFloat(window, image_name);
  });
  return levels;
}

}  // namespace omma
