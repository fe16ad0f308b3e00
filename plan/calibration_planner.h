// omma plan: the board poses to shoot so that a unit calibrated by the
// global bundle adjustment measures best at a target distance
// (docs/plan.md). The prediction is the information matrix of the global
// problem at the nominal unit (plan/information.h) and the n-view error it
// implies for the laser experiment's spots (plan/range_prediction.h); the
// search is a greedy covering followed by greedy rounds on the first-order
// gain, re-solved exactly after every round. No truth is read.
#ifndef OMMA_PLAN_CALIBRATION_PLANNER_H_
#define OMMA_PLAN_CALIBRATION_PLANNER_H_

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "datasets-synthetic/capture_plan.h"
#include "datasets-synthetic/exposure_planner.h"
#include "model/board.h"
#include "model/camera_unit.h"
#include "model/lens_models.h"
#include "model/unit_design.h"
#include "plan/range_prediction.h"

namespace omma {

// What a plan minimises at its target distance (docs/plan.md).
enum class PlanObjective {
  // The pooled n-view error of the laser experiment's spots (the working
  // distance of `omma inspect` and `eval distance`).
  kDistance,
  // The adjacent pairs' disparity error over their discs, the sum of
  // v^disparity_power over the pairs at the target and at
  // disparity_near_m (v a pair's mean per-coordinate variance at one
  // distance, range_prediction.h): what a depth map's epipolar search
  // needs everywhere in every disc, its weakest pairs weighed most.
  kDisparity,
};

// "distance" / "disparity"; ParsePlanObjective throws std::invalid_argument
// naming the accepted names.
const char* PlanObjectiveName(PlanObjective objective);
PlanObjective ParsePlanObjective(const std::string& name);

struct PlannerOptions {
  double target_m = 10.0;  // the distance whose predicted error is minimised
  PlanObjective objective = PlanObjective::kDistance;
  double disparity_power = 2.0;
  // kDisparity also scores the pairs at this distance (m; 0: the target
  // only), each pair a group of its own beside its group at the target.
  double disparity_near_m = 1.0;
  double disparity_grid_px = 38.0;  // measure/pair_disparity.h's grid
  // Lab limits.
  int max_exposures = 250;
  double min_distance_m = 0.5;  // rig origin to board centre
  double max_distance_m = 5.0;
  double max_tilt_deg = 45.0;  // board tilt against facing the rig
  // The lens model the unit will be calibrated in (omma calibrate
  // --lens_model): the nominal unit's eyes take it without distortion
  // (PlanningUnit), and the prediction is the calibration's in it.
  LensModelId lens_model;
  // The simulator's (and the calibration's) assumptions.
  double noise_px = 0.25;
  double max_obliquity_deg = 75.0;
  // Candidates: distances from min to max in steps of a factor
  // distance_ratio (both ends included); per distance the untilted board
  // and four tilts of tilt_fraction * max_tilt_deg about the board's x and
  // y axes; aims on a lattice of max(pitch / 2, half the board's short
  // side's angle) out to the outer ring's field.
  double distance_ratio = 1.4142135623730951;
  double tilt_fraction = 2.0 / 3.0;
  // A candidate needs one eye with this many corners (the calibration's
  // board-pose start by PnP needs 12).
  int min_corners_for_pose = 20;
  // Covering: first, every eye gets min_views_per_eye views with at least
  // min_corners_per_view corners (omma inspect's few-exposures rule).
  int min_views_per_eye = 6;
  int min_corners_per_view = 20;
  // Greedy rounds: round_size exposures per round by first-order gain, no
  // two in a round sharing more than max_round_overlap of their eyes.
  int round_size = 10;
  double max_round_overlap = 0.5;
  // The predicted error: the laser experiment's spot, the eyes pooled
  // (every eye with a complete measurement unit), and the curve's
  // distances.
  RangeSpot spot;
  std::vector<double> curve_distances_m = {
      0.5, 0.8, 1.2, 1.6, 2.0, 2.4, 3.2, 4.0, 5.0, 6.0, 8.0, 10.0, 14.0, 20.0};
  int threads = 2;

  void Check() const;  // throws std::invalid_argument naming the field
};

// Predicted pooled n-view error of one set of exposures.
struct PredictedRange {
  std::string label;
  int exposures = 0;
  std::vector<double> distances_m;
  std::vector<int> eyes;
  std::vector<std::vector<double>> eye_error_pct;  // [distance][eye]
  std::vector<double> rms_pct;          // sqrt(mean over eyes of sigma^2)
  std::vector<double> median_pct;       // median over eyes
  std::optional<double> rms_at_1pct_m;  // working distances (Crossing)
  std::optional<double> rms_at_5pct_m;
  nlohmann::json ToJson() const;
};

// The predicted pair disparity error (px, per coordinate, 1 sigma) of one
// set of exposures at one distance, adjacent pair by pair.
struct PredictedDisparity {
  double distance_m = 0.0;
  std::vector<std::pair<int, int>> pairs;
  std::vector<double> sigma_px;
  double rms_px = 0.0;  // sqrt(mean of sigma^2)
  double median_px = 0.0;
  double p90_px = 0.0;
  double max_px = 0.0;
  nlohmann::json ToJson() const;  // the summary and the worst pairs
};

struct PlannerResult {
  CapturePlan plan;
  PredictedRange planned;
  std::optional<PredictedRange> compared;  // e.g. the paper's plan
  PredictedDisparity planned_disparity;    // at target_m
  std::optional<PredictedDisparity> compared_disparity;
  int candidates = 0;
  int covering_exposures = 0;
  int objective_columns = 0;  // the columns of G the rounds score against
  std::vector<double> target_rms_per_round;     // predicted, % at target_m
  std::vector<double> disparity_rms_per_round;  // predicted, px at target_m
  double seconds = 0.0;
  nlohmann::json timing = nlohmann::json::object();
};

using PlannerProgress = std::function<void(const std::string&)>;

// The unit the planner works at: the design's nominal unit with every eye
// in `lens_model`, its distortion zero (EyeIntrinsics::WithoutDistortion).
CameraUnit PlanningUnit(const UnitDesign& design, LensModelId lens_model);

// `compare`, when given, is another set of exposures (the paper's plan,
// PlanExposures on the planning unit) whose predicted range is reported
// beside the plan's. Throws std::runtime_error when no candidate pose
// lets an eye be seen (named) or the information stays singular.
PlannerResult PlanCalibration(const UnitDesign& design, const Board& board,
                              const PlannerOptions& options,
                              const std::vector<PlannedExposure>* compare,
                              const std::string& compare_label,
                              const PlannerProgress& progress = nullptr);

// The predicted range of any set of board poses (no search).
PredictedRange PredictRange(const UnitDesign& design, const Board& board,
                            const std::vector<Pose>& rig_from_board,
                            const PlannerOptions& options,
                            const std::string& label);

// Its predicted pair disparity at options.target_m (no search).
PredictedDisparity PredictDisparity(const UnitDesign& design,
                                    const Board& board,
                                    const std::vector<Pose>& rig_from_board,
                                    const PlannerOptions& options,
                                    const std::string& label);

}  // namespace omma

#endif  // OMMA_PLAN_CALIBRATION_PLANNER_H_
