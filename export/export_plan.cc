#include "export/export_plan.h"

#include <optional>
#include <set>
#include <stdexcept>

#include "model/shell_layout.h"

namespace omma {
namespace {

// solver.rig_unreached_eyes of a zhang-pairs calibration, when present.
std::set<int> EyesWithoutPose(const Calibration& calibration) {
  std::set<int> ids;
  const nlohmann::json& solver = calibration.solver;
  if (!solver.is_object() || !solver.contains("rig_unreached_eyes")) return ids;
  const nlohmann::json& unreached = solver["rig_unreached_eyes"];
  if (!unreached.is_array()) return ids;
  for (const nlohmann::json& id : unreached) {
    if (id.is_number_integer()) ids.insert(id.get<int>());
  }
  return ids;
}

std::string PairSkipReason(const Calibration& calibration,
                           const std::set<int>& exported, int first,
                           int second) {
  for (int id : {first, second}) {
    if (!exported.count(id)) {
      return "eye " + std::to_string(id) + " is not exported";
    }
  }
  const PairCalibration* pair = calibration.FindPair(first, second);
  if (pair == nullptr) return "not in the calibration's pair table";
  if (!pair->calibrated) {
    return "not calibrated" +
           (pair->failure.empty() ? std::string() : ": " + pair->failure);
  }
  return "";
}

}  // namespace

ExportPlan PlanExport(const Calibration& calibration) {
  ExportPlan plan;
  const std::set<int> without_pose = EyesWithoutPose(calibration);
  for (const EyeCalibration& eye : calibration.eyes) {
    if (!eye.calibrated) {
      plan.skipped_eyes.push_back(
          {eye.id,
           "not calibrated" +
               (eye.failure.empty() ? std::string() : ": " + eye.failure)});
    } else if (without_pose.count(eye.id)) {
      plan.skipped_eyes.push_back(
          {eye.id,
           "no pose: the zhang-pairs rig did not reach it "
           "(solver.rig_unreached_eyes)"});
    } else {
      plan.eyes.push_back(eye.id);
    }
  }
  if (plan.eyes.empty()) {
    throw std::invalid_argument(
        "the calibration has no eye with intrinsics and a pose to export");
  }
  plan.lens_model = CalibrationLensModel(calibration, plan.eyes);

  const std::set<int> exported(plan.eyes.begin(), plan.eyes.end());
  for (const auto& [first, second] :
       calibration.unit.Layout().AdjacentPairs()) {
    const std::string reason =
        PairSkipReason(calibration, exported, first, second);
    if (reason.empty()) {
      plan.pairs.push_back(
          {first, second, *calibration.PairPose(first, second)});
    } else {
      plan.skipped_pairs.push_back({first, second, reason});
    }
  }
  return plan;
}

std::string RigFrameDescription(const Calibration& calibration) {
  const std::string& method = calibration.method;
  const std::string shell =
      "the shell frame: origin at the sphere centre, z along the nominal "
      "axis of the centre eye (towards the scene), x towards the ring start";
  if (method == "zhang-pairs") {
    return "the nominal pose of the centre eye in " + shell +
           "; the other eyes chained from it through the pair extrinsics";
  }
  if (method == "global/no-shell-prior") {
    return "the centre eye held at its nominal pose in " + shell;
  }
  return shell;
}

}  // namespace omma
