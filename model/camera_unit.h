// A camera unit: the shell and sensor description plus, per eye, its
// intrinsics, its pose eye_from_rig and its sub-image on the sensor. The
// same type holds a true (simulated) unit and an estimated one.
//
// File format "omma.camera_unit", version 1 (docs/formats.md).
#ifndef OMMA_MODEL_CAMERA_UNIT_H_
#define OMMA_MODEL_CAMERA_UNIT_H_

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model/eye_camera.h"
#include "model/file_io.h"
#include "model/pose.h"
#include "model/shell_layout.h"

namespace omma {

// Bounds of the loaders (docs/reliability.md): far beyond any real unit,
// near enough that no image, sampling or projection overflows or runs for
// ever.
inline constexpr int kMaxSensorSidePx = 50000;
inline constexpr double kMaxShellRadiusMm = 10000.0;
inline constexpr double kMaxFocalPx = 1e6;
inline constexpr double kMaxDistortion = 1e6;

struct Eye {
  int id = 0;
  int ring = 0;
  EyeIntrinsics intrinsics;
  Pose eye_from_rig;
  SubImage sub_image;
};

class CameraUnit {
 public:
  CameraUnit() = default;
  // Eyes at their nominal poses with pinhole intrinsics of focal length
  // `focal_px`, principal point at each sub-image disc centre.
  static CameraUnit Nominal(const ShellConfig& shell,
                            const SensorConfig& sensor, double focal_px);

  const ShellConfig& shell() const { return shell_; }
  const SensorConfig& sensor() const { return sensor_; }
  // The nominal layout of this unit's shell and sensor (shared, so the
  // reference stays valid while any copy of the unit lives).
  // Throws std::logic_error for a default-constructed (empty) unit.
  const ShellLayout& Layout() const;

  int EyeCount() const { return static_cast<int>(eyes_.size()); }
  const std::vector<Eye>& eyes() const { return eyes_; }
  const Eye& eye(int id) const;
  Eye& mutable_eye(int id);

  // The pose of eye b relative to eye a: b_from_a = b_from_rig * rig_from_a.
  Pose EyeBFromEyeA(int a, int b) const;

 private:
  friend CameraUnit CameraUnitFromJson(const JsonNode& node);
  ShellConfig shell_;
  SensorConfig sensor_;
  std::shared_ptr<const ShellLayout> layout_;
  std::vector<Eye> eyes_;  // eyes_[id - 1]
};

nlohmann::json ShellConfigToJson(const ShellConfig& shell);
ShellConfig ShellConfigFromJson(const JsonNode& node);
nlohmann::json SensorConfigToJson(const SensorConfig& sensor);
SensorConfig SensorConfigFromJson(const JsonNode& node);
nlohmann::json IntrinsicsToJson(const EyeIntrinsics& intrinsics);
EyeIntrinsics IntrinsicsFromJson(const JsonNode& node);

nlohmann::json CameraUnitToJson(const CameraUnit& unit);
// Validates the shell, the sensor, every eye (ids 1..N in order, rings as
// the layout has them, finite positive focal lengths, unit quaternions).
CameraUnit CameraUnitFromJson(const JsonNode& node);
void WriteCameraUnit(const std::string& path, const CameraUnit& unit);
CameraUnit ReadCameraUnit(const std::string& path);

}  // namespace omma

#endif  // OMMA_MODEL_CAMERA_UNIT_H_
