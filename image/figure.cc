#include "image/figure.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace omma {
namespace {

// The 256 entries of `map`, BGR, as a 1 x 256 image.
cv::Mat ColourMapTable(int opencv_map) {
  cv::Mat ramp(1, 256, CV_8U);
  for (int i = 0; i < 256; ++i)
    ramp.at<uint8_t>(0, i) = static_cast<uint8_t>(i);
  cv::Mat table;
  cv::applyColorMap(ramp, table, opencv_map);
  return table;
}

}  // namespace

void DrawLabel(cv::Mat& image, const std::string& text, cv::Point at,
               double scale, const cv::Scalar& colour, int thickness) {
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour,
              thickness, cv::LINE_AA);
}

cv::Scalar MapColour(ColourMap map, double t) {
  static const cv::Mat viridis = ColourMapTable(cv::COLORMAP_VIRIDIS);
  static const cv::Mat turbo = ColourMapTable(cv::COLORMAP_TURBO);
  const cv::Mat& table = map == ColourMap::kViridis ? viridis : turbo;
  const int i = std::clamp(static_cast<int>(std::lround(255.0 * t)), 0, 255);
  const cv::Vec3b c = table.at<cv::Vec3b>(0, i);
  return cv::Scalar(c[0], c[1], c[2]);
}

void DrawColourBar(cv::Mat& canvas, const ColourBarStyle& style,
                   const std::function<cv::Scalar(double)>& colour,
                   const std::vector<ColourBarTick>& ticks) {
  const cv::Rect& bar = style.bar;
  const int last_row = std::max(1, bar.height - 1);
  const int right = bar.x + bar.width - 1;
  for (int y = 0; y < bar.height; ++y) {
    const double fraction = static_cast<double>(bar.height - 1 - y) / last_row;
    cv::line(canvas, cv::Point(bar.x, bar.y + y), cv::Point(right, bar.y + y),
             colour(fraction));
  }
  const double font = style.font;
  for (const ColourBarTick& tick : ticks) {
    const int y =
        bar.y +
        static_cast<int>(std::lround((1.0 - tick.fraction) * (bar.height - 1)));
    cv::line(canvas, cv::Point(right, y),
             cv::Point(right + static_cast<int>(8 * font) + 2, y), style.ink,
             style.thickness);
    DrawLabel(canvas, tick.label,
              cv::Point(right + static_cast<int>(14 * font) + 4,
                        y + static_cast<int>(10 * font)),
              0.8 * font, style.ink, style.thickness);
  }
}

TitledPicture::TitledPicture(const cv::Mat& picture, const std::string& title)
    : font_(std::max(picture.rows, 200) / 900.0),
      thickness_(std::max(1, static_cast<int>(std::lround(font_ * 2)))) {
  const int top = static_cast<int>(45 * font_) + 10;
  const int right = static_cast<int>(210 * font_) + 20;
  canvas_ = cv::Mat(picture.rows + top, picture.cols + right, CV_8UC3,
                    cv::Scalar(0, 0, 0));
  picture_ = cv::Rect(0, top, picture.cols, picture.rows);
  picture.copyTo(canvas_(picture_));
  DrawLabel(canvas_, title, cv::Point(5, top - 10), font_,
            cv::Scalar(255, 255, 255), thickness_);
}

void TitledPicture::AddColourBar(
    const std::function<cv::Scalar(double)>& colour,
    const std::vector<ColourBarTick>& ticks) {
  ColourBarStyle style;
  style.bar =
      cv::Rect(picture_.width + static_cast<int>(15 * font_) + 5,
               picture_.y + picture_.height / 10,
               static_cast<int>(30 * font_) + 7, picture_.height * 8 / 10);
  style.font = font_;
  style.thickness = thickness_;
  style.ink = cv::Scalar(255, 255, 255);
  DrawColourBar(canvas_, style, colour, ticks);
}

cv::Mat ScaleToWidth(const cv::Mat& picture, int width_px) {
  const double scale = static_cast<double>(width_px) / picture.cols;
  cv::Mat out;
  cv::resize(picture, out, cv::Size(), scale, scale, cv::INTER_AREA);
  return out;
}

cv::Mat TileRows(const std::vector<std::vector<cv::Mat>>& rows) {
  int width = 0, height = 0;
  std::vector<int> row_heights;
  for (const auto& row : rows) {
    int w = 0, h = 0;
    for (const cv::Mat& m : row) {
      w += m.cols;
      h = std::max(h, m.rows);
    }
    width = std::max(width, w);
    row_heights.push_back(h);
    height += h;
  }
  cv::Mat canvas(height, width, CV_8UC3, cv::Scalar(0, 0, 0));
  int y = 0;
  for (size_t r = 0; r < rows.size(); ++r) {
    int x = 0;
    for (const cv::Mat& m : rows[r]) {
      m.copyTo(canvas(cv::Rect(x, y, m.cols, m.rows)));
      x += m.cols;
    }
    y += row_heights[r];
  }
  return canvas;
}

}  // namespace omma
