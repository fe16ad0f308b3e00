// Step 1 of the depth map (depth_map.h): a reference eye's core, the
// pixels it matches, and what the later steps read of each of them.
//
// Pixels are n2's upright sub-image pixels (SubImage). The region of
// interest (ROI) is the core's bounding box grown by the wide window's
// half-width + 1 px and clipped to the eye's window; every array over it
// is row-major, "ROI index" (y - roi.y) * roi.width + (x - roi.x). The core
// pixels are listed in ROI order and "core index" c counts them; every
// per-core-pixel array is indexed by c.
#ifndef OMMA_MEASURE_DEPTH_CORE_H_
#define OMMA_MEASURE_DEPTH_CORE_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "measure/panorama.h"
#include "model/calibration.h"

namespace omma {

// The partners a measurement unit gives its reference eye: n1, n3, n4.
constexpr int kMaxPartners = 3;

// The reference image I's moments over the (2 half + 1)^2 window of every
// core pixel, the reference's share of the ZNCC (depth_sweep.h):
//   sum = sum_q I(q),  variance = sum_q I(q)^2 - sum^2 / n = n var(I),
// n = (2 half + 1)^2.
struct WindowMoments {
  int half = 0;
  std::vector<float> sum;
  std::vector<float> variance;
};

struct ReferenceCore {
  int eye = 0;  // n2
  cv::Rect roi;
  std::vector<Eigen::Vector3f> rays;  // per ROI pixel: unit, n2's frame
  std::vector<float> reference;       // per ROI pixel: centred DN
  std::vector<int> core;              // ROI indices, ascending
  // Per core pixel: its measurement unit's partners (0 where it has fewer
  // than kMaxPartners) and its n3 (AddressMeasurementUnitInEye).
  std::vector<std::array<int, kMaxPartners>> unit_partners;
  std::vector<int16_t> unit_n3;
  WindowMoments window;       // the sweep's (2h + 1)^2 window
  WindowMoments wide_window;  // the refinement's (2H + 1)^2 window
  // Per core pixel: the variance v of its 3 x 3 neighbourhood (DN^2), and
  // the mean of v over the window's inner (2h - 1)^2 pixels (the 3 x 3
  // neighbourhoods of those reach the window's edge): the centre-texture
  // test of step 3 compares the two.
  std::vector<float> centre_variance, window_local_variance;

  size_t RoiIndex(int x, int y) const {
    return static_cast<size_t>(y - roi.y) * roi.width + (x - roi.x);
  }
  // The upright pixel of core pixel c.
  int X(size_t c) const { return roi.x + core[c] % roi.width; }
  int Y(size_t c) const { return roi.y + core[c] / roi.width; }
};

// Eye `id`'s core: the pixels of its panorama cell (Panorama::InCell)
// within disc_radius - h - 1 of its disc centre, grown by 2 px (so that
// the panorama's bilinear look-ups in step 6 find matched neighbours) and
// kept within that radius and H px inside the ROI's border; then every core
// pixel's measurement unit and the window moments. `image` is the eye's
// upright image, centred on its mean. `core` is empty when the cell has
// no such pixel (then nothing else is filled).
ReferenceCore FindReferenceCore(const Calibration& calibration,
                                const Panorama& panorama, const cv::Mat& image,
                                int id, int window_half, int wide_half);

}  // namespace omma

#endif  // OMMA_MEASURE_DEPTH_CORE_H_
