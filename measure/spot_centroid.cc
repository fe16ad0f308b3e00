#include "measure/spot_centroid.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "image/raw_image.h"
#include "model/file_io.h"
#include "model/parallel.h"
#include "model/statistics.h"

namespace omma {
namespace {

// Rounding to integer DN: a uniform error of variance 1/12 DN^2.
constexpr double kQuantisationVariance = 1.0 / 12.0;
// The spot size below which the edge test uses this size (a spot narrower
// than a pixel is as wide as a pixel for the disc edge).
constexpr double kMinSpotSizePx = 0.5;
// The centroid window is re-centred at most this many times.
constexpr int kMaxRecentring = 3;

std::string Number(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

std::string CountWord(size_t n) {
  static const char* kWords[] = {"no",   "one", "two",   "three", "four",
                                 "five", "six", "seven", "eight", "nine"};
  return n < 10 ? kWords[n] : std::to_string(n);
}

// "31", "31 and 28", "31, 28 and 9".
std::string JoinAnd(const std::vector<int>& values) {
  std::string out;
  for (size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += i + 1 == values.size() ? " and " : ", ";
    out += std::to_string(values[i]);
  }
  return out;
}

std::string JoinComma(const std::vector<int>& values) {
  std::string out;
  for (size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ", ";
    out += std::to_string(values[i]);
  }
  return out;
}

std::string EyePrefix(int eye) { return "eye " + std::to_string(eye) + ": "; }

// The eye's window on the sensor, clipped to the image.
cv::Rect WindowRect(const SubImage& sub, const cv::Size& size) {
  return cv::Rect(sub.window_x, sub.window_y, sub.window_size,
                  sub.window_size) &
         cv::Rect(0, 0, size.width, size.height);
}

// The disc pixels of the window, as a mask over the window: the same test,
// SubImage::ContainsUpright, as the renderer's, so both agree on every
// boundary pixel.
cv::Mat DiscMask(const SubImage& sub, const cv::Rect& window) {
  cv::Mat mask(window.size(), CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < window.height; ++r) {
    uchar* out = mask.ptr<uchar>(r);
    for (int c = 0; c < window.width; ++c) {
      const Eigen::Vector2d raw(window.x + c, window.y + r);
      out[c] = sub.ContainsUpright(sub.RawToUpright(raw)) ? 1 : 0;
    }
  }
  return mask;
}

// Pixel value as double, for CV_8UC1 and CV_16UC1.
double ValueAt(const cv::Mat& image, int row, int column) {
  return image.depth() == CV_16U ? image.at<uint16_t>(row, column)
                                 : image.at<uint8_t>(row, column);
}

// Median and MAD of the disc pixels, exact for integer DN, from their
// histogram: the median is the (n/2)-th smallest value (0-based; the
// upper middle one for even n), the MAD likewise of |value - median|.
struct DiscStatistics {
  size_t count = 0;
  double median = 0.0;
  double mad = 0.0;
};

DiscStatistics RobustStatistics(const cv::Mat& image, const cv::Mat& disc) {
  std::vector<int64_t> histogram(image.depth() == CV_16U ? 65536 : 256, 0);
  DiscStatistics out;
  for (int r = 0; r < image.rows; ++r) {
    const uchar* inside = disc.ptr<uchar>(r);
    for (int c = 0; c < image.cols; ++c) {
      if (inside[c] == 0) continue;
      ++histogram[static_cast<size_t>(ValueAt(image, r, c))];
    }
  }
  const HistogramMedianMad statistics = HistogramUpperMedianAndMad(histogram);
  out.count = static_cast<size_t>(statistics.count);
  out.median = statistics.median;
  out.mad = statistics.mad;
  return out;
}

struct Centroid {
  Eigen::Vector2d raw_px;
  Eigen::Vector2d sigma_px;
  double signal_dn = 0.0;
  double size_px = 0.0;
  bool valid = false;
};

// The background-subtracted weighted mean over the disc pixels of the
// (2w+1)^2 window about `centre_pixel` (window coordinates), with its
// propagated uncertainty (header comment). Coordinates are raw sensor
// pixels.
Centroid WindowCentroid(const cv::Mat& window_image, const cv::Mat& disc,
                        const cv::Point& origin, const cv::Point& centre_pixel,
                        int w, double background, double noise,
                        double gain_e_per_dn) {
  Centroid out;
  double sum = 0.0, sum_x = 0.0, sum_y = 0.0;
  struct Sample {
    double x, y, weight, variance;
  };
  std::vector<Sample> samples;
  samples.reserve(static_cast<size_t>((2 * w + 1) * (2 * w + 1)));
  const double noise2 = noise * noise;
  for (int r = centre_pixel.y - w; r <= centre_pixel.y + w; ++r) {
    for (int c = centre_pixel.x - w; c <= centre_pixel.x + w; ++c) {
      if (r < 0 || c < 0 || r >= window_image.rows || c >= window_image.cols ||
          disc.at<uchar>(r, c) == 0) {
        continue;
      }
      const double weight = ValueAt(window_image, r, c) - background;
      const double x = origin.x + c;
      const double y = origin.y + r;
      sum += weight;
      sum_x += weight * x;
      sum_y += weight * y;
      double variance = noise2 + kQuantisationVariance;
      if (gain_e_per_dn > 0.0)
        variance += std::max(weight, 0.0) / gain_e_per_dn;
      samples.push_back({x, y, weight, variance});
    }
  }
  if (!(sum > 0.0)) return out;
  out.raw_px = {sum_x / sum, sum_y / sum};
  double var_x = 0.0, var_y = 0.0, moment = 0.0;
  for (const Sample& s : samples) {
    const double dx2 = (s.x - out.raw_px.x()) * (s.x - out.raw_px.x());
    const double dy2 = (s.y - out.raw_px.y()) * (s.y - out.raw_px.y());
    var_x += dx2 * s.variance;
    var_y += dy2 * s.variance;
    moment += 0.5 * (dx2 + dy2) * s.weight;
  }
  out.sigma_px = {std::sqrt(var_x) / sum, std::sqrt(var_y) / sum};
  out.size_px = std::sqrt(std::max(0.0, moment / sum));
  out.signal_dn = sum;
  out.valid = true;
  return out;
}

// The 8-connected components of the disc pixels above `threshold` with at
// least min_pixels pixels, as (area, label), largest first; `labels` and
// `stats` as cv::connectedComponentsWithStats gives them.
std::vector<std::pair<int, int>> SpotComponents(const cv::Mat& image,
                                                const cv::Mat& disc,
                                                double threshold,
                                                int min_pixels, cv::Mat* labels,
                                                cv::Mat* stats) {
  cv::Mat mask(image.size(), CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      if (disc.at<uchar>(r, c) != 0 && ValueAt(image, r, c) > threshold) {
        mask.at<uchar>(r, c) = 255;
      }
    }
  }
  cv::Mat centroids;
  const int count = cv::connectedComponentsWithStats(mask, *labels, *stats,
                                                     centroids, 8, CV_32S);
  std::vector<std::pair<int, int>> components;  // (area, label)
  for (int label = 1; label < count; ++label) {
    const int area = stats->at<int>(label, cv::CC_STAT_AREA);
    if (area >= min_pixels) components.emplace_back(area, label);
  }
  std::sort(components.rbegin(), components.rend());
  return components;
}

// The brightest pixel of component `label` (window coordinates; the
// first in row order among equals) and its value.
cv::Point PeakPixel(const cv::Mat& image, const cv::Mat& labels,
                    const cv::Mat& stats, int label, double* peak_dn) {
  const cv::Rect box(stats.at<int>(label, cv::CC_STAT_LEFT),
                     stats.at<int>(label, cv::CC_STAT_TOP),
                     stats.at<int>(label, cv::CC_STAT_WIDTH),
                     stats.at<int>(label, cv::CC_STAT_HEIGHT));
  cv::Point peak(box.x, box.y);
  *peak_dn = -1.0;
  for (int r = box.y; r < box.y + box.height; ++r) {
    for (int c = box.x; c < box.x + box.width; ++c) {
      if (labels.at<int>(r, c) != label) continue;
      const double v = ValueAt(image, r, c);
      if (v > *peak_dn) {
        *peak_dn = v;
        peak = {c, r};
      }
    }
  }
  return peak;
}

// The window centroid about `peak`, the window re-centred on the centroid
// (its nearest pixel) up to kMaxRecentring times.
Centroid RecentredCentroid(const cv::Mat& image, const cv::Mat& disc,
                           const cv::Rect& window, const cv::Point& peak,
                           const SpotDetectionOptions& options,
                           double background, double noise) {
  Centroid centroid;
  cv::Point centre = peak;
  for (int pass = 0; pass <= kMaxRecentring; ++pass) {
    centroid = WindowCentroid(image, disc, window.tl(), centre,
                              options.window_radius_px, background, noise,
                              options.gain_e_per_dn);
    if (!centroid.valid) break;
    const cv::Point next(
        static_cast<int>(std::lround(centroid.raw_px.x())) - window.x,
        static_cast<int>(std::lround(centroid.raw_px.y())) - window.y);
    if (next == centre) break;
    centre = next;
  }
  return centroid;
}

// The spot's status and message when its sub-image holds no component or
// more than one; false when it holds exactly one.
bool ReportComponentCount(const std::vector<std::pair<int, int>>& components,
                          const SpotDetectionOptions& options, double threshold,
                          SubImageSpot* spot) {
  const std::string prefix = EyePrefix(spot->eye);
  if (components.empty()) {
    spot->status = SpotStatus::kNoSpot;
    spot->message = prefix + "no spot in the sub-image (no " +
                    std::to_string(options.min_pixels) +
                    " connected pixels above " + Number(threshold, 1) +
                    " DN = background " + Number(spot->background_dn, 1) +
                    " + " + Number(options.threshold_sigmas, 1) + " x noise " +
                    Number(spot->noise_dn, 2) + " DN)";
    return true;
  }
  if (components.size() > 1) {
    spot->status = SpotStatus::kMultipleSpots;
    spot->message = prefix + CountWord(components.size()) +
                    " spots in the sub-image (components of " +
                    JoinAnd(spot->component_pixels) + " px)";
    return true;
  }
  return false;
}

// The centroid's place and the disc-edge and saturation verdicts.
void SetCentroid(const Centroid& centroid, const SubImage& sub,
                 const SpotDetectionOptions& options, double saturation_dn,
                 SubImageSpot* spot) {
  spot->raw_px = centroid.raw_px;
  spot->upright_px = sub.RawToUpright(centroid.raw_px);
  spot->sigma_px = centroid.sigma_px;
  spot->signal_dn = centroid.signal_dn;
  spot->size_px = centroid.size_px;
  spot->edge_distance_px =
      sub.radius_px - (centroid.raw_px - sub.centre_px).norm();
  spot->at_disc_edge =
      spot->edge_distance_px <
      options.edge_margin_sigmas * std::max(spot->size_px, kMinSpotSizePx);
  if (spot->peak_dn >= saturation_dn) {
    spot->status = SpotStatus::kSaturated;
    spot->message = EyePrefix(spot->eye) + "saturated spot (peak " +
                    Number(spot->peak_dn, 0) + " DN, saturation at " +
                    Number(saturation_dn, 0) + " DN)";
    return;
  }
  spot->status = SpotStatus::kFound;
}

SubImageSpot FindSpotChecked(const cv::Mat& raw, const Eye& eye,
                             const SpotDetectionOptions& options,
                             double saturation_dn) {
  SubImageSpot spot;
  spot.eye = eye.id;
  const SubImage& sub = eye.sub_image;
  const cv::Rect window = WindowRect(sub, raw.size());
  if (window.empty()) {
    spot.message = EyePrefix(eye.id) + "the sub-image lies off the sensor";
    return spot;
  }
  const cv::Mat image = raw(window);
  const cv::Mat disc = DiscMask(sub, window);

  // Robust background: median and MAD over the disc.
  const DiscStatistics statistics = RobustStatistics(image, disc);
  if (statistics.count == 0) {
    spot.message = EyePrefix(eye.id) + "the sub-image disc holds no pixel";
    return spot;
  }
  const double background = statistics.median;
  const double noise =
      std::max(kMadToSigma * statistics.mad, std::sqrt(kQuantisationVariance));
  spot.background_dn = background;
  spot.noise_dn = noise;

  // Threshold and 8-connected components: exactly one spot.
  const double threshold = background + options.threshold_sigmas * noise;
  cv::Mat labels, stats;
  const std::vector<std::pair<int, int>> components = SpotComponents(
      image, disc, threshold, options.min_pixels, &labels, &stats);
  for (const auto& component : components) {
    spot.component_pixels.push_back(component.first);
  }
  if (ReportComponentCount(components, options, threshold, &spot)) {
    return spot;
  }

  // The one spot: its peak pixel, then the centroid about it.
  spot.pixels = components.front().first;
  const cv::Point peak =
      PeakPixel(image, labels, stats, components.front().second, &spot.peak_dn);
  const Centroid centroid =
      RecentredCentroid(image, disc, window, peak, options, background, noise);
  if (!centroid.valid) {
    spot.status = SpotStatus::kNoSpot;
    spot.message = EyePrefix(eye.id) +
                   "no spot in the sub-image (no signal above the "
                   "background in the centroid window)";
    return spot;
  }
  SetCentroid(centroid, sub, options, saturation_dn, &spot);
  return spot;
}

double SaturationLevel(const cv::Mat& raw,
                       const SpotDetectionOptions& options) {
  if (options.saturation_dn > 0) return options.saturation_dn;
  return raw.depth() == CV_16U ? 65535.0 : 255.0;
}

}  // namespace

void SpotDetectionOptions::Check() const {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("spot detection options: " + what);
  };
  if (!(threshold_sigmas > 0.0) || !std::isfinite(threshold_sigmas)) {
    fail("threshold_sigmas: expected a finite number > 0");
  }
  if (min_pixels < 1) fail("min_pixels: expected at least 1");
  if (saturation_dn < 0) fail("saturation_dn: expected >= 0 (0 = type max)");
  if (window_radius_px < 1) fail("window_radius_px: expected at least 1");
  if (!(edge_margin_sigmas >= 0.0) || !std::isfinite(edge_margin_sigmas)) {
    fail("edge_margin_sigmas: expected a finite number >= 0");
  }
  if (!(gain_e_per_dn >= 0.0) || !std::isfinite(gain_e_per_dn)) {
    fail("gain_e_per_dn: expected a finite number >= 0");
  }
  if (threads < 0) fail("threads: expected >= 0 (0 = all hardware threads)");
}

void CheckRawImage(const cv::Mat& raw, const CameraUnit& unit,
                   const std::string& name) {
  CheckRawImage(raw, unit.sensor().width_px, unit.sensor().height_px, name,
                "the unit's sensor");
}

SubImageSpot FindSpotInEye(const cv::Mat& raw, const CameraUnit& unit,
                           int eye_id, const SpotDetectionOptions& options) {
  options.Check();
  CheckRawImage(raw, unit);
  return FindSpotChecked(raw, unit.eye(eye_id), options,
                         SaturationLevel(raw, options));
}

std::vector<SubImageSpot> FindSpots(const cv::Mat& raw, const CameraUnit& unit,
                                    const SpotDetectionOptions& options) {
  options.Check();
  CheckRawImage(raw, unit);
  const double saturation = SaturationLevel(raw, options);
  std::vector<SubImageSpot> spots(unit.eyes().size());
  const int threads = options.threads > 0 ? options.threads : HardwareThreads();
  ParallelFor(spots.size(), threads, [&](size_t i) {
    spots[i] = FindSpotChecked(raw, unit.eyes()[i], options, saturation);
  });
  return spots;
}

SpotImageSummary SummariseSpots(const std::vector<SubImageSpot>& spots) {
  SpotImageSummary summary;
  std::vector<const SubImageSpot*> multiple, saturated;
  for (const SubImageSpot& spot : spots) {
    switch (spot.status) {
      case SpotStatus::kFound:
        summary.eyes.push_back(spot.eye);
        break;
      case SpotStatus::kMultipleSpots:
        multiple.push_back(&spot);
        break;
      case SpotStatus::kSaturated:
        saturated.push_back(&spot);
        break;
      case SpotStatus::kNoSpot:
        break;
    }
  }
  std::sort(summary.eyes.begin(), summary.eyes.end());
  summary.found = static_cast<int>(summary.eyes.size());
  const auto eye_ids = [](const std::vector<const SubImageSpot*>& list) {
    std::vector<int> ids;
    for (const SubImageSpot* spot : list) ids.push_back(spot->eye);
    return ids;
  };
  if (summary.eyes.empty() && multiple.empty() && saturated.empty()) {
    summary.message = "no spot found in any sub-image";
  } else if (!multiple.empty()) {
    summary.message = "two or more spots in the image (eye" +
                      std::string(multiple.size() > 1 ? "s " : " ") +
                      JoinComma(eye_ids(multiple)) +
                      "): " + multiple.front()->message;
  } else if (!saturated.empty()) {
    const SubImageSpot& first = *saturated.front();
    summary.message = "saturated spot in eye " + std::to_string(first.eye) +
                      " (peak " + Number(first.peak_dn, 0) + " DN";
    if (saturated.size() > 1) {
      const std::vector<int> ids = eye_ids(saturated);
      summary.message +=
          "; also eye" + std::string(ids.size() > 2 ? "s " : " ") +
          JoinComma(std::vector<int>(ids.begin() + 1, ids.end()));
    }
    summary.message += "): reduce exposure";
  } else {
    summary.ok = true;
    summary.message = "spot found in " + std::to_string(summary.found) +
                      " sub-image" + (summary.found == 1 ? "" : "s") + " (eye" +
                      (summary.found == 1 ? " " : "s ") +
                      JoinComma(summary.eyes) + ")";
  }
  return summary;
}

}  // namespace omma
