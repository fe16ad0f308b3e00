// Corner-level observations of a planned set of exposures.
//
// For every exposure and eye, each grid corner the eye truly sees
// (visibility.h) that is a corner of at least one whole visible marker (a
// CALTag detector finds corners through decoded markers) is projected with
// the true unit onto the warped board, then
//   pixel = true pixel + eye's detection bias + N(0, noise_px) per axis;
// with probability dropout_fraction it is dropped; with probability
// outlier_fraction it is moved by a gross offset, magnitude uniform in
// [outlier_min_px, outlier_max_px], direction uniform. Random draws come
// from the kObservations stream in (exposure, eye, corner) order. Then,
// per view, each corner is with probability wrong_id_fraction given a grid
// neighbour's id (one of the four, uniform): the two swap ids when the
// neighbour is in the view too, else the corner takes the neighbour's id;
// a corner already swapped is left alone. These draws come from the
// kWrongIds stream, so a fraction of 0 leaves every other draw as it was.
#ifndef OMMA_DATASETS_SYNTHETIC_CORNER_SIMULATOR_H_
#define OMMA_DATASETS_SYNTHETIC_CORNER_SIMULATOR_H_

#include <cstdint>
#include <vector>

#include "datasets-synthetic/exposure_planner.h"
#include "datasets-synthetic/synthetic_config.h"
#include "model/board.h"
#include "model/camera_unit.h"
#include "model/observations.h"

namespace omma {

struct SimulatedObservations {
  std::vector<Observation> observations;  // sorted (ObservationLess)
  std::vector<size_t> outlier_rows;       // indices into observations
  std::vector<size_t> wrong_id_rows;      // indices into observations
  // Per eye (id - 1): exposures in which it has any observation.
  std::vector<int> observed_exposures_per_eye;
};

SimulatedObservations SimulateCorners(
    const CameraUnit& unit, const std::vector<Eigen::Vector2d>& detection_bias,
    const Board& board, const BoardWarp& warp,
    const std::vector<PlannedExposure>& exposures,
    const ObservationConfig& config, uint64_t seed);

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_CORNER_SIMULATOR_H_
