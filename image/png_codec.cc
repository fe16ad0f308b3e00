#include "image/png_codec.h"

#include <png.h>

#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <new>
#include <stdexcept>
#include <vector>

#include "model/file_io.h"

namespace omma {
namespace {

constexpr size_t kSignatureSize = 8;

// What libpng's callbacks share with the caller: the bytes being read (or
// the string being written) and the last error message. libpng reports
// errors by longjmp to the setjmp of Guarded(); the callbacks and the
// steps Guarded() runs hold no object with a destructor, so the jump skips
// nothing that needs one.
struct PngSession {
  const std::string* input = nullptr;
  size_t read_at = 0;
  std::string* output = nullptr;
  bool truncated = false;  // the input ended inside a chunk
  char message[256] = "";
};

PngSession& SessionOf(png_structp png) {
  return *static_cast<PngSession*>(png_get_error_ptr(png));
}

void OnError(png_structp png, png_const_charp message) {
  std::snprintf(SessionOf(png).message, sizeof(PngSession::message), "%s",
                message);
  png_longjmp(png, 1);
}

void IgnoreWarning(png_structp, png_const_charp) {}

void ReadFromSession(png_structp png, png_bytep out, size_t count) {
  PngSession& session = SessionOf(png);
  if (count > session.input->size() - session.read_at) {
    session.truncated = true;
    png_error(png, "the file ends inside a chunk");
  }
  std::memcpy(out, session.input->data() + session.read_at, count);
  session.read_at += count;
}

void AppendToSession(png_structp png, png_bytep data, size_t count) {
  bool appended = true;
  try {
    SessionOf(png).output->append(reinterpret_cast<const char*>(data), count);
  } catch (const std::bad_alloc&) {
    appended = false;
  }
  if (!appended) png_error(png, "out of memory");
}

void FlushNothing(png_structp) {}

// The one-line error of a failed read.
FormatError ReadError(const PngSession& session, const std::string& path) {
  return FormatError(
      path + (session.truncated ? ": truncated PNG (" : ": corrupt PNG (") +
      session.message + ")");
}

// Runs `step` (libpng calls only); false when libpng reported an error.
template <typename Step>
bool Guarded(png_structp png, const Step& step) {
  if (setjmp(png_jmpbuf(png))) return false;
  step();
  return true;
}

// Owns a read or write struct pair.
class PngHandle {
 public:
  PngHandle(bool reading, PngSession* session) : reading_(reading) {
    png_ = reading ? png_create_read_struct(PNG_LIBPNG_VER_STRING, session,
                                            OnError, IgnoreWarning)
                   : png_create_write_struct(PNG_LIBPNG_VER_STRING, session,
                                             OnError, IgnoreWarning);
    if (png_ != nullptr) info_ = png_create_info_struct(png_);
    if (png_ == nullptr || info_ == nullptr) throw std::bad_alloc();
  }
  ~PngHandle() {
    if (reading_) {
      png_destroy_read_struct(&png_, &info_, nullptr);
    } else {
      png_destroy_write_struct(&png_, &info_);
    }
  }
  PngHandle(const PngHandle&) = delete;
  PngHandle& operator=(const PngHandle&) = delete;

  png_structp png() const { return png_; }
  png_infop info() const { return info_; }

 private:
  bool reading_;
  png_structp png_ = nullptr;
  png_infop info_ = nullptr;
};

// A reader positioned after the header (IHDR and the chunks before IDAT).
// Throws FormatError naming `path`.
void ReadHeader(const PngHandle& handle, PngSession& session,
                const std::string& path) {
  if (!IsPngData(*session.input)) {
    throw FormatError(path + ": not a PNG (no PNG signature)");
  }
  png_set_read_fn(handle.png(), &session, ReadFromSession);
  if (!Guarded(handle.png(),
               [&] { png_read_info(handle.png(), handle.info()); })) {
    throw ReadError(session, path);
  }
}

}  // namespace

bool IsPngData(const std::string& bytes) {
  return bytes.size() >= kSignatureSize &&
         png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0,
                     kSignatureSize) == 0;
}

std::string EncodePng(const cv::Mat& image, double dots_per_inch) {
  const int channels = image.channels();
  if (image.empty() || (image.depth() != CV_8U && image.depth() != CV_16U) ||
      (channels != 1 && channels != 3 && channels != 4)) {
    throw std::runtime_error(
        "PNG encoding needs an 8- or 16-bit image of 1, 3 or 4 channels");
  }
  std::string png;
  PngSession session;
  session.output = &png;
  const PngHandle handle(/*reading=*/false, &session);
  const int colour_type = channels == 1   ? PNG_COLOR_TYPE_GRAY
                          : channels == 3 ? PNG_COLOR_TYPE_RGB
                                          : PNG_COLOR_TYPE_RGB_ALPHA;
  const png_uint_32 per_metre =
      dots_per_inch > 0.0
          ? static_cast<png_uint_32>(std::lround(dots_per_inch / 0.0254))
          : 0;
  std::vector<png_bytep> rows(image.rows);
  for (int r = 0; r < image.rows; ++r) {
    rows[r] = const_cast<png_bytep>(image.ptr<png_byte>(r));
  }
  png_structp p = handle.png();
  png_infop info = handle.info();
  const bool written = Guarded(p, [&] {
    png_set_write_fn(p, &session, AppendToSession, FlushNothing);
    // Fast settings: the images are large and written once.
    png_set_compression_level(p, 1);
    png_set_IHDR(p, info, image.cols, image.rows,
                 image.depth() == CV_16U ? 16 : 8, colour_type,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    if (per_metre > 0) {
      png_set_pHYs(p, info, per_metre, per_metre, PNG_RESOLUTION_METER);
    }
    png_write_info(p, info);
    if (image.depth() == CV_16U) png_set_swap(p);  // PNG is big-endian
    if (channels > 1) png_set_bgr(p);              // OpenCV's channel order
    png_write_image(p, rows.data());
    png_write_end(p, nullptr);
  });
  if (!written) {
    throw std::runtime_error(std::string("PNG encoding failed: ") +
                             session.message);
  }
  return png;
}

void WritePngFile(const std::string& path, const cv::Mat& image,
                  double dots_per_inch) {
  CheckOutputExtension(path, {".png"});
  std::string png;
  try {
    png = EncodePng(image, dots_per_inch);
  } catch (const std::runtime_error& e) {
    throw FormatError(path + ": " + e.what());
  }
  WriteFileAtomically(path, png);
}

cv::Mat DecodePng(const std::string& bytes, const std::string& path) {
  PngSession session;
  session.input = &bytes;
  const PngHandle handle(/*reading=*/true, &session);
  png_structp p = handle.png();
  png_infop info = handle.info();
  ReadHeader(handle, session, path);
  const png_uint_32 width = png_get_image_width(p, info);
  const png_uint_32 height = png_get_image_height(p, info);
  if (static_cast<double>(width) * height > kMaxDecodedPixels) {
    throw FormatError(path + ": PNG of " + std::to_string(width) + " x " +
                      std::to_string(height) +
                      " px; expected at most 2^30 pixels");
  }
  const int bit_depth = png_get_bit_depth(p, info);
  const int colour_type = png_get_color_type(p, info);
  const bool read_info = Guarded(p, [&] {
    if (colour_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(p);
    if (colour_type == PNG_COLOR_TYPE_GRAY && bit_depth < 8) {
      png_set_expand_gray_1_2_4_to_8(p);
    }
    if (bit_depth == 16) png_set_swap(p);
    png_set_bgr(p);
    png_set_interlace_handling(p);
    png_read_update_info(p, info);
  });
  if (!read_info) {
    throw ReadError(session, path);
  }
  const int channels = png_get_channels(p, info);
  const int depth = png_get_bit_depth(p, info) == 16 ? CV_16U : CV_8U;
  cv::Mat image(static_cast<int>(height), static_cast<int>(width),
                CV_MAKETYPE(depth, channels));
  std::vector<png_bytep> rows(height);
  for (png_uint_32 r = 0; r < height; ++r) rows[r] = image.ptr<png_byte>(r);
  if (!Guarded(p, [&] {
        png_read_image(p, rows.data());
        png_read_end(p, nullptr);
      })) {
    throw ReadError(session, path);
  }
  return image;
}

double PngPixelsPerMetre(const std::string& bytes, const std::string& path) {
  PngSession session;
  session.input = &bytes;
  const PngHandle handle(/*reading=*/true, &session);
  ReadHeader(handle, session, path);
  png_uint_32 x = 0, y = 0;
  int unit = PNG_RESOLUTION_UNKNOWN;
  if (png_get_pHYs(handle.png(), handle.info(), &x, &y, &unit) == 0 ||
      unit != PNG_RESOLUTION_METER) {
    return 0.0;
  }
  return static_cast<double>(x);
}

}  // namespace omma
