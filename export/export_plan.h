// What an export carries: the eyes that have intrinsics and a pose, the
// adjacent pairs between them with a calibrated relative pose, the lens
// model, and what is left out and why. Every format writes the same plan.
#ifndef OMMA_EXPORT_EXPORT_PLAN_H_
#define OMMA_EXPORT_EXPORT_PLAN_H_

#include <string>
#include <vector>

#include "export/lens_export.h"
#include "model/calibration.h"
#include "model/pose.h"

namespace omma {

struct SkippedEye {
  int id = 0;
  std::string reason;
};

// An adjacent pair (first < second) and its relative pose from the
// calibration's pair table (Calibration::PairPose): zhang-pairs' own
// stereo result, or for global the rig's eye_b_from_rig * rig_from_eye_a.
struct ExportedPair {
  int first = 0;
  int second = 0;
  Pose second_from_first;
};

struct SkippedPair {
  int first = 0;
  int second = 0;
  std::string reason;
};

struct ExportPlan {
  LensModel lens_model = LensModel::kOpenCv5;
  std::vector<int> eyes;  // exported, ascending ids
  std::vector<SkippedEye> skipped_eyes;
  std::vector<ExportedPair> pairs;  // ascending (first, second)
  std::vector<SkippedPair> skipped_pairs;
};

// An eye is exported when it is calibrated and has a pose
// (Calibration::HasRigPose: a rig chained from pairs may not reach every
// eye, whose eye_from_rig is then a nominal placeholder). A pair is exported
// when both eyes are and its pair pose is calibrated. Throws
// std::invalid_argument when no eye can be exported.
ExportPlan PlanExport(const Calibration& calibration);

// The calibration's rig frame in words, for the files' headers
// (Calibration::rig_frame).
std::string RigFrameDescription(const Calibration& calibration);

}  // namespace omma

#endif  // OMMA_EXPORT_EXPORT_PLAN_H_
