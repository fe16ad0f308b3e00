// Step 5 of the depth map (depth_map.h): triangulation and confidence of
// every matched core pixel of a reference eye n2, into maps over its ROI.
//
// Each kept partner j's correspondence (n2's pixel, p_j(w_j)) lies on its
// epipolar curve (depth_sweep.h), so its binocular point, the optimal
// two-view triangulation (Triangulator), is r / w_j on n2's ray r:
//   avg-binocular:  rho = mean_j (1 / w_j)   (the paper's eqs. 5-6),
//   nview:          w = sum_j q_j w_j / sum_j q_j,  rho = 1 / w,
// q_j the match's weight (depth_refinement.h), its inverse variance in w
// up to a common factor: the n-view minimum of the reprojection error
// along n2's ray with each partner's pixel sigma from its match. A pixel
// with a refined w_j <= 0 (beyond infinity) has no depth.
//
// Confidence: the mean ZNCC of the kept partners at their refined peaks.
#ifndef OMMA_MEASURE_DEPTH_TRIANGULATION_H_
#define OMMA_MEASURE_DEPTH_TRIANGULATION_H_

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "measure/depth_core.h"
#include "measure/depth_map.h"
#include "measure/depth_refinement.h"
#include "measure/depth_selection.h"
#include "measure/depth_sweep.h"
#include "model/calibration.h"

namespace omma {

// One reference eye's results over its ROI (row-major, ROI indices).
struct EyeDepths {
  cv::Rect roi;
  std::vector<float> inverse_range;  // per method x ROI pixel (1/mm), NaN
  std::vector<float> confidence;     // 0 where no depth
  std::vector<int16_t> n3;           // every core pixel's unit, else 0
  std::vector<uint8_t> eyes_used;    // 1 + kept partners, 0 where no depth
};

// The ranges of every core pixel with kept partners into `out`, for
// options.methods; every options.keep_correspondences_every-th matched
// pixel's correspondences are appended to `correspondences` (each
// partner's pixel at its refined w_j, its sigma the refined sigma_index
// times the image shift of one coarse step). Returns the number of
// pixels with a depth.
int TriangulateCore(const Calibration& calibration, const ReferenceCore& core,
                    const std::vector<SweepPartner>& partners,
                    const InverseRangeHypotheses& hypotheses,
                    const std::vector<KeptPartners>& kept,
                    const std::vector<RefinedMatches>& refined,
                    const DepthMapOptions& options, EyeDepths* out,
                    std::vector<PixelCorrespondence>* correspondences);

}  // namespace omma

#endif  // OMMA_MEASURE_DEPTH_TRIANGULATION_H_
