// The eyes' sub-images as the matchers read them (the depth map,
// depth_map.h, and the far-field tracks, far_field.h): each eye's upright
// window (panorama.h UprightWindow) as float DN, the vignetting divided
// out when a flat field is given, after checking that the raw image is
// one of the calibrated unit.
#ifndef OMMA_MEASURE_SUB_IMAGE_LEVELS_H_
#define OMMA_MEASURE_SUB_IMAGE_LEVELS_H_

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "model/camera_unit.h"

namespace omma {

// Every eye's upright sub-image (UprightWindow) as float DN with the
// vignetting divided out when `flat` is not empty (the flat smoothed
// inside the discs, each eye's gain normalised to its median flat level):
// ZNCC is blind to a gain, not to a gain that changes across the window,
// and two eyes see a point at different places of their discs. Checks
// both images' size (the calibration's sensor) and the discs' place
// (CheckSubImagesMatch) first; throws FormatError naming the image.
std::vector<cv::Mat> FlatCorrectedSubImages(
    const CameraUnit& unit, const cv::Mat& raw, const std::string& image_name,
    const cv::Mat& flat, const std::string& flat_name, int threads);

// The disc check of FlatCorrectedSubImages: per eye the mean level 3 px
// inside its disc's edge against 4 px outside (the dark gap between the
// discs); throws FormatError when fewer than half the eyes show their
// edge (inside brighter than outside by 3 noise levels, and by at least
// 2 DN of an 8-bit image).
void CheckSubImagesMatch(const cv::Mat& raw, const CameraUnit& unit,
                         const std::string& image_name);

}  // namespace omma

#endif  // OMMA_MEASURE_SUB_IMAGE_LEVELS_H_
