#include "image/figure.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace omma {
namespace {

cv::Vec3b Bgr(const cv::Scalar& s) {
  return cv::Vec3b(static_cast<uint8_t>(s[0]), static_cast<uint8_t>(s[1]),
                   static_cast<uint8_t>(s[2]));
}

// Blue at fraction 1, red at 0.
cv::Scalar BlueToRed(double f) {
  return cv::Scalar(std::round(255 * f), 0, std::round(255 * (1 - f)));
}

TEST(FigureTest, MapColourIsOpenCvsTableEntryAndClamps) {
  cv::Mat ramp(1, 256, CV_8U);
  for (int i = 0; i < 256; ++i)
    ramp.at<uint8_t>(0, i) = static_cast<uint8_t>(i);
  cv::Mat turbo;
  cv::applyColorMap(ramp, turbo, cv::COLORMAP_TURBO);
  for (int i : {0, 64, 128, 255}) {
    EXPECT_EQ(Bgr(MapColour(ColourMap::kTurbo, i / 255.0)),
              turbo.at<cv::Vec3b>(0, i));
  }
  EXPECT_EQ(MapColour(ColourMap::kViridis, -1.0),
            MapColour(ColourMap::kViridis, 0.0));
  EXPECT_EQ(MapColour(ColourMap::kViridis, 2.0),
            MapColour(ColourMap::kViridis, 1.0));
  EXPECT_NE(MapColour(ColourMap::kViridis, 0.0),
            MapColour(ColourMap::kViridis, 1.0));
}

TEST(FigureTest, AColourBarRunsFromOneAtTheTopToZeroAtTheBottom) {
  cv::Mat canvas(40, 80, CV_8UC3, cv::Scalar(255, 255, 255));
  ColourBarStyle style;
  style.bar = cv::Rect(10, 5, 6, 21);
  DrawColourBar(canvas, style, BlueToRed, {{1.0, "hi"}, {0.0, "lo"}});
  // The ticks start on the bar's right column.
  for (int x = 10; x < 15; ++x) {
    EXPECT_EQ(canvas.at<cv::Vec3b>(5, x), Bgr(BlueToRed(1.0)));
    EXPECT_EQ(canvas.at<cv::Vec3b>(25, x), Bgr(BlueToRed(0.0)));
  }
  for (int x = 10; x < 16; ++x) {
    EXPECT_EQ(canvas.at<cv::Vec3b>(15, x), Bgr(BlueToRed(0.5)));
  }
  // Nothing left of the bar, nor above or below it; the ticks in ink right
  // of it at the top and bottom rows.
  EXPECT_EQ(canvas.at<cv::Vec3b>(15, 9), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(canvas.at<cv::Vec3b>(4, 12), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(canvas.at<cv::Vec3b>(26, 12), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(canvas.at<cv::Vec3b>(5, 18), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(canvas.at<cv::Vec3b>(25, 18), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(canvas.at<cv::Vec3b>(15, 18), cv::Vec3b(255, 255, 255));
}

TEST(FigureTest, ATitledPictureKeepsThePictureAndWritesItsTitleAbove) {
  // 900 rows: font scale 1, a 55 px title band, a 230 px margin.
  cv::Mat picture(900, 600, CV_8UC3, cv::Scalar(10, 20, 30));
  TitledPicture titled(picture, "title");
  const cv::Mat& image = titled.image();
  ASSERT_EQ(image.size(), cv::Size(600 + 230, 900 + 55));
  EXPECT_EQ(cv::norm(image(cv::Rect(0, 55, 600, 900)), picture, cv::NORM_INF),
            0.0);
  EXPECT_GT(cv::countNonZero(image(cv::Rect(0, 0, 600, 55)).reshape(1)), 0);
  EXPECT_EQ(cv::countNonZero(image(cv::Rect(600, 0, 230, 955)).reshape(1)), 0);
  titled.AddColourBar(BlueToRed, {{0.5, "0"}});
  // The bar spans the middle 80 % of the picture's rows.
  EXPECT_EQ(image.at<cv::Vec3b>(55 + 90, 630), Bgr(BlueToRed(1.0)));
  EXPECT_EQ(image.at<cv::Vec3b>(55 + 90 + 719, 630), Bgr(BlueToRed(0.0)));
  EXPECT_EQ(image.at<cv::Vec3b>(55 + 89, 630), cv::Vec3b(0, 0, 0));
}

TEST(FigureTest, PanelsAreScaledAndTiledInRows) {
  const cv::Mat wide =
      ScaleToWidth(cv::Mat(200, 400, CV_8UC3, cv::Scalar(1, 1, 1)), 100);
  EXPECT_EQ(wide.size(), cv::Size(100, 50));
  const cv::Mat a(30, 40, CV_8UC3, cv::Scalar(1, 2, 3));
  const cv::Mat b(20, 50, CV_8UC3, cv::Scalar(4, 5, 6));
  const cv::Mat tiled = TileRows({{a, b}, {b}});
  ASSERT_EQ(tiled.size(), cv::Size(90, 50));
  EXPECT_EQ(tiled.at<cv::Vec3b>(0, 0), cv::Vec3b(1, 2, 3));
  EXPECT_EQ(tiled.at<cv::Vec3b>(0, 40), cv::Vec3b(4, 5, 6));
  EXPECT_EQ(tiled.at<cv::Vec3b>(25, 40), cv::Vec3b(0, 0, 0));  // padding
  EXPECT_EQ(tiled.at<cv::Vec3b>(30, 0), cv::Vec3b(4, 5, 6));
  EXPECT_EQ(tiled.at<cv::Vec3b>(30, 50), cv::Vec3b(0, 0, 0));
}

}  // namespace
}  // namespace omma
