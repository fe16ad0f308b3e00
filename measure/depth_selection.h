// Step 3 of the depth map (depth_map.h): selection and consistency on the
// coarse sweep's ZNCC curves, per core pixel of a reference eye.
//
// The unit's cost C(k) is the mean ZNCC of the partners in use that see
// hypothesis k; k* its maximum. A partner stays in use when its own ZNCC at
// k* is at least min_zncc and its own peak lies within one step of k* (an
// occluded or mismatching eye is dropped, and k* chosen again from those
// left, at most kMaxPartners times). A pixel is matched when one partner
// is left (min_zncc_single when it is the only one, as no other eye
// confirms it), C(k*) >= min_zncc, and its reference window has texture:
// a standard deviation of at least min_texture_dn, and a 3 x 3
// neighbourhood holding at least 5 % of the window's mean 3 x 3 variance
// (a window whose texture lies to one side, a surface's border against a
// flat background, matches that surface, and its depth would spread h px
// into the background). Each kept partner's start b is its own peak next
// to k* (within one step) refined by the parabola through its neighbours.
#ifndef OMMA_MEASURE_DEPTH_SELECTION_H_
#define OMMA_MEASURE_DEPTH_SELECTION_H_

#include <algorithm>
#include <array>
#include <vector>

#include "measure/depth_core.h"
#include "measure/depth_map.h"
#include "measure/depth_sweep.h"

namespace omma {

// A partner's coarse sweep keeps pixel i's curve at
// partners[partner].curve + index * hypotheses.
struct KeptPartner {
  int partner = -1;
  int index = -1;
  double start = 0.0;  // b, hypothesis index
};

// The partners kept at one core pixel (count 0: no depth), in the order
// of the pixel's unit.
struct KeptPartners {
  std::array<KeptPartner, kMaxPartners> partners;
  int count = 0;
};

// The vertex of the parabola through (-1, a), (0, b), (1, c), clamped to
// [-1, 1]; 0 when it does not open downwards.
inline double ParabolaVertex(double a, double b, double c) {
  const double curvature = a - 2.0 * b + c;
  if (!(curvature < 0.0)) return 0.0;
  return std::clamp(0.5 * (a - c) / curvature, -1.0, 1.0);
}

// The kept partners of every core pixel (file comment). `min_variance` is
// min_texture_dn^2 in the image's DN.
std::vector<KeptPartners> SelectPartners(
    const ReferenceCore& core, const std::vector<SweepPartner>& partners,
    int hypotheses, const DepthMapOptions& options, double min_variance);

}  // namespace omma

#endif  // OMMA_MEASURE_DEPTH_SELECTION_H_
