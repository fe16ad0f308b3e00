// omma design: the design file of a unit (omma.unit_design), from flags or
// an eye list; the paper's unit by default.
#include <gflags/gflags.h>

#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/command.h"
#include "cli/flags.h"
#include "model/file_io.h"
#include "model/unit_design.h"

DEFINE_string(name, "paper-unit", "design: the unit's name.");
DEFINE_int32(rings, 6,
             "design: rings of the regular hexagonal shell (6: 127 eyes); "
             "ignored with --eye_list.");
DEFINE_double(radius_mm, 68.0, "design: shell radius (mm).");
DEFINE_double(pitch_deg, 7.0,
              "design: angle between neighbouring eyes' optical axes (deg).");
DEFINE_double(half_fov_deg, 7.0,
              "design: half field of view of one eye (deg).");
DEFINE_int32(sensor_width_px, 5120, "design: sensor width (px).");
DEFINE_int32(sensor_height_px, 5120, "design: sensor height (px).");
DEFINE_double(pixel_size_um, 4.5, "design: pixel pitch (um).");
DEFINE_double(
    subimage_radius_px, 190.0,
    "design: radius of each eye's sub-image disc on the sensor (px).");
DEFINE_double(pixels_per_pitch, 390.0,
              "design: spacing of neighbouring sub-image centres (px per "
              "pitch of the relay's equidistant mapping).");
DEFINE_double(focal_px, 1550.0, "design: the eyes' nominal focal length (px).");
DEFINE_double(roll_sigma_deg, 0.5,
              "design: manufacturing spread of eye roll about the axis (deg, "
              "1 sigma).");
DEFINE_string(eye_list, "",
              "design: a CSV of the eyes of a shell that is not a regular "
              "hexagonal patch, header id,polar_deg,azimuth_deg and "
              "optionally centre_x_px,centre_y_px (the sub-image centre on "
              "the sensor); ids 1..N, eye N on the rig z axis.");

namespace omma::cli {
namespace {

double ParseNumber(const std::string& file, int line, const std::string& text,
                   const std::string& column) {
  try {
    size_t used = 0;
    const double value = std::stod(text, &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
  }
  throw FormatError(file + ": line " + std::to_string(line) + ": " + column +
                    ": expected a number, got \"" + text + "\"");
}

std::vector<DesignEye> ReadEyeList(const std::string& path) {
  std::istringstream text(ReadFileToString(path));
  std::string line;
  std::getline(text, line);
  const bool with_centres =
      line == "id,polar_deg,azimuth_deg,centre_x_px,centre_y_px";
  if (!with_centres && line != "id,polar_deg,azimuth_deg") {
    throw FormatError(path +
                      ": line 1: expected the header "
                      "id,polar_deg,azimuth_deg[,centre_x_px,centre_y_px]");
  }
  const std::vector<std::string> columns = {"id", "polar_deg", "azimuth_deg",
                                            "centre_x_px", "centre_y_px"};
  const size_t expected = with_centres ? 5 : 3;
  std::vector<DesignEye> eyes;
  for (int number = 2; std::getline(text, line); ++number) {
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (cells.size() != expected) {
      throw FormatError(path + ": line " + std::to_string(number) +
                        ": expected " + std::to_string(expected) +
                        " columns, got " + std::to_string(cells.size()));
    }
    std::vector<double> v;
    for (size_t i = 0; i < cells.size(); ++i) {
      v.push_back(ParseNumber(path, number, cells[i], columns[i]));
    }
    DesignEye eye;
    eye.id = static_cast<int>(v[0]);
    if (eye.id != v[0]) {
      throw FormatError(path + ": line " + std::to_string(number) +
                        ": id: expected an integer");
    }
    eye.polar_deg = v[1];
    eye.azimuth_deg = v[2];
    if (with_centres) {
      eye.has_subimage_centre = true;
      eye.subimage_centre_px = {v[3], v[4]};
    }
    eyes.push_back(eye);
  }
  return eyes;
}

UnitDesign DesignFromFlags() {
  UnitDesign design;
  design.name = FLAGS_name;
  design.shell.rings = FLAGS_rings;
  design.shell.radius_mm = FLAGS_radius_mm;
  design.shell.pitch_deg = FLAGS_pitch_deg;
  design.shell.half_fov_deg = FLAGS_half_fov_deg;
  if (!FLAGS_eye_list.empty()) design.shell.eyes = ReadEyeList(FLAGS_eye_list);
  design.sensor.width_px = FLAGS_sensor_width_px;
  design.sensor.height_px = FLAGS_sensor_height_px;
  design.sensor.pixel_size_um = FLAGS_pixel_size_um;
  design.sensor.subimage_radius_px = FLAGS_subimage_radius_px;
  design.sensor.pixels_per_pitch = FLAGS_pixels_per_pitch;
  design.nominal_focal_px = FLAGS_focal_px;
  design.tolerances.position_sigma_mm = FLAGS_position_sigma_mm;
  design.tolerances.axis_sigma_deg = FLAGS_axis_sigma_deg;
  design.tolerances.roll_sigma_deg = FLAGS_roll_sigma_deg;
  return design;
}

int RunDesign(const std::vector<std::string>&) {
  RequireFlag("out", FLAGS_out);
  // Validated exactly as a design file is read: what is written reads back.
  const nlohmann::json json = UnitDesignToJson(DesignFromFlags());
  const UnitDesign design =
      UnitDesignFromJson(JsonNode::Root(json, "(the design flags)"));
  WriteUnitDesign(FLAGS_out, design);
  const ShellLayout layout = design.Layout();
  std::printf(
      "design %s (\"%s\"): %d eyes in %d rings, %zu adjacent pairs; sensor "
      "%d x %d px, sub-images of %.0f px radius; f = %.0f px; tolerances "
      "%.3g mm, %.3g deg, %.3g deg\n",
      FLAGS_out.c_str(), design.name.c_str(), layout.EyeCount(),
      layout.shell().rings, layout.AdjacentPairs().size(),
      design.sensor.width_px, design.sensor.height_px,
      design.sensor.subimage_radius_px, design.nominal_focal_px,
      design.tolerances.position_sigma_mm, design.tolerances.axis_sigma_deg,
      design.tolerances.roll_sigma_deg);
  return 0;
}

}  // namespace

Command DesignCommand() {
  Command command;
  command.name = "design";
  command.summary = "write the design file of a unit (the paper's by default)";
  command.usage =
      "omma design --out unit.json [--rings 6 | --eye_list eyes.csv]\n"
      "            [--radius_mm 68] [--pitch_deg 7] [--half_fov_deg 7]\n"
      "            [--sensor_width_px 5120] [--sensor_height_px 5120]\n"
      "            [--pixel_size_um 4.5] [--subimage_radius_px 190]\n"
      "            [--pixels_per_pitch 390] [--focal_px 1550]\n"
      "            [--position_sigma_mm 0.2] [--axis_sigma_deg 0.3]\n"
      "            [--roll_sigma_deg 0.5] [--name NAME]\n\n"
      "Writes what a lab knows of a unit before calibrating it (format\n"
      "omma.unit_design, docs/formats.md): the shell (a regular hexagonal\n"
      "patch of rings, or an explicit eye list), the sensor and the\n"
      "sub-image layout, the nominal focal length, the eye numbering and\n"
      "the manufacturing tolerances that weigh the global calibration's\n"
      "shell prior. `omma detect --images` reads it; `omma simulate` writes\n"
      "the design of the unit it simulates into every dataset.\n"
      "Eyes of a regular shell are numbered ring by ring from the inner\n"
      "ring outward, counter-clockwise from +x, the centre eye last (127\n"
      "for 6 rings). An eye list gives each eye's axis (polar angle from\n"
      "the rig z axis, azimuth counter-clockwise from +x) and optionally\n"
      "its sub-image centre; neighbours are eyes less than 1.25 pitch\n"
      "apart. The defaults are the paper's unit.";
  command.flags = {"out",
                   "name",
                   "rings",
                   "eye_list",
                   "radius_mm",
                   "pitch_deg",
                   "half_fov_deg",
                   "sensor_width_px",
                   "sensor_height_px",
                   "pixel_size_um",
                   "subimage_radius_px",
                   "pixels_per_pitch",
                   "focal_px",
                   "position_sigma_mm",
                   "axis_sigma_deg",
                   "roll_sigma_deg"};
  command.run = RunDesign;
  return command;
}

}  // namespace omma::cli
