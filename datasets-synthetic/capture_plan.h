// A capture plan: the board poses a lab shoots to calibrate a unit, in the
// order to shoot them (written by `omma plan`, simulated by `omma simulate
// --plan`). File format "omma.capture_plan" v1 (docs/formats.md).
#ifndef OMMA_DATASETS_SYNTHETIC_CAPTURE_PLAN_H_
#define OMMA_DATASETS_SYNTHETIC_CAPTURE_PLAN_H_

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "datasets-synthetic/exposure_planner.h"
#include "model/board.h"
#include "model/file_io.h"
#include "model/pose.h"

namespace omma {

struct CapturePose {
  int order = 0;  // 1-based: the shooting order
  // How the board stands (BoardPoseForAim): its centre on the aim at
  // distance_mm from the rig origin, facing the rig, then tilted about its
  // own x and y axes and rolled about its normal.
  double distance_mm = 0.0;
  double tilt_x_deg = 0.0;
  double tilt_y_deg = 0.0;
  double roll_deg = 0.0;
  Eigen::Vector3d aim = Eigen::Vector3d::UnitZ();  // rig frame, unit
  Pose rig_from_board;    // authoritative: what the simulator uses
  std::vector<int> eyes;  // eyes that see >= min corners (nominal unit)
  std::string stage;      // which step of the search chose it
};

struct CapturePlan {
  std::string design;  // the unit design's name
  int board_rows = 0;
  int board_cols = 0;
  double board_pitch_mm = 0.0;
  std::vector<CapturePose> poses;
  // Everything else of the file (target, limits, predicted errors, the
  // search's record), written as given and read back unvalidated.
  nlohmann::json details = nlohmann::json::object();

  // Throws FormatError naming `file` when the plan's board is not `board`.
  void CheckBoard(const Board& board, const std::string& file) const;
  // The plan as the simulator's exposures (pose set = order - 1).
  std::vector<PlannedExposure> Exposures() const;
};

nlohmann::json CapturePlanToJson(const CapturePlan& plan);
CapturePlan CapturePlanFromJson(const JsonNode& node);
CapturePlan ReadCapturePlan(const std::string& path);
void WriteCapturePlan(const std::string& path, const CapturePlan& plan);

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_CAPTURE_PLAN_H_
