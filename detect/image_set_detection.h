// Detection over a set of raw images (data flow: raw images -> sub-image
// extraction -> CALTag detection -> observations), whatever their source:
// the images a simulated dataset's manifest lists, or a lab's folder of
// photographs. Each image is read, corrected (flat field, dark frame),
// detected (detect/raw_detection.h) and reported; an image that cannot be
// used is skipped with its reason and the others go on.
//
// The report is format "omma.detection" v1 (docs/formats.md).
#ifndef OMMA_DETECT_IMAGE_SET_DETECTION_H_
#define OMMA_DETECT_IMAGE_SET_DETECTION_H_

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "detect/raw_detection.h"
#include "image/raw_image.h"
#include "model/board.h"
#include "model/observations.h"
#include "model/shell_layout.h"

namespace omma {

// One image to detect: its exposure number (the observations' exposure
// column), where to read it and the name the report gives it.
struct ImageToDetect {
  int exposure = 0;
  std::string path;
  std::string name;
};

struct ImageDetectionReport {
  int exposure = 0;
  std::string file;
  std::string skipped;  // why it was skipped; empty when it was used
  int discs = 0;
  int corners = 0;
  double seconds = 0.0;
};

struct ImageSetDetection {
  std::vector<Observation> observations;     // sorted (ObservationLess)
  std::vector<ImageDetectionReport> images;  // in the order given
  std::vector<int> eye_corners;              // eye_corners[id - 1]
  int Skipped() const;
  int Used() const { return static_cast<int>(images.size()) - Skipped(); }
  double Seconds() const;  // detection time summed over the images
};

// Called after each image with the number done so far and the total.
using ImageDetectionProgress =
    std::function<void(const ImageDetectionReport& image, int done, int total)>;

// Throws std::invalid_argument for bad options; never for what an image
// holds (it is skipped and reported).
ImageSetDetection DetectImageSet(const std::vector<ImageToDetect>& images,
                                 const ShellLayout& layout, const Board& board,
                                 const RawDetectionOptions& options,
                                 const FlatDarkCorrection& correction,
                                 const ImageDetectionProgress& progress = {});

// The images of a folder (image/raw_image.h ListImageFiles: natural order
// of the names), numbered as exposures 0, 1, ... in that order.
std::vector<ImageToDetect> ImagesOfFolder(const std::string& folder);

// "omma.detection" v1: `source` names where the images came from.
nlohmann::json DetectionReportToJson(const std::string& source,
                                     const ImageSetDetection& detection);

// One line: "230 images (2 skipped), 241 109 corners; per eye min 1500,
// median 1900, max 2300; 0.23 s per image".
std::string DetectionSummary(const ImageSetDetection& detection);

}  // namespace omma

#endif  // OMMA_DETECT_IMAGE_SET_DETECTION_H_
