// Step 4 of the depth map (depth_map.h): sub-pixel refinement of every
// kept partner's match, per partner of a reference eye.
//
// The coarse starts b (step 3, hypothesis indices) of the pixels where
// the partner is kept are averaged over each pixel's (2h + 1)^2 window, a
// smooth start surface b~ (pixels without one take the nearest mean, row
// by row, then column by column). A second sweep evaluates the ZNCC with
// every window pixel q at its own hypothesis b~(q) + f, for the fine
// offsets f in {-1/2, -1/4, 0, 1/4, 1/2} steps: the offset aligns the
// start surface over the window with the true one, so the estimate is the
// window's mean start plus f*, and the start's own noise at the pixel
// does not leak in. Where b~ stays within one step over the wide
// (2H + 1)^2 window (and the partner sees all five offsets with it), the
// wide window's ZNCC is used, else the sweep's window's (near a depth
// edge). The parabola through the best f and its neighbours gives f*, and
//   index = mean(b~ over the window) + f*.
// (A parabola on the 1-step samples alone is biased by up to ~0.05 px,
// "pixel locking"; on quarter steps the bias is below 0.005 px.)
//
// Each match's weight is its Fisher information in w up to a common
// factor: with the ZNCC peak rho and its curvature kappa (per step^2) over
// n window pixels, var(index) ~ (1 - rho) / (n kappa), so
//   weight = n kappa / (1 - rho),  sigma_index = sqrt((1 - rho) / (n kappa)),
// 1 - rho floored at 0.005.
// Where the best offset is not bracketed (an end of the offsets, or a
// neighbour the partner does not see), the start b is kept, with rho the
// coarse curve's ZNCC at round(b) (0 where unseen), weight n / (1 - rho)
// over the sweep's window and sigma_index 1/2. (The two disagree: that
// weight belongs to a sigma_index of 1 / sqrt(weight), a few hundredths
// of a step; tests/measure/depth_map_test.cc measures the effect.)
#ifndef OMMA_MEASURE_DEPTH_REFINEMENT_H_
#define OMMA_MEASURE_DEPTH_REFINEMENT_H_

#include <array>
#include <vector>

#include "measure/depth_core.h"
#include "measure/depth_selection.h"
#include "measure/depth_sweep.h"

namespace omma {

struct RefinedMatch {
  double index = 0.0;  // hypothesis index of w_j
  double weight = 0.0;
  double zncc = 0.0;  // at the refined peak
  double sigma_index = 0.0;
};

// One core pixel's refined matches, in the order of its KeptPartners.
using RefinedMatches = std::array<RefinedMatch, kMaxPartners>;

// The refined match of every kept partner of every core pixel (file
// comment); the partners' coarse curves are read from `partners`.
std::vector<RefinedMatches> RefineMatches(
    const ReferenceCore& core, const std::vector<SweepPartner>& partners,
    const InverseRangeHypotheses& hypotheses,
    const std::vector<KeptPartners>& kept, SweepWorkspace* work);

}  // namespace omma

#endif  // OMMA_MEASURE_DEPTH_REFINEMENT_H_
