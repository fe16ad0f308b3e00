// The paper's calibration procedure as a plan: pose sets (board distance
// and tilt), each swept over the field in several exposures, so that every
// eye gets at least min_qualifying_per_eye exposures in which it sees at
// least min_markers_per_view whole markers.
//
// The paper's numbers leave little slack (about 10 qualifying eyes per
// exposure, 127 x 15 qualifying views in about 200 exposures), so the aims
// are chosen as a greedy covering of the eyes, not at random:
//  1. Candidate aims: a hexagonal lattice of directions at pitch /
//     aim_subdivision, mapped like the eyes (azimuthal equidistant), one
//     ring of eyes beyond the patch. The board centre is put on the aim at
//     the pose set's distance, its printed face towards the rig, its x axis
//     along the rig's x, then tilted about its x and y axes and rolled.
//  2. For every pose set and aim, the eyes that would qualify (computed
//     with the true unit: the experimenter watches the live image).
//  3. Pose set s raises every eye to a cumulative target
//     ceil((s + 1) * min_qualifying / sets): repeatedly take the aim
//     qualifying the most eyes still below target (ties: more qualifying
//     eyes, then the first aim).
//  4. Top-up from any pose set until every eye has min_qualifying, then
//     fill up to target_exposures favouring the least covered eyes; never
//     more than max_exposures.
#ifndef OMMA_DATASETS_SYNTHETIC_EXPOSURE_PLANNER_H_
#define OMMA_DATASETS_SYNTHETIC_EXPOSURE_PLANNER_H_

#include <Eigen/Core>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "datasets-synthetic/synthetic_config.h"
#include "model/board.h"
#include "model/camera_unit.h"
#include "model/pose.h"

namespace omma {

struct PlannedExposure {
  int pose_set = 0;
  Eigen::Vector3d aim = Eigen::Vector3d::UnitZ();  // rig frame, unit
  Pose rig_from_board;
  std::vector<int> qualifying_eyes;  // ascending ids
};

struct ExposurePlan {
  std::vector<PlannedExposure> exposures;
  std::vector<int> qualifying_per_eye;  // index id - 1
  int MinQualifying() const;
  double MedianQualifying() const;
};

// The plan cannot give every eye its views; what() names the eyes.
class PlanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The board pose for an aim direction and a pose set (step 1 above).
Pose BoardPoseForAim(const Board& board, const Eigen::Vector3d& aim,
                     const PoseSet& set);

// Directions of a hexagonal lattice of step step_rad, mapped like the
// eyes (azimuthal equidistant: polar angle = lattice radius), out to
// `extent` steps from the centre (the rig's +z).
std::vector<Eigen::Vector3d> AimLattice(double step_rad, int extent);

// The eyes (ascending ids) that see at least min_markers whole markers of
// the board at `pose` (step 2 above).
std::vector<int> QualifyingEyes(const CameraUnit& unit, const Board& board,
                                const BoardWarp& warp, const Pose& pose,
                                int min_markers, double max_obliquity_rad);

// A plan of given exposures (pose set, aim, rig_from_board, e.g. from a
// capture plan file): fills in their qualifying eyes and the counts.
ExposurePlan PlanAtPoses(const CameraUnit& unit, const Board& board,
                         const BoardWarp& warp,
                         std::vector<PlannedExposure> exposures,
                         int min_markers, double max_obliquity_rad);

using ProgressCallback = std::function<void(const std::string&)>;

ExposurePlan PlanExposures(const CameraUnit& unit, const Board& board,
                           const BoardWarp& warp,
                           const ExposurePlanConfig& plan_config,
                           double max_obliquity_rad,
                           const ProgressCallback& progress = nullptr);

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_EXPOSURE_PLANNER_H_
