#include "image/raw_image.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>

#include "image/png_codec.h"
#include "model/file_io.h"
#include "model/statistics.h"

namespace omma {
namespace {

std::string Describe(const cv::Mat& image) {
  if (image.empty()) return "an empty image";
  return std::to_string(image.cols) + " x " + std::to_string(image.rows) + " " +
         cv::typeToString(image.type());
}

// A JPEG cut short still decodes (the rest grey): its end-of-image marker
// FF D9 (which entropy-coded data never holds) must be near the end,
// trailers of a few kB allowed.
void CheckJpegComplete(const std::string& path, const std::string& bytes) {
  constexpr size_t kMaxJpegTrailer = 4096;
  const bool jpeg = bytes.size() >= 2 &&
                    static_cast<uint8_t>(bytes[0]) == 0xFF &&
                    static_cast<uint8_t>(bytes[1]) == 0xD8;
  if (!jpeg) return;
  const size_t eoi = bytes.rfind("\xFF\xD9");
  if (eoi == std::string::npos || bytes.size() - eoi > kMaxJpegTrailer + 2) {
    throw FormatError(path + ": truncated JPEG (no end-of-image marker)");
  }
}

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// Binary PGM/PPM (P5, P6): the header's size against the bytes that
// follow it, so that a cut file is one clear error (OpenCV would print its
// own lines to stderr).
void CheckPnmComplete(const std::string& path, const std::string& bytes) {
  if (bytes.size() < 2 || bytes[0] != 'P' ||
      (bytes[1] != '5' && bytes[1] != '6')) {
    return;
  }
  size_t at = 2;
  double fields[3] = {0, 0, 0};  // width, height, maximum value
  for (double& field : fields) {
    while (at < bytes.size()) {  // whitespace and # comments
      if (bytes[at] == '#') {
        while (at < bytes.size() && bytes[at] != '\n') ++at;
      } else if (std::isspace(static_cast<unsigned char>(bytes[at]))) {
        ++at;
      } else {
        break;
      }
    }
    const size_t start = at;
    while (at < bytes.size() && at - start < 10 && IsDigit(bytes[at])) {
      field = 10 * field + (bytes[at++] - '0');
    }
    if (at == start) throw FormatError(path + ": corrupt PNM header");
  }
  const double channels = bytes[1] == '6' ? 3 : 1;
  const double sample_bytes = fields[2] > 255 ? 2 : 1;
  if (fields[0] < 1 || fields[1] < 1 || fields[2] < 1 || fields[2] > 65535 ||
      fields[0] * fields[1] > kMaxDecodedPixels) {
    throw FormatError(path + ": PNM of " + FormatNumber(fields[0]) + " x " +
                      FormatNumber(fields[1]) +
                      " px; expected 1 to 2^30 pixels of 1 to 65535");
  }
  const double needed = fields[0] * fields[1] * channels * sample_bytes;
  if (static_cast<double>(bytes.size()) < at + 1 + needed) {
    throw FormatError(path + ": truncated PNM (" + FormatNumber(needed) +
                      " bytes of pixels declared, " +
                      FormatNumber(static_cast<double>(bytes.size()) - at - 1) +
                      " present)");
  }
}

cv::Mat ToGrey(const cv::Mat& image, const std::string& path) {
  cv::Mat grey;
  switch (image.channels()) {
    case 1:
      return image;
    case 2:  // grey + alpha
      cv::extractChannel(image, grey, 0);
      return grey;
    case 3:
      cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
      return grey;
    case 4:
      cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY);
      return grey;
    default:
      throw FormatError(path + ": expected 1, 3 or 4 channels, got " +
                        std::to_string(image.channels()));
  }
}

// TIFF, JPEG, PNM and whatever else OpenCV reads, after the checks that
// keep its decoders' own messages off stderr.
cv::Mat DecodeOtherImage(const std::string& bytes, const std::string& path) {
  CheckJpegComplete(path, bytes);
  CheckPnmComplete(path, bytes);
  cv::Mat image;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1,
                         const_cast<char*>(bytes.data()));
    image = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    // OpenCV's own text names its sources; the reader needs the verdict.
    throw FormatError(
        path + ": not a readable image (" +
        (e.code == cv::Error::StsNoMem ? "too large to decode"
         : e.msg.find("CV_IO_MAX_IMAGE_PIXELS") != std::string::npos
             ? "more than 2^30 pixels"
             : "corrupt or unsupported image data") +
        ")");
  } catch (const std::bad_alloc&) {
    throw FormatError(path + ": not a readable image (too large to decode)");
  }
  if (image.empty()) {
    throw FormatError(path +
                      ": not a readable image (corrupt or of an unknown "
                      "format), expected an 8- or 16-bit PNG, TIFF, JPEG "
                      "or PGM");
  }
  return image;
}

std::string Lower(std::string text) {
  for (char& c : text) {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return text;
}

}  // namespace

cv::Mat ReadRawImage(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw FormatError(path + ": is a folder, expected an image file");
  }
  return DecodeRawImage(ReadFileToString(path), path);  // names a missing file
}

cv::Mat DecodeRawImage(const std::string& bytes, const std::string& path) {
  if (bytes.empty()) {
    throw FormatError(path + ": empty file, expected an 8- or 16-bit image");
  }
  if (bytes.size() > static_cast<size_t>(INT32_MAX)) {
    throw FormatError(path + ": larger than 2 GiB, not an image omma reads");
  }
  const cv::Mat image =
      IsPngData(bytes) ? DecodePng(bytes, path) : DecodeOtherImage(bytes, path);
  if (image.depth() != CV_8U && image.depth() != CV_16U) {
    throw FormatError(path + ": expected 8 or 16 bits per sample, got " +
                      cv::typeToString(image.type()));
  }
  return ToGrey(image, path);
}

void CheckRawImage(const cv::Mat& raw, int width_px, int height_px,
                   const std::string& name, const std::string& whose) {
  const bool fits = !raw.empty() && raw.channels() == 1 &&
                    (raw.depth() == CV_8U || raw.depth() == CV_16U) &&
                    raw.cols == width_px && raw.rows == height_px;
  if (fits) return;
  throw FormatError(name + ": expected a " + std::to_string(width_px) + " x " +
                    std::to_string(height_px) +
                    " single-channel 8- or 16-bit image (" + whose + "), got " +
                    Describe(raw));
}

bool IsImageFileName(const std::string& name) {
  const std::string extension =
      Lower(std::filesystem::path(name).extension().string());
  for (const char* known :
       {".png", ".tif", ".tiff", ".jpg", ".jpeg", ".pgm", ".pnm"}) {
    if (extension == known) return true;
  }
  return false;
}

bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (IsDigit(a[i]) && IsDigit(b[j])) {
      // Compare the digit runs as numbers: skip leading zeros, then the
      // longer run is larger, then digit by digit.
      size_t ia = i, jb = j;
      while (ia < a.size() && a[ia] == '0') ++ia;
      while (jb < b.size() && b[jb] == '0') ++jb;
      size_t ea = ia, eb = jb;
      while (ea < a.size() && IsDigit(a[ea])) ++ea;
      while (eb < b.size() && IsDigit(b[eb])) ++eb;
      if (ea - ia != eb - jb) return ea - ia < eb - jb;
      const int order = a.compare(ia, ea - ia, b, jb, eb - jb);
      if (order != 0) return order < 0;
      i = ea;
      j = eb;
      continue;
    }
    if (a[i] != b[j]) {
      return static_cast<unsigned char>(a[i]) <
             static_cast<unsigned char>(b[j]);
    }
    ++i;
    ++j;
  }
  if (a.size() - i != b.size() - j) return a.size() - i < b.size() - j;
  return a < b;
}

std::vector<std::string> ListImageFiles(const std::string& folder) {
  std::error_code error;
  if (!std::filesystem::exists(folder, error)) {
    throw FormatError(folder + ": no such folder, expected a folder of images");
  }
  if (!std::filesystem::is_directory(folder, error)) {
    throw FormatError(folder + ": not a folder, expected a folder of images");
  }
  std::vector<std::string> names;
  std::filesystem::directory_iterator it(folder, error), end;
  if (error) {
    throw FormatError(folder + ": cannot list the folder (" + error.message() +
                      ")");
  }
  for (; it != end; it.increment(error)) {
    if (error) break;
    const std::string name = it->path().filename().string();
    std::error_code type_error;
    if (IsImageFileName(name) && !it->is_directory(type_error)) {
      names.push_back(name);
    }
  }
  if (names.empty()) {
    throw FormatError(folder +
                      ": no image files (expected .png, .tif, .tiff, "
                      ".jpg, .jpeg, .pgm or .pnm)");
  }
  std::sort(names.begin(), names.end(), NaturalLess);
  std::vector<std::string> paths;
  for (const std::string& name : names) {
    paths.push_back((std::filesystem::path(folder) / name).string());
  }
  return paths;
}

FlatDarkCorrection::FlatDarkCorrection(const cv::Mat& flat, const cv::Mat& dark,
                                       const std::string& flat_name,
                                       const std::string& dark_name,
                                       double min_flat_dn)
    : flat_(flat), dark_(dark) {
  if (!flat.empty() && !dark.empty() &&
      (flat.size() != dark.size() || flat.type() != dark.type())) {
    throw FormatError(dark_name + ": expected an image like the flat field " +
                      flat_name + " (" + Describe(flat) + "), got " +
                      Describe(dark));
  }
  if (flat.empty()) return;
  cv::Mat flat_f, dark_f;
  flat.convertTo(flat_f, CV_32F);
  if (dark.empty()) {
    dark_f = cv::Mat::zeros(flat.size(), CV_32F);
  } else {
    dark.convertTo(dark_f, CV_32F);
  }
  const cv::Mat signal = flat_f - dark_f;
  const cv::Mat lit = signal > min_flat_dn;
  std::vector<double> levels;
  levels.reserve(static_cast<size_t>(cv::countNonZero(lit)));
  for (int r = 0; r < signal.rows; ++r) {
    const float* s = signal.ptr<float>(r);
    const uchar* l = lit.ptr<uchar>(r);
    for (int c = 0; c < signal.cols; ++c) {
      if (l[c]) levels.push_back(s[c]);
    }
  }
  if (levels.empty()) {
    throw FormatError(flat_name +
                      ": the flat field has no pixel above the dark level; "
                      "expected a uniformly lit target through every eye");
  }
  const double median = UpperMedian(std::move(levels));
  gain_ = cv::Mat::zeros(flat.size(), CV_32F);
  cv::Mat ratio = median / signal;
  ratio.copyTo(gain_, lit);
}

cv::Mat FlatDarkCorrection::ApplyFloat(const cv::Mat& raw,
                                       const std::string& name) const {
  cv::Mat value;
  raw.convertTo(value, CV_32F);
  if (empty()) return value;
  const cv::Mat& reference = flat_.empty() ? dark_ : flat_;
  if (raw.size() != reference.size() || raw.type() != reference.type()) {
    throw FormatError(name +
                      ": expected an image like the correction frames (" +
                      Describe(reference) + "), got " + Describe(raw));
  }
  if (!dark_.empty()) {
    cv::Mat dark_f;
    dark_.convertTo(dark_f, CV_32F);
    value -= dark_f;
  }
  if (!gain_.empty()) value = value.mul(gain_);
  return value;
}

cv::Mat FlatDarkCorrection::Apply(const cv::Mat& raw,
                                  const std::string& name) const {
  if (empty()) return raw;
  cv::Mat out;
  ApplyFloat(raw, name).convertTo(out, raw.type());  // rounds and saturates
  return out;
}

}  // namespace omma
