// Shared helpers of the spot tests: small camera units and points on an
// eye's axis.
#ifndef OMMA_TESTS_MEASURE_SPOT_TEST_UTIL_H_
#define OMMA_TESTS_MEASURE_SPOT_TEST_UTIL_H_

#include <Eigen/Core>
#include <string>

#include "datasets-synthetic/synthetic_config.h"
#include "datasets-synthetic/unit_generator.h"
#include "model/camera_unit.h"

namespace omma::testing {

constexpr double kFocalPx = 1550.0;

// Pinhole eyes at their nominal poses on a square sensor.
inline CameraUnit NominalUnit(int rings, int sensor_px) {
  ShellConfig shell;
  shell.rings = rings;
  SensorConfig sensor;
  sensor.width_px = sensor_px;
  sensor.height_px = sensor_px;
  return CameraUnit::Nominal(shell, sensor, kFocalPx);
}

// 2 rings (19 eyes, centre eye 19) on a 2048 x 2048 sensor.
inline CameraUnit SmallNominalUnit() { return NominalUnit(2, 2048); }

// 1 ring (7 eyes, centre eye 7) on a 1200 x 1200 sensor: the cheapest
// unit for many renders.
inline CameraUnit TinyNominalUnit() { return NominalUnit(1, 1200); }

// The true unit of datasets-synthetic/configs/small.json (distortion and
// manufacturing spread).
inline CameraUnit SmallTrueUnit() {
  return GenerateTrueUnit(
             ReadSyntheticConfig(std::string(OMMA_CONFIG_DIR) + "/small.json"))
      .unit;
}

// The point `distance_mm` in front of eye `id`'s optical centre along its
// (true) optical axis, in the rig frame.
inline Eigen::Vector3d PointOnAxis(const CameraUnit& unit, int id,
                                   double distance_mm) {
  const Pose rig_from_eye = unit.eye(id).eye_from_rig.Inverse();
  return rig_from_eye * Eigen::Vector3d(0.0, 0.0, distance_mm);
}

// The point `distance_mm` from the midpoint of eyes a's and b's optical
// centres along the mean of their axes (rig frame): for neighbours, the
// middle of the rhombus of the measurement unit (a, b and their two common
// neighbours all see it beyond about 0.5 m).
inline Eigen::Vector3d PointBetween(const CameraUnit& unit, int a, int b,
                                    double distance_mm) {
  const Pose rig_from_a = unit.eye(a).eye_from_rig.Inverse();
  const Pose rig_from_b = unit.eye(b).eye_from_rig.Inverse();
  const Eigen::Vector3d z(0.0, 0.0, 1.0);
  const Eigen::Vector3d axis =
      (rig_from_a.RotationMatrix() * z + rig_from_b.RotationMatrix() * z)
          .normalized();
  const Eigen::Vector3d origin =
      0.5 * (rig_from_a.translation() + rig_from_b.translation());
  return origin + distance_mm * axis;
}

}  // namespace omma::testing

#endif  // OMMA_TESTS_MEASURE_SPOT_TEST_UTIL_H_
