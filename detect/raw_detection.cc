#include "detect/raw_detection.h"

#include <algorithm>
#include <stdexcept>

#include "model/parallel.h"

namespace omma {

void RawDetectionOptions::Check() const {
  search.Check();
  detector.Check();
  if (threads < 1) throw std::invalid_argument("threads: expected >= 1");
}

int RawImageDetection::DiscsFound() const {
  int n = 0;
  for (const EyeDetection& e : eyes) n += e.disc != DiscStatus::kNotFound;
  return n;
}

RawImageDetection DetectRawImage(const cv::Mat& raw, int exposure,
                                 const ShellLayout& layout, const Board& board,
                                 const RawDetectionOptions& options,
                                 const std::string& image_name) {
  options.Check();
  const SubImageMap map =
      FindSubImages(raw, layout, options.search, image_name);
  RawImageDetection result;
  result.subimages = map.Summary();
  result.eyes.resize(layout.EyeCount());
  std::vector<std::vector<Observation>> per_eye(layout.EyeCount());
  ParallelFor(layout.EyeCount(), options.threads, [&](size_t index) {
    const int id = static_cast<int>(index) + 1;
    EyeDetection& eye = result.eyes[index];
    eye.eye = id;
    eye.disc = map.disc(id).status;
    if (eye.disc == DiscStatus::kNotFound) return;
    const SubImage& window = layout.Eye(id).sub_image;
    const UprightSubImage upright = CutUpright(raw, window, map.disc(id));
    const CaltagDetection detection =
        DetectCaltag(upright.image, board, options.detector, upright.mask);
    eye.markers = detection.stats.markers_decoded;
    eye.corners = static_cast<int>(detection.corners.size());
    for (const CaltagCorner& c : detection.corners) {
      Observation o;
      o.exposure = exposure;
      o.eye = id;
      o.grid_row = c.grid_row;
      o.grid_col = c.grid_col;
      o.pixel = {c.position_px.x, c.position_px.y};
      per_eye[index].push_back(o);
    }
  });
  for (const std::vector<Observation>& eye : per_eye) {
    result.observations.insert(result.observations.end(), eye.begin(),
                               eye.end());
  }
  std::sort(result.observations.begin(), result.observations.end(),
            ObservationLess);
  return result;
}

}  // namespace omma
