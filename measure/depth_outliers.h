// The end of step 4 of the depth map (depth_map.h): outliers and depth
// edges, on the mean refined inverse range w of every matched core pixel
// (the mean over its kept partners).
//
// An isolated wrong match differs from the median of the eight pixels
// 2 px around it (at least three of them matched) by more than 8 % of its
// w: it has no depth. Then a window that straddles a depth edge holds two
// surfaces and its match takes the more textured one's depth (the edge
// "fattens"), so a pixel whose (2h + 1)^2 window still holds inverse
// ranges more than 20 % of its own apart has no depth either. The
// outliers go first because the window test would drop every window
// holding one: on paper-default's far scene (truth calibration) an
// outlier bound of 20 % left 84.7 % completeness at 0.86 % wrong pixels,
// 8 % gives 91.9 % at 0.91 %.
#ifndef OMMA_MEASURE_DEPTH_OUTLIERS_H_
#define OMMA_MEASURE_DEPTH_OUTLIERS_H_

#include <vector>

#include "measure/depth_core.h"
#include "measure/depth_refinement.h"
#include "measure/depth_selection.h"
#include "measure/depth_sweep.h"

namespace omma {

// Sets kept[c].count to 0 for the outliers and the pixels at depth edges.
void RejectOutliersAndDepthEdges(const ReferenceCore& core,
                                 const InverseRangeHypotheses& hypotheses,
                                 const std::vector<RefinedMatches>& refined,
                                 std::vector<KeptPartners>* kept);

}  // namespace omma

#endif  // OMMA_MEASURE_DEPTH_OUTLIERS_H_
