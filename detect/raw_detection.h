// Corner observations from one raw compound image (data flow: raw image ->
// sub-image extraction -> CALTag detection -> observations): the discs are
// found and numbered with the layout (detect/subimage_extraction.h), every
// disc that is not missing is cut upright in its layout window with its
// validity mask, and the CALTag detector (detect/caltag_detector.h) runs on
// it. Corners come out in the eye's upright window pixels, the frame of
// observations.csv, so `omma calibrate` reads them exactly like simulated
// corners.
#ifndef OMMA_DETECT_RAW_DETECTION_H_
#define OMMA_DETECT_RAW_DETECTION_H_

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "detect/caltag_detector.h"
#include "detect/subimage_extraction.h"
#include "model/board.h"
#include "model/observations.h"
#include "model/shell_layout.h"

namespace omma {

struct RawDetectionOptions {
  SubImageSearchOptions search;
  CaltagDetectorOptions detector;
  int threads = 2;  // sub-images detected in parallel
  void Check() const;
};

struct EyeDetection {
  int eye = 0;
  DiscStatus disc = DiscStatus::kNotFound;
  int markers = 0;
  int corners = 0;
};

struct RawImageDetection {
  std::vector<Observation> observations;  // sorted (ObservationLess)
  std::vector<EyeDetection> eyes;         // eyes[id - 1]
  std::string subimages;                  // SubImageMap::Summary()
  int DiscsFound() const;
};

// Throws FormatError naming `image_name` for an image of the wrong size or
// type (see FindSubImages), std::invalid_argument for bad options.
RawImageDetection DetectRawImage(const cv::Mat& raw, int exposure,
                                 const ShellLayout& layout, const Board& board,
                                 const RawDetectionOptions& options,
                                 const std::string& image_name);

}  // namespace omma

#endif  // OMMA_DETECT_RAW_DETECTION_H_
