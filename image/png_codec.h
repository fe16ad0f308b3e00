// PNG reading and writing through libpng: the synthetic images (raw sensor
// images, spot images, printed boards) are written here, and raw images in
// PNG are read here, so that a corrupt, cut or oversized file is one clear
// error (libpng checks the chunk CRCs; its messages are caught, never
// printed).
#ifndef OMMA_IMAGE_PNG_CODEC_H_
#define OMMA_IMAGE_PNG_CODEC_H_

#include <opencv2/core.hpp>
#include <string>

namespace omma {

// The largest image omma decodes, in pixels (2^30, OpenCV's own limit).
inline constexpr double kMaxDecodedPixels = 1073741824.0;

// True when `bytes` start with the PNG signature.
bool IsPngData(const std::string& bytes);

// The PNG bytes of `image` (8- or 16-bit, 1, 3 (BGR) or 4 (BGRA) channels).
// With dots_per_inch > 0 a pHYs chunk (PNG specification 11.3.5.3) records
// the scale as round(dots_per_inch / 0.0254) pixels per metre on both axes.
// Throws std::runtime_error when the image cannot be encoded.
std::string EncodePng(const cv::Mat& image, double dots_per_inch = 0.0);

// EncodePng written atomically; throws FormatError naming the path.
void WritePngFile(const std::string& path, const cv::Mat& image,
                  double dots_per_inch = 0.0);

// The image of a PNG as 8- or 16-bit samples with 1 (grey), 2 (grey and
// alpha), 3 (BGR) or 4 (BGRA) channels; palettes and grey below 8 bits are
// expanded. Throws FormatError "<path>: ..." for a file that is not a
// complete, intact PNG of at most kMaxDecodedPixels pixels.
cv::Mat DecodePng(const std::string& bytes, const std::string& path);

// The pixels per metre of a PNG's pHYs chunk (unit: metre), 0 when it has
// none. Throws FormatError naming `path` for bytes that are not a PNG.
double PngPixelsPerMetre(const std::string& bytes,
                         const std::string& path = "PNG data");

}  // namespace omma

#endif  // OMMA_IMAGE_PNG_CODEC_H_
