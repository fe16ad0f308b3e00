// Reading and checking raw sensor images, the folder listing of a set of
// photographs, and the flat-field / dark-frame correction: the lowest
// image layer, shared by detection and measurement.
#ifndef OMMA_IMAGE_RAW_IMAGE_H_
#define OMMA_IMAGE_RAW_IMAGE_H_

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace omma {

// Loads a PNG, TIFF, JPEG, PGM (or any format OpenCV reads) as one 8- or
// 16-bit channel; colour images are converted to grey (alpha dropped).
// Throws FormatError naming the file when it is missing, a folder,
// unreadable, corrupt, truncated (JPEG), empty, or of another depth.
cv::Mat ReadRawImage(const std::string& path);
// The same from the file's bytes; errors name `path`.
cv::Mat DecodeRawImage(const std::string& bytes, const std::string& path);

// Throws FormatError "<name>: expected a W x H single-channel 8- or 16-bit
// image (<whose>), got ..." unless `raw` is such an image.
void CheckRawImage(const cv::Mat& raw, int width_px, int height_px,
                   const std::string& name, const std::string& whose);

// True when `name` ends in an image extension omma reads (.png, .tif,
// .tiff, .jpg, .jpeg, .pgm, .pnm; any case).
bool IsImageFileName(const std::string& name);

// "Natural" order: runs of digits compare as numbers (img2 < img10),
// the rest byte-wise; ties broken byte-wise so the order is total.
bool NaturalLess(const std::string& a, const std::string& b);

// The image files (IsImageFileName) directly in `folder`, as paths in
// natural order of their names. Throws FormatError naming the folder when
// it does not exist, is not a folder or holds no image.
std::vector<std::string> ListImageFiles(const std::string& folder);

// Flat-field and dark-frame correction of raw images (all the same size
// and depth): corrected = (raw - dark) * g with the per-pixel gain
//   g = median over lit pixels of (flat - dark) / (flat - dark),
// so a uniformly lit target reads its median level everywhere. Pixels
// whose flat is not above the dark by `min_flat_dn` (the gaps between
// sub-images, dead pixels) read 0. Results are rounded and clamped to the
// image depth. An empty flat means no gain correction; an empty dark, a
// dark of zero.
class FlatDarkCorrection {
 public:
  FlatDarkCorrection() = default;
  // Throws FormatError naming `flat_name` / `dark_name` when the two do
  // not match in size or depth, or the flat has no lit pixel.
  FlatDarkCorrection(const cv::Mat& flat, const cv::Mat& dark,
                     const std::string& flat_name, const std::string& dark_name,
                     double min_flat_dn = 8.0);
  bool empty() const { return flat_.empty() && dark_.empty(); }
  // Throws FormatError naming `name` when `raw` does not match the
  // correction frames.
  cv::Mat Apply(const cv::Mat& raw, const std::string& name) const;
  // The same unrounded, as CV_32F (the raw image converted when empty()).
  cv::Mat ApplyFloat(const cv::Mat& raw, const std::string& name) const;

 private:
  cv::Mat flat_;  // as given
  cv::Mat dark_;  // as given, or empty
  cv::Mat gain_;  // CV_32F, or empty without a flat
};

}  // namespace omma

#endif  // OMMA_IMAGE_RAW_IMAGE_H_
