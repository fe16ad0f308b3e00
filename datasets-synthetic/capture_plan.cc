#include "datasets-synthetic/capture_plan.h"

#include <cmath>
#include <set>

namespace omma {

void CapturePlan::CheckBoard(const Board& board,
                             const std::string& file) const {
  if (board.rows() != board_rows || board.cols() != board_cols ||
      std::abs(board.pitch_mm() - board_pitch_mm) > 1e-6) {
    throw FormatError(
        file + ": key \"board\": the plan is for a board of " +
        std::to_string(board_rows) + " x " + std::to_string(board_cols) +
        " markers of " + std::to_string(board_pitch_mm) +
        " mm, expected the config's " + std::to_string(board.rows()) + " x " +
        std::to_string(board.cols()) + " of " +
        std::to_string(board.pitch_mm()) + " mm");
  }
}

std::vector<PlannedExposure> CapturePlan::Exposures() const {
  std::vector<PlannedExposure> exposures;
  for (const CapturePose& p : poses) {
    PlannedExposure e;
    e.pose_set = p.order - 1;
    e.aim = p.aim;
    e.rig_from_board = p.rig_from_board;
    exposures.push_back(e);
  }
  return exposures;
}

nlohmann::json CapturePlanToJson(const CapturePlan& plan) {
  nlohmann::json poses = nlohmann::json::array();
  for (const CapturePose& p : plan.poses) {
    poses.push_back({{"order", p.order},
                     {"distance_mm", p.distance_mm},
                     {"tilt_x_deg", p.tilt_x_deg},
                     {"tilt_y_deg", p.tilt_y_deg},
                     {"roll_deg", p.roll_deg},
                     {"aim", {p.aim.x(), p.aim.y(), p.aim.z()}},
                     {"rig_from_board", PoseToJson(p.rig_from_board)},
                     {"eyes", p.eyes},
                     {"stage", p.stage}});
  }
  nlohmann::json out = {{"format", "omma.capture_plan"},
                        {"version", 1},
                        {"design", plan.design},
                        {"board",
                         {{"rows", plan.board_rows},
                          {"cols", plan.board_cols},
                          {"pitch_mm", plan.board_pitch_mm}}},
                        {"poses", poses}};
  for (const auto& [key, value] : plan.details.items()) out[key] = value;
  return out;
}

CapturePlan CapturePlanFromJson(const JsonNode& node) {
  node.CheckFormat("omma.capture_plan", 1);
  CapturePlan plan;
  plan.design = node.String("design");
  const JsonNode board = node["board"];
  plan.board_rows = board.IntAtLeast("rows", 1);
  plan.board_cols = board.IntAtLeast("cols", 1);
  plan.board_pitch_mm = board.NumberAbove("pitch_mm", 0.0);
  const JsonNode poses = node["poses"];
  if (poses.Size() == 0) poses.Fail("expected at least one pose");
  std::set<int> orders;
  for (size_t i = 0; i < poses.Size(); ++i) {
    const JsonNode p = poses[i];
    CapturePose pose;
    pose.order = p.IntAtLeast("order", 1);
    if (!orders.insert(pose.order).second) {
      p["order"].Fail("expected each order once");
    }
    pose.distance_mm = p.NumberAbove("distance_mm", 0.0);
    pose.tilt_x_deg = p.NumberIn("tilt_x_deg", -90.0, 90.0);
    pose.tilt_y_deg = p.NumberIn("tilt_y_deg", -90.0, 90.0);
    pose.roll_deg = p.NumberIn("roll_deg", -180.0, 180.0);
    const std::vector<double> aim = p["aim"].Numbers(3);
    pose.aim = Eigen::Vector3d(aim[0], aim[1], aim[2]);
    if (!(pose.aim.norm() > 0)) p["aim"].Fail("expected a non-zero direction");
    pose.aim.normalize();
    pose.rig_from_board = PoseFromJson(p["rig_from_board"]);
    const JsonNode eyes = p["eyes"];
    for (size_t k = 0; k < eyes.Size(); ++k) {
      pose.eyes.push_back(eyes[k].Int(1, 1 << 20));
    }
    pose.stage = p.String("stage");
    plan.poses.push_back(pose);
  }
  for (const auto& [key, value] : node.Raw().items()) {
    if (key != "format" && key != "version" && key != "design" &&
        key != "board" && key != "poses") {
      plan.details[key] = value;
    }
  }
  return plan;
}

CapturePlan ReadCapturePlan(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  return CapturePlanFromJson(JsonNode::Root(json, path));
}

void WriteCapturePlan(const std::string& path, const CapturePlan& plan) {
  WriteJsonFile(path, CapturePlanToJson(plan));
}

}  // namespace omma
