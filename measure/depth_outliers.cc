#include "measure/depth_outliers.h"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

#include "model/statistics.h"

namespace omma {
namespace {

// Inverse ranges within one window may differ by this fraction.
constexpr float kMaxWindowJump = 0.2f;
// An outlier differs by more than this fraction from the median of the
// pixels kOutlierRingPx around it.
constexpr float kMaxOutlierJump = 0.08f;
constexpr int kOutlierRingPx = 2;
// The median needs this many matched pixels on the ring.
constexpr int kMinRingPixels = 3;

// The mean refined inverse range of every matched core pixel over the
// ROI, NaN elsewhere.
cv::Mat MeanInverseRanges(const ReferenceCore& core,
                          const InverseRangeHypotheses& hypotheses,
                          const std::vector<RefinedMatches>& refined,
                          const std::vector<KeptPartners>& kept) {
  const cv::Rect& roi = core.roi;
  cv::Mat inverse(roi.size(), CV_32FC1,
                  cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  for (size_t c = 0; c < core.core.size(); ++c) {
    if (kept[c].count == 0) continue;
    double w = 0.0;
    for (int s = 0; s < kept[c].count; ++s) {
      w += hypotheses.W(refined[c][s].index);
    }
    const int i = core.core[c];
    inverse.at<float>(i / roi.width, i % roi.width) =
        static_cast<float>(w / kept[c].count);
  }
  return inverse;
}

// True when the inverse range at (x, y) differs from the median of the
// matched pixels kOutlierRingPx around it by more than kMaxOutlierJump.
bool IsOutlier(const cv::Mat& inverse, int x, int y) {
  const int d = kOutlierRingPx;
  const float w = inverse.at<float>(y, x);
  std::vector<double> ring;
  ring.reserve(8);
  for (const auto& [dx, dy] : {std::pair<int, int>{-d, -d},
                               {0, -d},
                               {d, -d},
                               {-d, 0},
                               {d, 0},
                               {-d, d},
                               {0, d},
                               {d, d}}) {
    const int xx = x + dx, yy = y + dy;
    if (xx < 0 || yy < 0 || xx >= inverse.cols || yy >= inverse.rows) continue;
    const float v = inverse.at<float>(yy, xx);
    if (!std::isnan(v)) ring.push_back(v);
  }
  if (static_cast<int>(ring.size()) < kMinRingPixels) return false;
  // In float, as the inverse ranges are.
  const auto median = static_cast<float>(UpperMedian(std::move(ring)));
  return std::abs(w - median) > kMaxOutlierJump * w;
}

}  // namespace

void RejectOutliersAndDepthEdges(const ReferenceCore& core,
                                 const InverseRangeHypotheses& hypotheses,
                                 const std::vector<RefinedMatches>& refined,
                                 std::vector<KeptPartners>* kept) {
  const cv::Rect& roi = core.roi;
  const cv::Mat inverse = MeanInverseRanges(core, hypotheses, refined, *kept);
  // The surviving pixels' w, -FLT_MAX / FLT_MAX elsewhere, so that a
  // window's maximum and minimum skip the rest.
  cv::Mat high(roi.size(), CV_32FC1, cv::Scalar(-FLT_MAX));
  cv::Mat low(roi.size(), CV_32FC1, cv::Scalar(FLT_MAX));
  for (size_t c = 0; c < core.core.size(); ++c) {
    if ((*kept)[c].count == 0) continue;
    const int i = core.core[c];
    const int y = i / roi.width, x = i % roi.width;
    if (IsOutlier(inverse, x, y)) {
      (*kept)[c].count = 0;
      continue;
    }
    high.at<float>(y, x) = inverse.at<float>(y, x);
    low.at<float>(y, x) = inverse.at<float>(y, x);
  }
  const int h = core.window.half;
  const cv::Mat window =
      cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * h + 1, 2 * h + 1));
  cv::Mat window_max, window_min;
  cv::dilate(high, window_max, window);
  cv::erode(low, window_min, window);
  for (size_t c = 0; c < core.core.size(); ++c) {
    if ((*kept)[c].count == 0) continue;
    const int i = core.core[c];
    const int y = i / roi.width, x = i % roi.width;
    if (window_max.at<float>(y, x) - window_min.at<float>(y, x) >
        kMaxWindowJump * high.at<float>(y, x)) {
      (*kept)[c].count = 0;
    }
  }
}

}  // namespace omma
