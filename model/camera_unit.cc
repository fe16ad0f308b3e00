#include "model/camera_unit.h"

#include <algorithm>
#include <stdexcept>

namespace omma {
namespace {

// Files written before lens models had opencv5's keys and, for simulated
// true eyes, OpenCV's further terms under "unmodelled": read as opencv12.
const char* const kLegacyUnmodelledNames[] = {"k4", "k5", "k6", "s1",
                                              "s2", "s3", "s4"};

nlohmann::json SubImageToJson(const SubImage& s) {
  return {{"centre_px", {s.centre_px.x(), s.centre_px.y()}},
          {"radius_px", s.radius_px},
          {"window_xy_size", {s.window_x, s.window_y, s.window_size}}};
}

SubImage SubImageFromJson(const JsonNode& node, const SensorConfig& sensor) {
  SubImage s;
  const JsonNode window = node["window_xy_size"];
  if (window.Size() != 3) window.Fail("expected [x, y, size]");
  s.window_x = window[0].Int();
  s.window_y = window[1].Int();
  s.window_size = window[2].Int();
  // In 64 bits: x + size of two ints does not overflow.
  if (s.window_x < 0 || s.window_y < 0 || s.window_size < 1 ||
      static_cast<long long>(s.window_x) + s.window_size > sensor.width_px ||
      static_cast<long long>(s.window_y) + s.window_size > sensor.height_px) {
    window.Fail("expected a window inside the " +
                std::to_string(sensor.width_px) + " x " +
                std::to_string(sensor.height_px) + " sensor");
  }
  const JsonNode centre = node["centre_px"];
  if (centre.Size() != 2) centre.Fail("expected [u, v]");
  // The disc lies in its window (brief section 3): centre inside it, radius
  // at most half its side.
  s.centre_px = {
      centre[0].Number(NumberRange::In(s.window_x, s.window_x + s.window_size)),
      centre[1].Number(
          NumberRange::In(s.window_y, s.window_y + s.window_size))};
  s.radius_px = node.Number("radius_px",
                            NumberRange::AboveAtMost(0.0, 0.5 * s.window_size));
  node.CheckNoUnknownKeys();
  return s;
}

}  // namespace

CameraUnit CameraUnit::Nominal(const ShellConfig& shell,
                               const SensorConfig& sensor, double focal_px) {
  CameraUnit unit;
  unit.sensor_ = sensor;
  unit.layout_ = std::make_shared<const ShellLayout>(shell, sensor);
  unit.shell_ = unit.layout_->shell();  // rings of an explicit eye list
  for (const NominalEye& nominal : unit.layout_->Eyes()) {
    Eye eye;
    eye.id = nominal.id;
    eye.ring = nominal.ring;
    const Eigen::Vector2d centre = nominal.sub_image.UprightCentre();
    eye.intrinsics = EyeIntrinsics::Pinhole(focal_px, centre.x(), centre.y());
    eye.eye_from_rig = nominal.eye_from_rig;
    eye.sub_image = nominal.sub_image;
    unit.eyes_.push_back(eye);
  }
  return unit;
}

const ShellLayout& CameraUnit::Layout() const {
  if (!layout_)
    throw std::logic_error("CameraUnit: an empty unit has no layout");
  return *layout_;
}

const Eye& CameraUnit::eye(int id) const {
  if (id < 1 || id > EyeCount()) {
    throw std::out_of_range("eye " + std::to_string(id) +
                            " is not in this unit (eyes 1.." +
                            std::to_string(EyeCount()) + ")");
  }
  return eyes_[id - 1];
}

Eye& CameraUnit::mutable_eye(int id) {
  return const_cast<Eye&>(static_cast<const CameraUnit*>(this)->eye(id));
}

Pose CameraUnit::EyeBFromEyeA(int a, int b) const {
  return eye(b).eye_from_rig * eye(a).eye_from_rig.Inverse();
}

nlohmann::json ShellConfigToJson(const ShellConfig& shell) {
  nlohmann::json json = {{"radius_mm", shell.radius_mm},
                         {"pitch_deg", shell.pitch_deg},
                         {"half_fov_deg", shell.half_fov_deg}};
  if (!shell.IsExplicit()) {
    json["rings"] = shell.rings;
    return json;
  }
  nlohmann::json eyes = nlohmann::json::array();
  for (const DesignEye& e : shell.eyes) {
    nlohmann::json eye = {{"id", e.id},
                          {"polar_deg", e.polar_deg},
                          {"azimuth_deg", e.azimuth_deg}};
    if (e.has_subimage_centre) {
      eye["subimage_centre_px"] = {e.subimage_centre_px.x(),
                                   e.subimage_centre_px.y()};
    }
    eyes.push_back(eye);
  }
  json["eyes"] = eyes;
  return json;
}

namespace {

constexpr int kMaxRings = 20;
constexpr int kMaxExplicitEyes = 3 * kMaxRings * (kMaxRings + 1) + 1;

std::vector<DesignEye> DesignEyesFromJson(const JsonNode& list) {
  const size_t n = list.Size();
  if (n < 2 || n > static_cast<size_t>(kMaxExplicitEyes)) {
    list.Fail("expected 2 to " + std::to_string(kMaxExplicitEyes) +
              " eyes, got " + std::to_string(n));
  }
  std::vector<DesignEye> eyes;
  for (size_t i = 0; i < n; ++i) {
    const JsonNode e = list[i];
    DesignEye eye;
    eye.id = e.IntIn("id", 1, static_cast<int>(n));
    eye.polar_deg = e.NumberIn("polar_deg", 0.0, 90.0);
    eye.azimuth_deg = e.NumberIn("azimuth_deg", -360.0, 360.0);
    if (e.Has("subimage_centre_px")) {
      const std::vector<double> centre = e["subimage_centre_px"].Numbers(2);
      eye.has_subimage_centre = true;
      eye.subimage_centre_px = {centre[0], centre[1]};
    }
    eyes.push_back(eye);
  }
  return eyes;
}

}  // namespace

ShellConfig ShellConfigFromJson(const JsonNode& node) {
  ShellConfig shell;
  shell.radius_mm = node.Number(
      "radius_mm", NumberRange::AboveAtMost(0.0, kMaxShellRadiusMm));
  shell.pitch_deg = node.NumberIn("pitch_deg", 0.1, 30.0);
  shell.half_fov_deg = node.NumberIn("half_fov_deg", 0.1, 60.0);
  if (node.Has("eyes")) {
    if (node.Has("rings")) {
      node["rings"].Fail(
          "expected either rings (a regular hexagonal shell) or an eye "
          "list, not both");
    }
    shell.eyes = DesignEyesFromJson(node["eyes"]);
    shell.rings = 0;  // set from the neighbour graph by ShellLayout
  } else {
    shell.rings = node.IntIn("rings", 1, kMaxRings);
  }
  node.CheckNoUnknownKeys();
  return shell;
}

nlohmann::json SensorConfigToJson(const SensorConfig& sensor) {
  return {{"width_px", sensor.width_px},
          {"height_px", sensor.height_px},
          {"pixel_size_um", sensor.pixel_size_um},
          {"subimage_radius_px", sensor.subimage_radius_px},
          {"pixels_per_pitch", sensor.pixels_per_pitch}};
}

SensorConfig SensorConfigFromJson(const JsonNode& node) {
  SensorConfig sensor;
  sensor.width_px = node.IntIn("width_px", 16, kMaxSensorSidePx);
  sensor.height_px = node.IntIn("height_px", 16, kMaxSensorSidePx);
  sensor.pixel_size_um =
      node.Number("pixel_size_um", NumberRange::AboveAtMost(0.0, 1000.0));
  const double side = std::max(sensor.width_px, sensor.height_px);
  sensor.subimage_radius_px = node.Number(
      "subimage_radius_px", NumberRange::AboveAtMost(1.0, 0.5 * side));
  sensor.pixels_per_pitch =
      node.Number("pixels_per_pitch", NumberRange::AboveAtMost(1.0, side));
  node.CheckNoUnknownKeys();
  return sensor;
}

nlohmann::json IntrinsicsToJson(const EyeIntrinsics& intrinsics) {
  const LensModelId model = intrinsics.model();
  nlohmann::json json = {{"lens_model", model.name()}};
  for (int i = 0; i < model.parameter_count(); ++i) {
    json[model.parameter_name(i)] = intrinsics.parameters()[i];
  }
  return json;
}

EyeIntrinsics IntrinsicsFromJson(const JsonNode& node) {
  LensModelId model;  // opencv5 when the key is absent
  const bool legacy_unmodelled =
      !node.Has("lens_model") && node.Has("unmodelled");
  if (legacy_unmodelled) {
    model = LensModelId::Of<OpenCv12Lens>();
  } else if (node.Has("lens_model")) {
    const std::string name = node.String("lens_model");
    const std::optional<LensModelId> found = LensModelId::FromName(name);
    if (!found) {
      node["lens_model"].Fail("expected one of " + LensModelId::NameList() +
                              ", got \"" + name + "\"");
    }
    model = *found;
  }
  // Focal lengths positive; the principal point and the distortion
  // bounded so that no projection overflows.
  const NumberRange focal = NumberRange::AboveAtMost(0.0, kMaxFocalPx);
  const NumberRange principal = NumberRange::In(-kMaxFocalPx, kMaxFocalPx);
  const NumberRange distortion =
      NumberRange::In(-kMaxDistortion, kMaxDistortion);
  EyeIntrinsics::Parameters p(model.parameter_count(), 0.0);
  const int top_level = legacy_unmodelled ? OpenCv5Lens::kParameterCount
                                          : model.parameter_count();
  for (int i = 0; i < top_level; ++i) {
    p[i] = node.Number(model.parameter_name(i), i < kCx    ? focal
                                                : i <= kCy ? principal
                                                           : distortion);
  }
  if (legacy_unmodelled) {
    const JsonNode unmodelled = node["unmodelled"];
    for (int i = top_level; i < model.parameter_count(); ++i) {
      p[i] =
          unmodelled.Number(kLegacyUnmodelledNames[i - top_level], distortion);
    }
  }
  node.CheckNoUnknownKeys();
  const EyeIntrinsics intrinsics(model, p);
  return intrinsics;
}

nlohmann::json CameraUnitToJson(const CameraUnit& unit) {
  nlohmann::json eyes = nlohmann::json::array();
  for (const Eye& eye : unit.eyes()) {
    eyes.push_back({{"id", eye.id},
                    {"ring", eye.ring},
                    {"intrinsics", IntrinsicsToJson(eye.intrinsics)},
                    {"eye_from_rig", PoseToJson(eye.eye_from_rig)},
                    {"sub_image", SubImageToJson(eye.sub_image)}});
  }
  return {{"format", "omma.camera_unit"},
          {"version", 1},
          {"shell", ShellConfigToJson(unit.shell())},
          {"sensor", SensorConfigToJson(unit.sensor())},
          {"eyes", eyes}};
}

CameraUnit CameraUnitFromJson(const JsonNode& node) {
  node.CheckFormat("omma.camera_unit", 1);
  CameraUnit unit;
  unit.shell_ = ShellConfigFromJson(node["shell"]);
  unit.sensor_ = SensorConfigFromJson(node["sensor"]);
  try {
    unit.layout_ =
        std::make_shared<const ShellLayout>(unit.shell_, unit.sensor_);
  } catch (const std::invalid_argument& e) {
    node.FailBelow(e.what());
  }
  unit.shell_ = unit.layout_->shell();  // rings of an explicit eye list
  const ShellLayout& layout = *unit.layout_;
  const JsonNode eyes = node["eyes"];
  if (static_cast<int>(eyes.Size()) != layout.EyeCount()) {
    eyes.Fail("expected " + std::to_string(layout.EyeCount()) +
              " eyes (the shell's), got " + std::to_string(eyes.Size()));
  }
  for (size_t index = 0; index < eyes.Size(); ++index) {
    const JsonNode e = eyes[index];
    Eye eye;
    eye.id = e["id"].Int();
    if (eye.id != static_cast<int>(index) + 1) {
      e["id"].Fail("expected eye id " + std::to_string(index + 1) +
                   " (eyes listed in order)");
    }
    eye.ring = e["ring"].Int();
    if (eye.ring != layout.Eye(eye.id).ring) {
      e["ring"].Fail("expected ring " +
                     std::to_string(layout.Eye(eye.id).ring) + " for eye " +
                     std::to_string(eye.id));
    }
    eye.intrinsics = IntrinsicsFromJson(e["intrinsics"]);
    eye.eye_from_rig = PoseFromJson(e["eye_from_rig"]);
    eye.sub_image = SubImageFromJson(e["sub_image"], unit.sensor_);
    unit.eyes_.push_back(eye);
  }
  node.CheckNoUnknownKeys();
  return unit;
}

void WriteCameraUnit(const std::string& path, const CameraUnit& unit) {
  WriteJsonFile(path, CameraUnitToJson(unit));
}

CameraUnit ReadCameraUnit(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  return CameraUnitFromJson(JsonNode::Root(json, path));
}

}  // namespace omma
