// The pieces of omma's raster figures (the inspect report's PNGs, the depth
// pictures of omma reconstruct and omma eval depth): labels, colour maps,
// colour bars, a titled picture with room for its bar, and panels scaled and
// tiled into one figure. BGR 8-bit images throughout.
#ifndef OMMA_IMAGE_FIGURE_H_
#define OMMA_IMAGE_FIGURE_H_

#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace omma {

// Text in OpenCV's Hershey simplex font, anti-aliased; `at` is the left end
// of its baseline.
void DrawLabel(cv::Mat& image, const std::string& text, cv::Point at,
               double scale, const cv::Scalar& colour, int thickness = 1);

// OpenCV's colour maps that the figures use.
enum class ColourMap { kViridis, kTurbo };

// The colour of t in [0, 1] (clamped) on `map`: the map's entry
// round(255 t), as cv::applyColorMap gives it.
cv::Scalar MapColour(ColourMap map, double t);

// A vertical colour bar: its pixels and how its ticks are written.
struct ColourBarStyle {
  cv::Rect bar;       // the bar's pixels: the top row is 1, the bottom 0
  double font = 0.5;  // sizes: tick length 8 font + 2 px, label scale
                      // 0.8 font, label 14 font + 4 px right of the bar
  int thickness = 1;  // of the ticks and the labels
  cv::Scalar ink{0, 0, 0};
};
struct ColourBarTick {
  double fraction;  // 0 at the bar's bottom row, 1 at its top row
  std::string label;
};

// Draws a bar whose row at fraction f (linear from the bottom row's 0 to
// the top row's 1) has colour(f), and a tick with its label right of the
// bar at each of `ticks`.
void DrawColourBar(cv::Mat& canvas, const ColourBarStyle& style,
                   const std::function<cv::Scalar(double)>& colour,
                   const std::vector<ColourBarTick>& ticks);

// A picture on black with its title above in white and room on its right
// for a colour bar, every size proportional to the picture's height (font
// scale max(rows, 200) / 900): the frame of the depth and error pictures.
class TitledPicture {
 public:
  TitledPicture(const cv::Mat& picture, const std::string& title);
  // A colour bar over the middle 80 % of the picture's height in the
  // right margin (DrawColourBar, white ticks).
  void AddColourBar(const std::function<cv::Scalar(double)>& colour,
                    const std::vector<ColourBarTick>& ticks);
  const cv::Mat& image() const { return canvas_; }

 private:
  cv::Mat canvas_;
  cv::Rect picture_;
  double font_;
  int thickness_;
};

// `picture` resized (area averaging) to `width_px` wide, its aspect kept.
cv::Mat ScaleToWidth(const cv::Mat& picture, int width_px);

// Rows of panels side by side, each row as tall as its tallest panel, the
// rest black.
cv::Mat TileRows(const std::vector<std::vector<cv::Mat>>& rows);

}  // namespace omma

#endif  // OMMA_IMAGE_FIGURE_H_
