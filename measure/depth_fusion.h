// Step 6 of the depth map (depth_map.h): fusion of one reference eye's
// results (depth_triangulation.h) onto the panorama.
//
// Every panorama pixel the eye owns (Panorama::PixelsOf) samples the
// eye's maps at its upright pixel x2 (Panorama::upright, the direction at
// infinity): bilinearly in inverse range where its four neighbours all
// have a depth within 5 % of each other (relative to the smallest), else
// the nearest pixel's, if it has one. The range is 1 / w; the measurement
// unit (n3) is the nearest pixel's; the confidence and the eyes used are
// the nearest pixel's where it has a depth and the first method's range
// is set.
#ifndef OMMA_MEASURE_DEPTH_FUSION_H_
#define OMMA_MEASURE_DEPTH_FUSION_H_

#include <cstddef>

#include "measure/depth_map.h"
#include "measure/depth_triangulation.h"
#include "measure/panorama.h"

namespace omma {

// Writes eye `id`'s panorama pixels of out->range_mm (per method),
// unit_n3, confidence and eyes_used; other pixels are left as they are,
// so the eyes may be fused in parallel.
void FuseEyeDepths(const Panorama& panorama, int id, const EyeDepths& depths,
                   size_t methods, DepthMap* out);

}  // namespace omma

#endif  // OMMA_MEASURE_DEPTH_FUSION_H_
