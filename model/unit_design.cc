#include "model/unit_design.h"

#include <stdexcept>

namespace omma {
namespace {

constexpr char kRegularNumbering[] = "rings-ccw-centre-last";
constexpr char kExplicitNumbering[] = "explicit";

}  // namespace

CameraUnit UnitDesign::NominalUnit() const {
  return CameraUnit::Nominal(shell, sensor, nominal_focal_px);
}

std::string UnitDesign::Numbering() const {
  return shell.IsExplicit() ? kExplicitNumbering : kRegularNumbering;
}

nlohmann::json UnitDesignToJson(const UnitDesign& design) {
  return {{"format", "omma.unit_design"},
          {"version", 1},
          {"name", design.name},
          {"shell", ShellConfigToJson(design.shell)},
          {"sensor", SensorConfigToJson(design.sensor)},
          {"nominal_focal_px", design.nominal_focal_px},
          {"numbering", design.Numbering()},
          {"tolerances",
           {{"position_sigma_mm", design.tolerances.position_sigma_mm},
            {"axis_sigma_deg", design.tolerances.axis_sigma_deg},
            {"roll_sigma_deg", design.tolerances.roll_sigma_deg}}}};
}

UnitDesign UnitDesignFromJson(const JsonNode& node) {
  node.CheckFormat("omma.unit_design", 1);
  UnitDesign design;
  design.name = node.String("name");
  design.shell = ShellConfigFromJson(node["shell"]);
  design.sensor = SensorConfigFromJson(node["sensor"]);
  design.nominal_focal_px =
      node.NumberIn("nominal_focal_px", kMinNominalFocalPx, kMaxNominalFocalPx);
  const std::string numbering = node.String("numbering");
  if (numbering != design.Numbering()) {
    node["numbering"].Fail("expected \"" + design.Numbering() + "\" for " +
                           (design.shell.IsExplicit()
                                ? std::string("an explicit eye list")
                                : std::string("a shell of rings")) +
                           ", got \"" + numbering + "\"");
  }
  const JsonNode tolerances = node["tolerances"];
  design.tolerances.position_sigma_mm =
      tolerances.NumberIn("position_sigma_mm", 0.0, 100.0);
  design.tolerances.axis_sigma_deg =
      tolerances.NumberIn("axis_sigma_deg", 0.0, 45.0);
  design.tolerances.roll_sigma_deg =
      tolerances.NumberIn("roll_sigma_deg", 0.0, 180.0);
  try {
    design.shell = design.Layout().shell();  // rings of an explicit list
  } catch (const std::invalid_argument& e) {
    node["shell"].Fail(std::string("an impossible layout: ") + e.what());
  }
  return design;
}

void WriteUnitDesign(const std::string& path, const UnitDesign& design) {
  WriteJsonFile(path, UnitDesignToJson(design));
}

UnitDesign ReadUnitDesign(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  return UnitDesignFromJson(JsonNode::Root(json, path));
}

}  // namespace omma
