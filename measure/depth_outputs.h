// The files of `omma reconstruct` (docs/formats.md, "Reconstructions"):
// the reconstructed image, the depth map as a colour picture with a scale
// bar and as float32 millimetres, the confidence, the coloured point cloud
// and a summary.
#ifndef OMMA_MEASURE_DEPTH_OUTPUTS_H_
#define OMMA_MEASURE_DEPTH_OUTPUTS_H_

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "measure/depth_map.h"
#include "model/file_io.h"

namespace omma {

// A colour picture of a range map (CV_32FC1 mm, NaN where none): a
// logarithmic turbo colour scale from near (blue) to far (red) between
// `near_mm` and `far_mm` (0: the 1st and 99th percentiles of the map,
// rounded out to 1, 2, 5 x 10^k mm), black where there is no depth, and a
// scale bar in metres on the right. `title` is written above it.
cv::Mat DepthPicture(const cv::Mat& range_mm, const std::string& title,
                     double near_mm = 0.0, double far_mm = 0.0);
// The near and far ends DepthPicture would choose.
std::pair<double, double> DepthPictureRange(const cv::Mat& range_mm);

// Writes reconstructed.png, depth.png, depth.tiff, confidence.png,
// points.ply and reconstruction.json for method `method_index` of the
// map into `out` (the caller commits it), encoding them on `threads`
// threads. `summary` is merged into reconstruction.json.
void WriteReconstruction(const AtomicDirectory& out, const DepthMap& map,
                         size_t method_index, const nlohmann::json& summary,
                         int threads);

}  // namespace omma

#endif  // OMMA_MEASURE_DEPTH_OUTPUTS_H_
