// PNG output of the synthetic images (raw sensor images, spot images,
// printed boards): encoded by OpenCV, optionally with the image's true
// scale in a pHYs chunk, written under a temporary name and renamed.
#ifndef OMMA_DATASETS_SYNTHETIC_PNG_FILE_H_
#define OMMA_DATASETS_SYNTHETIC_PNG_FILE_H_

#include <opencv2/core.hpp>
#include <string>

namespace omma {

// The PNG bytes of `image` (8- or 16-bit, 1 or 3 channels). With
// dots_per_inch > 0 a pHYs chunk (PNG specification 11.3.5.3) records the
// scale as round(dots_per_inch / 0.0254) pixels per metre on both axes.
// Throws std::runtime_error when encoding fails.
std::string EncodePng(const cv::Mat& image, double dots_per_inch = 0.0);

// EncodePng written atomically; throws FormatError naming the path.
void WritePngFile(const std::string& path, const cv::Mat& image,
                  double dots_per_inch = 0.0);

// The pixels per metre of a PNG's pHYs chunk (unit: metre), 0 when it has
// none. Throws std::runtime_error for bytes that are not a PNG.
double PngPixelsPerMetre(const std::string& png);

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_PNG_FILE_H_
