#include "measure/depth_outputs.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "image/figure.h"
#include "image/png_codec.h"
#include "model/file_io.h"
#include "model/parallel.h"
#include "model/statistics.h"

namespace omma {
namespace {

// The percentiles that set the colour scale.
constexpr double kNearPercentile = 0.01;
constexpr double kFarPercentile = 0.99;

// The largest 1, 2, 5 x 10^k <= value (down) or smallest >= value (up).
double NiceValue(double value, bool up) {
  const double decade = std::pow(10.0, std::floor(std::log10(value)));
  const double steps[] = {1.0, 2.0, 5.0, 10.0};
  if (up) {
    for (double s : steps) {
      if (s * decade >= value * (1.0 - 1e-9)) return s * decade;
    }
    return 10.0 * decade;
  }
  for (int i = 3; i >= 0; --i) {
    if (steps[i] * decade <= value * (1.0 + 1e-9)) return steps[i] * decade;
  }
  return decade;
}

std::string MetresLabel(double mm) {
  char text[32];
  const double m = mm / 1000.0;
  if (m >= 1.0) {
    std::snprintf(text, sizeof(text), "%g m", m);
  } else {
    std::snprintf(text, sizeof(text), "%.2g m", m);
  }
  return text;
}

std::string EncodeTiffBytes(const cv::Mat& image, const std::string& name) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".tiff", image, bytes)) {
    throw FormatError(name + ": cannot encode the image as TIFF");
  }
  return std::string(bytes.begin(), bytes.end());
}

// PNG bytes (image/png_codec.h); errors name the output file.
std::string EncodePngBytes(const cv::Mat& image, const std::string& name) {
  try {
    return EncodePng(image);
  } catch (const std::runtime_error& e) {
    throw FormatError(name + ": " + e.what());
  }
}

// points.ply: binary little-endian, x y z (mm, rig frame: the panorama's
// PointAt) and the reconstructed image's grey as the colour, one vertex
// per pixel with a range in `range` (row-major); their number in `count`.
std::string PointCloudPly(const DepthMap& map, const cv::Mat& range,
                          size_t* count) {
  const std::string header_start =
      "ply\nformat binary_little_endian 1.0\ncomment omma reconstruct: rig "
      "frame, mm\nelement vertex ";
  const std::string header_end =
      "\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "end_header\n";
  constexpr size_t kRecord = 15;
  *count = 0;
  for (int v = 0; v < range.rows; ++v) {
    for (int u = 0; u < range.cols; ++u)
      *count += !std::isnan(range.at<float>(v, u));
  }
  std::string file = header_start + std::to_string(*count) + header_end;
  size_t at = file.size();
  file.resize(at + *count * kRecord);
  for (int v = 0; v < range.rows; ++v) {
    for (int u = 0; u < range.cols; ++u) {
      const float rho = range.at<float>(v, u);
      if (std::isnan(rho)) continue;
      const Eigen::Vector3f p =
          map.panorama.PointAt(u, v, static_cast<double>(rho)).cast<float>();
      std::memcpy(&file[at], p.data(), 12);
      const char grey = static_cast<char>(map.reconstructed.at<uint8_t>(v, u));
      file[at + 12] = file[at + 13] = file[at + 14] = grey;
      at += kRecord;
    }
  }
  return file;
}

// reconstruction.json without the caller's summary.
nlohmann::json ReconstructionInfo(const DepthMap& map, const cv::Mat& range,
                                  const std::string& method, size_t points) {
  const auto [near, far] = DepthPictureRange(range);
  return {{"format", "omma.reconstruction"},
          {"version", 1},
          {"method", method},
          {"panorama",
           {{"projection", "azimuthal-equidistant about the rig's +z"},
            {"size_px", map.panorama.geometry().size},
            {"pixel_angle_deg",
             map.panorama.geometry().pixel_angle_rad * 180.0 / M_PI}}},
          {"pixels_owned", map.stats.panorama_pixels},
          {"pixels_with_depth", map.stats.matched_pixels},
          {"points", points},
          {"colour_scale_mm", {near, far}},
          {"seconds",
           {{"cells", map.stats.seconds_cells},
            {"matching", map.stats.seconds_matching},
            {"image", map.stats.seconds_image}}},
          {"files",
           {{"reconstructed", "reconstructed.png"},
            {"depth_picture", "depth.png"},
            {"depth_mm", "depth.tiff"},
            {"confidence", "confidence.png"},
            {"points", "points.ply"}}}};
}

}  // namespace

std::pair<double, double> DepthPictureRange(const cv::Mat& range_mm) {
  std::vector<double> values;
  for (int v = 0; v < range_mm.rows; v += 2) {
    const float* row = range_mm.ptr<float>(v);
    for (int u = 0; u < range_mm.cols; u += 2) {
      if (std::isfinite(row[u]) && row[u] > 0.0f) values.push_back(row[u]);
    }
  }
  if (values.empty()) return {1000.0, 10000.0};
  double near = NiceValue(LowerQuantile(values, kNearPercentile), false);
  double far =
      NiceValue(LowerQuantile(std::move(values), kFarPercentile), true);
  if (far <= near) far = NiceValue(near * 1.01, true);
  return {near, far};
}

cv::Mat DepthPicture(const cv::Mat& range_mm, const std::string& title,
                     double near_mm, double far_mm) {
  if (!(near_mm > 0.0) || !(far_mm > near_mm)) {
    std::tie(near_mm, far_mm) = DepthPictureRange(range_mm);
  }
  const double log_span = std::log(far_mm / near_mm);
  cv::Mat levels(range_mm.size(), CV_8UC1, cv::Scalar(0));
  cv::Mat valid(range_mm.size(), CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < range_mm.rows; ++v) {
    const float* in = range_mm.ptr<float>(v);
    uint8_t* out = levels.ptr<uint8_t>(v);
    uint8_t* ok = valid.ptr<uint8_t>(v);
    for (int u = 0; u < range_mm.cols; ++u) {
      if (!std::isfinite(in[u]) || !(in[u] > 0.0f)) continue;
      const double t =
          std::clamp(std::log(in[u] / near_mm) / log_span, 0.0, 1.0);
      out[u] = static_cast<uint8_t>(std::lround(255.0 * t));
      ok[u] = 255;
    }
  }
  cv::Mat coloured;
  cv::applyColorMap(levels, coloured, cv::COLORMAP_TURBO);
  cv::Mat map(range_mm.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  coloured.copyTo(map, valid);

  TitledPicture picture(map, title);
  // The scale bar: near at the bottom, far at the top; ticks at 1, 2 and 5
  // x 10^k mm.
  std::vector<ColourBarTick> ticks;
  for (double decade = std::pow(10.0, std::floor(std::log10(near_mm)));
       decade <= far_mm; decade *= 10.0) {
    for (double s : {1.0, 2.0, 5.0}) {
      const double value = s * decade;
      if (value < near_mm * (1 - 1e-9) || value > far_mm * (1 + 1e-9)) continue;
      ticks.push_back(
          {std::log(value / near_mm) / log_span, MetresLabel(value)});
    }
  }
  picture.AddColourBar([](double f) { return MapColour(ColourMap::kTurbo, f); },
                       ticks);
  return picture.image();
}

void WriteReconstruction(const AtomicDirectory& out, const DepthMap& map,
                         size_t method_index, const nlohmann::json& summary,
                         int threads) {
  const cv::Mat& range = map.range_mm.at(method_index);
  const std::string method = MethodName(map.methods.at(method_index));
  // The files are independent: encoded and written in parallel.
  std::vector<std::function<void()>> jobs;
  jobs.push_back([&] {
    WriteFileAtomically(out.FilePath("reconstructed.png"),
                        EncodePngBytes(map.reconstructed, "reconstructed.png"));
  });
  jobs.push_back([&] {
    WriteFileAtomically(
        out.FilePath("depth.png"),
        EncodePngBytes(DepthPicture(range, "range from the reference eye (" +
                                               method + ")"),
                       "depth.png"));
  });
  jobs.push_back([&] {
    cv::Mat range_zero = range.clone();
    cv::patchNaNs(range_zero, 0.0);
    WriteFileAtomically(out.FilePath("depth.tiff"),
                        EncodeTiffBytes(range_zero, "depth.tiff"));
    cv::Mat confidence;
    map.confidence.convertTo(confidence, CV_8U, 255.0);
    WriteFileAtomically(out.FilePath("confidence.png"),
                        EncodePngBytes(confidence, "confidence.png"));
  });
  size_t count = 0;
  jobs.push_back([&] {
    WriteFileAtomically(out.FilePath("points.ply"),
                        PointCloudPly(map, range, &count));
  });
  ParallelFor(jobs.size(), threads, [&](size_t i) { jobs[i](); });
  nlohmann::json info = ReconstructionInfo(map, range, method, count);
  info.update(summary);
  WriteJsonFile(out.FilePath("reconstruction.json"), info);
}

}  // namespace omma
