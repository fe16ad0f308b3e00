// Where a test spot goes: the paper's laser spot near an eye's optical axis,
// offset towards the neighbour that gives the eye a complete measurement
// unit, and which eyes have one. Shared by the distance experiment (eval),
// the predicted errors of inspect and plan, and `omma render-spot`.
#ifndef OMMA_MEASURE_SPOT_POINTS_H_
#define OMMA_MEASURE_SPOT_POINTS_H_

#include <Eigen/Core>
#include <vector>

#include "model/camera_unit.h"

namespace omma {

// The neighbour n3 a spot of `eye` is offset towards: the lowest id among
// the neighbours that give the eye a complete measurement unit (the lowest
// id of all when none does).
int TargetNeighbour(const CameraUnit& unit, int eye);

// The spot distance_mm from `eye`'s optical centre, offset_deg off its
// axis towards TargetNeighbour. With a 14 degree field and a 7 degree
// pitch, a spot exactly on the axis would sit on the edges of the
// neighbours' sub-image discs (cut, biased, or missed); 2.5 degrees puts it
// 4.5 degrees from n3's axis and about 6.1 degrees from n1's and n4's,
// inside all four discs.
Eigen::Vector3d ExperimentSpotPoint(const CameraUnit& unit, int eye,
                                    double distance_mm, double offset_deg);

// Every eye with a complete measurement unit towards its target neighbour.
std::vector<int> EyesWithCompleteUnits(const CameraUnit& unit);

}  // namespace omma

#endif  // OMMA_MEASURE_SPOT_POINTS_H_
