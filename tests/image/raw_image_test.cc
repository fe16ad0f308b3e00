#include "image/raw_image.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "model/file_io.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

void ExpectFormatErrorNaming(const std::string& path,
                             const std::string& expected_part) {
  try {
    ReadRawImage(path);
    FAIL() << path << " was read";
  } catch (const FormatError& e) {
    EXPECT_TRUE(Contains(e.what(), path)) << e.what();
    EXPECT_TRUE(Contains(e.what(), expected_part)) << e.what();
  }
}

TEST(RawImageTest, RejectsMissingEmptyCorruptFilesAndFolders) {
  ScopedTestDir dir;
  const std::string empty = dir.File("empty.png");
  const std::string corrupt = dir.File("corrupt.png");
  std::ofstream(empty).close();
  {
    // A PNG signature followed by garbage.
    std::ofstream out(corrupt, std::ios::binary);
    out << "\x89PNG\r\n\x1a\n" << std::string(200, 'x');
  }
  ExpectFormatErrorNaming(dir.File("missing.png"), "missing.png");
  ExpectFormatErrorNaming(empty, "empty file");
  ExpectFormatErrorNaming(corrupt, "truncated PNG");
  ExpectFormatErrorNaming(dir.path(), "is a folder");
}

TEST(RawImageTest, ReadsGreyAndColourInEveryFormat) {
  ScopedTestDir dir;
  cv::Mat grey16(30, 40, CV_16UC1);
  cv::randu(grey16, 0, 65535);
  for (const char* name : {"grey16.png", "grey16.tiff"}) {
    ASSERT_TRUE(cv::imwrite(dir.File(name), grey16));
    const cv::Mat back = ReadRawImage(dir.File(name));
    ASSERT_EQ(back.type(), CV_16UC1) << name;
    EXPECT_EQ(cv::countNonZero(back != grey16), 0) << name;
  }
  cv::Mat grey8(30, 40, CV_8UC1);
  cv::randu(grey8, 0, 255);
  ASSERT_TRUE(cv::imwrite(dir.File("grey8.pgm"), grey8));
  EXPECT_EQ(cv::countNonZero(ReadRawImage(dir.File("grey8.pgm")) != grey8), 0);

  const cv::Mat colour(30, 40, CV_8UC3, cv::Scalar(100, 100, 100));
  for (const char* name : {"colour.png", "colour.jpg", "colour.tif"}) {
    ASSERT_TRUE(cv::imwrite(dir.File(name), colour));
    const cv::Mat grey = ReadRawImage(dir.File(name));
    ASSERT_EQ(grey.type(), CV_8UC1) << name;
    // JPEG is lossy: within a grey level of a flat colour.
    EXPECT_NEAR(grey.at<uint8_t>(5, 5), 100, 1) << name;
  }
}

TEST(RawImageTest, CheckNamesTheImageAndTheExpectedSize) {
  const cv::Mat small(10, 20, CV_8UC1, cv::Scalar(0));
  try {
    CheckRawImage(small, 64, 48, "a.png", "the unit's sensor");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_TRUE(Contains(e.what(), "a.png: expected a 64 x 48")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "got 20 x 10")) << e.what();
  }
  EXPECT_NO_THROW(CheckRawImage(small, 20, 10, "a.png", "the unit's sensor"));
}

TEST(RawImageTest, NaturalOrderComparesDigitRunsAsNumbers) {
  std::vector<std::string> names = {"img10.png",    "img2.png",  "img1.png",
                                    "IMG_0003.tif", "img02.png", "b.png",
                                    "a.png"};
  std::sort(names.begin(), names.end(), NaturalLess);
  const std::vector<std::string> expected = {
      "IMG_0003.tif", "a.png",    "b.png",    "img1.png",
      "img02.png",    "img2.png", "img10.png"};
  EXPECT_EQ(names, expected);
  EXPECT_FALSE(NaturalLess("x.png", "x.png"));
}

TEST(RawImageTest, ListsOnlyImagesInNaturalOrder) {
  ScopedTestDir dir;
  const cv::Mat image(4, 4, CV_8UC1, cv::Scalar(7));
  for (const char* name : {"shot10.png", "shot9.PNG", "shot1.tiff"}) {
    ASSERT_TRUE(cv::imwrite(dir.File(name), image));
  }
  std::ofstream(dir.File("notes.txt")) << "not an image";
  std::filesystem::create_directory(dir.File("sub.png"));
  const std::vector<std::string> paths = ListImageFiles(dir.path());
  ASSERT_EQ(paths.size(), 3u);
  EXPECT_EQ(std::filesystem::path(paths[0]).filename(), "shot1.tiff");
  EXPECT_EQ(std::filesystem::path(paths[1]).filename(), "shot9.PNG");
  EXPECT_EQ(std::filesystem::path(paths[2]).filename(), "shot10.png");

  ScopedTestDir empty_dir;
  EXPECT_THROW(ListImageFiles(empty_dir.path()), FormatError);
  EXPECT_THROW(ListImageFiles(dir.File("missing")), FormatError);
}

// A vignetted target through a dark offset reads flat after correction.
TEST(RawImageTest, FlatAndDarkCorrectionFlattensVignetting) {
  constexpr int kSize = 32;
  constexpr double kDarkDn = 100.0;
  cv::Mat dark(kSize, kSize, CV_16UC1, cv::Scalar(kDarkDn));
  cv::Mat flat(kSize, kSize, CV_16UC1), raw(kSize, kSize, CV_16UC1);
  for (int r = 0; r < kSize; ++r) {
    for (int c = 0; c < kSize; ++c) {
      const double vignetting = 1.0 - 0.5 * (r + c) / (2.0 * kSize);
      flat.at<uint16_t>(r, c) =
          static_cast<uint16_t>(kDarkDn + 40000 * vignetting);
      raw.at<uint16_t>(r, c) =
          static_cast<uint16_t>(kDarkDn + 20000 * vignetting);
    }
  }
  flat.at<uint16_t>(0, 0) = static_cast<uint16_t>(kDarkDn);  // a dead pixel
  const FlatDarkCorrection correction(flat, dark, "flat.png", "dark.png");
  const cv::Mat corrected = correction.Apply(raw, "raw.png");
  double low, high;
  cv::Mat lit = corrected > 0;
  cv::minMaxLoc(corrected, &low, &high, nullptr, nullptr, lit);
  // Constant within the rounding of raw and flat (a part in 2e4).
  constexpr double kFlatnessDn = 3.0;
  EXPECT_LT(high - low, kFlatnessDn);
  EXPECT_EQ(corrected.at<uint16_t>(0, 0), 0);

  const cv::Mat other(kSize + 1, kSize, CV_16UC1, cv::Scalar(0));
  EXPECT_THROW(correction.Apply(other, "other.png"), FormatError);
  EXPECT_THROW(FlatDarkCorrection(flat, other, "flat.png", "dark.png"),
               FormatError);
}

}  // namespace
}  // namespace omma
