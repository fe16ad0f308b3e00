// From found spots to the views a triangulation method uses: the single
// rule shared by `omma measure` and the distance experiment.
#ifndef OMMA_MEASURE_SPOT_VIEWS_H_
#define OMMA_MEASURE_SPOT_VIEWS_H_

#include <vector>

#include "measure/measurement_unit.h"
#include "measure/spot_centroid.h"
#include "measure/triangulation.h"
#include "model/camera_unit.h"

namespace omma {

// The paper samples pixels near the sub-image centres: n2 is the eye whose
// found spot lies nearest its sub-image centre. Null when none is found.
const SubImageSpot* ReferenceSpot(const std::vector<SubImageSpot>& spots,
                                  const CameraUnit& unit);

// n2 first, then the unit's partners with a found spot (n3 only for a
// binocular), then, for n-view, every other eye with a found spot. Spots
// flagged at_disc_edge (possibly cut by the disc, hence biased) are left
// out of the partners. The sigma is the detector's (at least 1e-3 px), or
// sigma_override_px when positive. Throws std::runtime_error naming the
// unit when no partner remains.
std::vector<PointView> ViewsForMethod(const std::vector<SubImageSpot>& spots,
                                      const AddressedUnit& address,
                                      TriangulationMethod method,
                                      double sigma_override_px = 0.0);

}  // namespace omma

#endif  // OMMA_MEASURE_SPOT_VIEWS_H_
