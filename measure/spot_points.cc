#include "measure/spot_points.h"

#include <Eigen/Geometry>

namespace omma {
namespace {

// Unit direction offset_rad from eye's axis towards the target's axis.
Eigen::Vector3d SpotDirection(const CameraUnit& unit, int eye, int target,
                              double offset_rad) {
  const Eigen::Vector3d a = unit.eye(eye).eye_from_rig.Inverse().rotation() *
                            Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d b = unit.eye(target).eye_from_rig.Inverse().rotation() *
                            Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d axis = a.cross(b).normalized();
  return Eigen::AngleAxisd(offset_rad, axis) * a;
}

}  // namespace

int TargetNeighbour(const CameraUnit& unit, int eye) {
  const ShellLayout& layout = unit.Layout();
  int best = 0;
  for (int n : layout.Eye(eye).neighbours) {
    const bool complete = layout.UnitFor(eye, n).IsComplete();
    const bool best_complete =
        best != 0 && layout.UnitFor(eye, best).IsComplete();
    if (best == 0 || (complete && !best_complete) ||
        (complete == best_complete && n < best)) {
      best = n;
    }
  }
  return best;
}

Eigen::Vector3d ExperimentSpotPoint(const CameraUnit& unit, int eye,
                                    double distance_mm, double offset_deg) {
  const Eigen::Vector3d direction = SpotDirection(
      unit, eye, TargetNeighbour(unit, eye), DegToRad(offset_deg));
  return unit.eye(eye).eye_from_rig.InverseTranslation() +
         distance_mm * direction;
}

std::vector<int> EyesWithCompleteUnits(const CameraUnit& unit) {
  std::vector<int> eyes;
  for (int id = 1; id <= unit.EyeCount(); ++id) {
    if (unit.Layout().UnitFor(id, TargetNeighbour(unit, id)).IsComplete()) {
      eyes.push_back(id);
    }
  }
  return eyes;
}

}  // namespace omma
