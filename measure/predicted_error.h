// Pieces of the predicted 3D error shared by `omma inspect` and `omma plan`:
// the spots a perfect detector would find for a point, and where an error
// curve against distance crosses a level (the working distance).
#ifndef OMMA_EVAL_PREDICTED_ERROR_H_
#define OMMA_EVAL_PREDICTED_ERROR_H_

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "measure/spot_centroid.h"
#include "model/camera_unit.h"

namespace omma {

// A simulated spot this close to a disc's rim is flagged at_disc_edge, as
// the spot detector flags a spot of about 1 px within 3 of its sizes.
constexpr double kSpotEdgeMarginPx = 3.0;

// The spots a perfect detector would find for a point in the rig, as the
// unit itself projects it (one per eye, index id - 1; found where the
// point projects into the eye's disc), each with centroid sigma sigma_px:
// the predicted error is then the unit's calibration error plus the
// centroid noise.
std::vector<SubImageSpot> SimulatedSpots(const CameraUnit& unit,
                                         const Eigen::Vector3d& point,
                                         double sigma_px);

// Where the curve, going out from its minimum (the error is smallest near
// the boards' distance and grows on both sides), first reaches `level`,
// interpolated linearly in log(distance) and log(error) between the
// bracketing samples; 0 when even the minimum is above the level, empty
// when the curve stays below it. NaN values are skipped.
std::optional<double> Crossing(const std::vector<double>& distances,
                               const std::vector<double>& values, double level);

}  // namespace omma

#endif  // OMMA_EVAL_PREDICTED_ERROR_H_
