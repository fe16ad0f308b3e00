#include "datasets-synthetic/png_file.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

#include "model/file_io.h"

namespace omma {
namespace {

// PNG layout (PNG specification, chapter 5): an 8-byte signature, then
// chunks of [4-byte big-endian data length, 4-byte type, data, 4-byte CRC
// of type and data]; IHDR comes first.
constexpr char kSignature[] = "\x89PNG\r\n\x1a\n";
constexpr size_t kSignatureSize = 8;
constexpr size_t kChunkOverhead = 12;

// CRC-32 of the PNG specification (annex D): reflected polynomial
// 0xedb88320, initial value and final xor 0xffffffff.
uint32_t Crc32(const std::string& bytes) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  uint32_t crc = 0xffffffffu;
  for (unsigned char byte : bytes) {
    crc = table[(crc ^ byte) & 0xff] ^ (crc >> 8);
  }
  return crc ^ 0xffffffffu;
}

std::string BigEndian32(uint32_t value) {
  return {static_cast<char>(value >> 24), static_cast<char>(value >> 16),
          static_cast<char>(value >> 8), static_cast<char>(value)};
}

uint32_t ReadBigEndian32(const std::string& bytes, size_t at) {
  uint32_t value = 0;
  for (size_t i = 0; i < 4; ++i) {
    value = (value << 8) | static_cast<unsigned char>(bytes[at + i]);
  }
  return value;
}

std::string Chunk(const std::string& type, const std::string& data) {
  const std::string body = type + data;
  return BigEndian32(static_cast<uint32_t>(data.size())) + body +
         BigEndian32(Crc32(body));
}

// Calls visit(offset, type, data_size) for every chunk.
template <typename Visit>
void ForEachChunk(const std::string& png, const Visit& visit) {
  if (png.size() < kSignatureSize ||
      png.compare(0, kSignatureSize, kSignature, kSignatureSize) != 0) {
    throw std::runtime_error("not a PNG (bad signature)");
  }
  size_t at = kSignatureSize;
  while (at + kChunkOverhead <= png.size()) {
    const uint32_t size = ReadBigEndian32(png, at);
    if (at + kChunkOverhead + size > png.size()) {
      throw std::runtime_error("truncated PNG chunk");
    }
    visit(at, png.substr(at + 4, 4), size);
    at += kChunkOverhead + size;
  }
}

}  // namespace

std::string EncodePng(const cv::Mat& image, double dots_per_inch) {
  std::vector<uchar> buffer;
  if (image.empty() || !cv::imencode(".png", image, buffer)) {
    throw std::runtime_error("PNG encoding failed");
  }
  std::string png(buffer.begin(), buffer.end());
  if (!(dots_per_inch > 0.0)) return png;
  // Drop any pHYs OpenCV wrote and put ours right after IHDR.
  std::string out = png.substr(0, kSignatureSize);
  ForEachChunk(png, [&](size_t at, const std::string& type, uint32_t size) {
    if (type == "pHYs") return;
    out += png.substr(at, kChunkOverhead + size);
    if (type == "IHDR") {
      const uint32_t per_metre =
          static_cast<uint32_t>(std::lround(dots_per_inch / 0.0254));
      out += Chunk("pHYs", BigEndian32(per_metre) + BigEndian32(per_metre) +
                               std::string(1, '\x01'));
    }
  });
  return out;
}

void WritePngFile(const std::string& path, const cv::Mat& image,
                  double dots_per_inch) {
  std::string png;
  try {
    png = EncodePng(image, dots_per_inch);
  } catch (const std::runtime_error& e) {
    throw FormatError(path + ": " + e.what());
  }
  WriteFileAtomically(path, png);
}

double PngPixelsPerMetre(const std::string& png) {
  double per_metre = 0.0;
  ForEachChunk(png, [&](size_t at, const std::string& type, uint32_t size) {
    if (type == "pHYs" && size == 9 && png[at + 16] == '\x01') {
      per_metre = ReadBigEndian32(png, at + 8);
    }
  });
  return per_metre;
}

}  // namespace omma
