// Shared by the export tests and the fixture writer of the Python checks:
// a small calibration to export and rig points the eyes see.
#ifndef OMMA_TESTS_EXPORT_EXPORT_TEST_UTIL_H_
#define OMMA_TESTS_EXPORT_EXPORT_TEST_UTIL_H_

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "datasets-synthetic/synthetic_config.h"
#include "datasets-synthetic/unit_generator.h"
#include "model/calibration.h"
#include "model/camera_unit.h"

namespace omma::testing {

// The eye the export calibration leaves uncalibrated.
constexpr int kUncalibratedEye = 7;

// The 19-eye unit of datasets-synthetic/configs/small.json (2 rings,
// manufacturing spread, k1 k2 p1 p2 distortion) with a k3 of either sign
// on every eye, as estimates have (small.json's truth has none): so that
// every exported coefficient matters.
inline CameraUnit ExportTestUnit() {
  CameraUnit unit =
      GenerateTrueUnit(
          ReadSyntheticConfig(std::string(OMMA_CONFIG_DIR) + "/small.json"))
          .unit;
  for (const Eye& eye : unit.eyes()) {
    unit.mutable_eye(eye.id).intrinsics.mutable_parameters()[kK3] =
        (eye.id % 2 == 0 ? 1.0 : -1.0) * (20.0 + 5.0 * eye.id);
  }
  return unit;
}

// The unit as a global calibration, with kUncalibratedEye (and so its
// pairs) not calibrated.
inline Calibration ExportTestCalibration() {
  Calibration calibration = CalibrationFromUnit(ExportTestUnit(), "global");
  calibration.dataset = "small";
  EyeCalibration& failed = calibration.eyes[kUncalibratedEye - 1];
  failed.calibrated = false;
  failed.failure = "too few views";
  for (PairCalibration& pair : calibration.pairs) {
    if (pair.first == kUncalibratedEye || pair.second == kUncalibratedEye) {
      pair.calibrated = false;
      pair.failure = "eye 7 cannot be calibrated";
    }
  }
  return calibration;
}

// Rig points (mm) that eye `id` sees inside its disc: the rays of a 5 x 5
// grid over the disc (corners outside it dropped) at 2, 5 and 10 m along
// the eye's axis.
inline std::vector<Eigen::Vector3d> RigPointsSeenBy(const CameraUnit& unit,
                                                    int id) {
  const Eye& eye = unit.eye(id);
  const Eigen::Vector2d centre = eye.sub_image.UprightCentre();
  const double radius = eye.sub_image.radius_px;
  const Pose rig_from_eye = eye.eye_from_rig.Inverse();
  std::vector<Eigen::Vector3d> points;
  for (int j = -2; j <= 2; ++j) {
    for (int i = -2; i <= 2; ++i) {
      const Eigen::Vector2d offset = 0.45 * radius * Eigen::Vector2d(i, j);
      if (offset.norm() > radius) continue;
      const std::optional<Eigen::Vector3d> ray =
          eye.intrinsics.Unproject(centre + offset);
      if (!ray) continue;
      for (double depth_mm : {2000.0, 5000.0, 10000.0}) {
        points.push_back(rig_from_eye * (depth_mm / ray->z() * *ray));
      }
    }
  }
  return points;
}

}  // namespace omma::testing

#endif  // OMMA_TESTS_EXPORT_EXPORT_TEST_UTIL_H_
