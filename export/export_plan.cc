#include "export/export_plan.h"

#include <optional>
#include <set>
#include <stdexcept>

#include "model/shell_layout.h"

namespace omma {
namespace {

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
  for (const EyeCalibration& eye : calibration.eyes) {
    if (!eye.calibrated) {
      plan.skipped_eyes.push_back(
          {eye.id,
           "not calibrated" +
               (eye.failure.empty() ? std::string() : ": " + eye.failure)});
    } else if (!calibration.HasRigPose(eye.id)) {
      plan.skipped_eyes.push_back(
          {eye.id,
           "no pose: the rig did not reach it (rig_frame.eyes_without_pose)"});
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
  return calibration.rig_frame.description.empty()
             ? std::string("not stated by the calibration")
             : calibration.rig_frame.description;
}

}  // namespace omma
