#include "measure/depth_fusion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace omma {
namespace {

// Bilinear fusion needs its four neighbours within this relative spread.
constexpr float kBilinearAgreement = 0.05f;

using RoiPixel = std::optional<size_t>;

// The fused inverse range of one method (`inverse` over the ROI) at a
// panorama pixel whose x2 has the four neighbours `corners` (top-left,
// top-right, bottom-left, bottom-right), the fractions (fx, fy) between
// them and the nearest pixel `nearest`; NaN where there is none.
float FusedInverseRange(const float* inverse, const RoiPixel (&corners)[4],
                        const RoiPixel& nearest, float fx, float fy) {
  float value = std::numeric_limits<float>::quiet_NaN();
  bool bilinear = true;
  float lo = std::numeric_limits<float>::infinity(), hi = 0.0f;
  float corner_values[4];
  for (int k = 0; k < 4; ++k) {
    if (!corners[k] || std::isnan(inverse[*corners[k]])) {
      bilinear = false;
      break;
    }
    corner_values[k] = inverse[*corners[k]];
    lo = std::min(lo, corner_values[k]);
    hi = std::max(hi, corner_values[k]);
  }
  if (bilinear && hi - lo <= kBilinearAgreement * lo) {
    const float top =
        corner_values[0] + fx * (corner_values[1] - corner_values[0]);
    const float bottom =
        corner_values[2] + fx * (corner_values[3] - corner_values[2]);
    value = top + fy * (bottom - top);
  } else if (nearest && !std::isnan(inverse[*nearest])) {
    value = inverse[*nearest];
  }
  return value;
}

}  // namespace

void FuseEyeDepths(const Panorama& panorama, int id, const EyeDepths& depths,
                   size_t methods, DepthMap* out) {
  const cv::Rect& roi = depths.roi;
  const size_t area = static_cast<size_t>(roi.area());
  const int size = panorama.geometry().size;
  const auto at = [&](int x, int y) -> RoiPixel {
    if (x < roi.x || y < roi.y || x >= roi.br().x || y >= roi.br().y) {
      return std::nullopt;
    }
    return static_cast<size_t>(y - roi.y) * roi.width + (x - roi.x);
  };
  for (int index : panorama.PixelsOf(id)) {
    const int u = index % size, v = index / size;
    const cv::Vec2f x2 = panorama.upright().at<cv::Vec2f>(v, u);
    const int x0 = static_cast<int>(std::floor(x2[0]));
    const int y0 = static_cast<int>(std::floor(x2[1]));
    const float fx = x2[0] - x0, fy = x2[1] - y0;
    const RoiPixel nearest = at(static_cast<int>(std::lround(x2[0])),
                                static_cast<int>(std::lround(x2[1])));
    if (nearest) out->unit_n3.at<int16_t>(v, u) = depths.n3[*nearest];
    const RoiPixel corners[4] = {at(x0, y0), at(x0 + 1, y0), at(x0, y0 + 1),
                                 at(x0 + 1, y0 + 1)};
    for (size_t m = 0; m < methods; ++m) {
      const float value = FusedInverseRange(&depths.inverse_range[m * area],
                                            corners, nearest, fx, fy);
      if (!std::isnan(value)) out->range_mm[m].at<float>(v, u) = 1.0f / value;
    }
    if (nearest && depths.eyes_used[*nearest] > 0 &&
        !std::isnan(out->range_mm[0].at<float>(v, u))) {
      out->confidence.at<float>(v, u) = depths.confidence[*nearest];
      out->eyes_used.at<uint8_t>(v, u) = depths.eyes_used[*nearest];
    }
  }
}

}  // namespace omma
