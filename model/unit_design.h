// The design of a camera unit: what a lab knows before calibrating it, from
// the unit's drawing and data sheets. Simulated and real units share it:
// `omma simulate` writes the design of the unit it simulates, `omma design`
// writes one for a new unit, and detection, calibration and inspection read
// the layout, the nominal focal length and the manufacturing tolerances
// from it.
//
// File format "omma.unit_design" v1 (docs/formats.md):
//   shell       rings, radius, pitch and half field of view, or instead of
//               rings an explicit eye list (ShellConfig, DesignEye)
//   sensor      width, height, pixel size, sub-image radius and pixels per
//               pitch of the relay (SensorConfig)
//   nominal_focal_px  the eyes' focal length in pixels
//   numbering   how eye ids are assigned (a fixed name per kind of shell)
//   tolerances  manufacturing spread of each eye's pose about its nominal
//               place on the shell (1 sigma); it sets the shell prior
#ifndef OMMA_MODEL_UNIT_DESIGN_H_
#define OMMA_MODEL_UNIT_DESIGN_H_

#include <nlohmann/json.hpp>
#include <string>

#include "model/camera_unit.h"
#include "model/file_io.h"
#include "model/shell_layout.h"

namespace omma {

// The admissible nominal focal lengths (px) of a design.
inline constexpr double kMinNominalFocalPx = 1.0;
inline constexpr double kMaxNominalFocalPx = 1e6;

// 1-sigma manufacturing spread of an eye's pose about its nominal place.
struct ShellTolerances {
  double position_sigma_mm = 0.2;  // per axis
  double axis_sigma_deg = 0.3;     // per tilt axis
  double roll_sigma_deg = 0.5;     // about the optical axis
};

// Default-constructed: the paper's unit, 6 rings (127 eyes) on a 68 mm shell
// at 7 degrees pitch, a 5120 x 5120 sensor of 4.5 um pixels, sub-images of
// 190 px radius at 390 px per pitch, f = 1550 px, and the spread 0.2 mm /
// 0.3 deg / 0.5 deg.
struct UnitDesign {
  std::string name = "paper-unit";
  ShellConfig shell;
  SensorConfig sensor;
  double nominal_focal_px = 1550.0;
  ShellTolerances tolerances;

  // The layout (throws std::invalid_argument for an impossible one).
  ShellLayout Layout() const { return ShellLayout(shell, sensor); }
  // Every eye at its nominal pose, pinhole of the nominal focal length.
  CameraUnit NominalUnit() const;
  // "rings-ccw-centre-last" for the regular shell, "explicit" for a list.
  std::string Numbering() const;
};

nlohmann::json UnitDesignToJson(const UnitDesign& design);
// Validates every key (and that the layout is possible).
UnitDesign UnitDesignFromJson(const JsonNode& node);
void WriteUnitDesign(const std::string& path, const UnitDesign& design);
UnitDesign ReadUnitDesign(const std::string& path);

}  // namespace omma

#endif  // OMMA_MODEL_UNIT_DESIGN_H_
