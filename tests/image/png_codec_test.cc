#include "image/png_codec.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "model/file_io.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

// A deterministic image that uses the whole sample range.
cv::Mat Ramp(int type) {
  cv::Mat image(37, 53, type);
  cv::randu(image, cv::Scalar::all(0),
            cv::Scalar::all(CV_MAT_DEPTH(type) == CV_16U ? 65536 : 256));
  return image;
}

bool Equal(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() &&
         cv::norm(a, b, cv::NORM_INF) == 0.0;
}

cv::Mat ReadWithOpenCv(const std::string& png) {
  const std::vector<uchar> buffer(png.begin(), png.end());
  return cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
}

std::string DecodeError(const std::string& bytes) {
  try {
    DecodePng(bytes, "x.png");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

void PutBigEndian32(std::string& bytes, size_t at, uint32_t value) {
  for (int i = 0; i < 4; ++i) {
    bytes[at + i] = static_cast<char>(value >> (24 - 8 * i));
  }
}

// The IHDR of `png` (signature 8 bytes, length 4, type 4, data 13, CRC 4)
// declaring width x height, with its CRC recomputed.
std::string WithDeclaredSize(std::string png, uint32_t width, uint32_t height) {
  PutBigEndian32(png, 16, width);
  PutBigEndian32(png, 20, height);
  const uint32_t crc = static_cast<uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(png.data() + 12), 17));
  PutBigEndian32(png, 29, crc);
  return png;
}

TEST(PngCodecTest, RoundTripsEveryDepthAndChannelCount) {
  for (int type : {CV_8UC1, CV_16UC1, CV_8UC3, CV_16UC3, CV_8UC4}) {
    const cv::Mat image = Ramp(type);
    const std::string png = EncodePng(image);
    EXPECT_TRUE(Equal(DecodePng(png, "x.png"), image)) << type;
    // Another decoder reads the same samples: byte and channel order.
    EXPECT_TRUE(Equal(ReadWithOpenCv(png), image)) << type;
  }
}

TEST(PngCodecTest, RecordsTheScaleInPhys) {
  const cv::Mat image = Ramp(CV_8UC1);
  EXPECT_DOUBLE_EQ(PngPixelsPerMetre(EncodePng(image, 300.0)),
                   std::round(300.0 / 0.0254));
  EXPECT_DOUBLE_EQ(PngPixelsPerMetre(EncodePng(image)), 0.0);
}

TEST(PngCodecTest, RefusesWhatItCannotEncode) {
  EXPECT_THROW(EncodePng(cv::Mat()), std::runtime_error);
  EXPECT_THROW(EncodePng(cv::Mat(4, 4, CV_32FC1, cv::Scalar(0))),
               std::runtime_error);
}

TEST(PngCodecTest, CutCorruptAndOversizedFilesAreOneError) {
  const std::string png = EncodePng(Ramp(CV_16UC1));
  EXPECT_TRUE(
      Contains(DecodeError(png.substr(0, png.size() / 2)), "truncated PNG"));
  std::string flipped = png;
  flipped[png.size() / 2] ^= 0x40;  // inside IDAT: its CRC fails
  EXPECT_TRUE(Contains(DecodeError(flipped), "x.png: corrupt PNG"));
  EXPECT_TRUE(Contains(DecodeError("not a png at all"), "no PNG signature"));
  // 40000 x 40000 passes libpng's own limits but exceeds 2^30 pixels: the
  // size is refused before any allocation.
  EXPECT_TRUE(Contains(DecodeError(WithDeclaredSize(png, 40000, 40000)),
                       "expected at most 2^30 pixels"));
}

}  // namespace
}  // namespace omma
