// The nominal geometry of a compound-eye camera unit with K rings: eye
// numbering, directions and positions on the spherical shell, neighbours,
// adjacent pairs, measurement units and the sub-image layout on the sensor.
//
// Layout (docs/formats.md, Conventions; docs/simulator.md): a plane hexagonal
// lattice with unit pitch is mapped to the sphere by azimuthal equidistant
// projection, polar angle = lattice radius * pitch angle, azimuth = lattice
// azimuth. Rig frame = shell frame: origin at the sphere centre, z along the
// centre eye's axis, x towards the ring start; azimuth counts counter-clockwise
// from +x to +y. Eyes 1 .. N-1 run counter-clockwise ring by ring from the
// inner ring out, each ring starting on the +x axis; the centre eye is N =
// 3K(K+1) + 1.
//
// Sensor: sub-image centres follow an equidistant relay mapping,
// centre = sensor centre + pixels_per_pitch * lattice (x, y), with sensor
// u along rig x and v along rig y. Each sub-image is inverted: the eye's
// upright pixel (x, y) sits at raw pixel
//   (window_x + S - 1 - x, window_y + S - 1 - y),
// a point reflection x' = 2 x0 - x about the window centre x0.
#ifndef OMMA_MODEL_SHELL_LAYOUT_H_
#define OMMA_MODEL_SHELL_LAYOUT_H_

#include <Eigen/Core>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "model/pose.h"

namespace omma {

// One eye of a unit whose eyes are listed explicitly (a shell that is not
// a regular hexagonal patch): its nominal optical axis as polar angle from
// the rig z axis and azimuth counter-clockwise from +x, and optionally its
// sub-image centre on the sensor (otherwise the equidistant relay mapping
// places it, as for the regular shell).
struct DesignEye {
  int id = 0;
  double polar_deg = 0.0;
  double azimuth_deg = 0.0;
  bool has_subimage_centre = false;
  Eigen::Vector2d subimage_centre_px = Eigen::Vector2d::Zero();
};

struct ShellConfig {
  // Rings of the regular hexagonal patch; for an explicit eye list, the
  // largest ring (the hop count from the reference eye, see ShellLayout).
  int rings = 6;
  double radius_mm = 68.0;
  double pitch_deg = 7.0;     // angle between neighbouring optical axes
  double half_fov_deg = 7.0;  // alpha, half the field of one eye
  // Empty for the regular patch; otherwise every eye, ids 1..N, eye N on
  // the rig z axis (the reference eye of the rig frame).
  std::vector<DesignEye> eyes;
  bool IsExplicit() const { return !eyes.empty(); }
  int EyeCount() const {
    return IsExplicit() ? static_cast<int>(eyes.size())
                        : 3 * rings * (rings + 1) + 1;
  }
};

struct SensorConfig {
  int width_px = 5120;
  int height_px = 5120;
  double pixel_size_um = 4.5;
  double subimage_radius_px = 190.0;
  double pixels_per_pitch = 390.0;  // relay: sub-image spacing per pitch
};

// One eye's sub-image on the raw sensor image.
struct SubImage {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  // raw sensor pixels
  double radius_px = 0.0;
  int window_x = 0;     // raw column of the window's first pixel
  int window_y = 0;     // raw row of the window's first pixel
  int window_size = 0;  // S: the square window is S x S pixels

  Eigen::Vector2d RawToUpright(const Eigen::Vector2d& raw) const;
  Eigen::Vector2d UprightToRaw(const Eigen::Vector2d& upright) const;
  // The disc centre in upright window pixels.
  Eigen::Vector2d UprightCentre() const { return RawToUpright(centre_px); }
  bool ContainsUpright(const Eigen::Vector2d& upright) const;
};

struct NominalEye {
  int id = 0;
  int ring = 0;                 // 0 for the centre eye
  Eigen::Vector2i lattice;      // axial coordinates (i, j), nearest ones
                                // for an explicit eye list
  Eigen::Vector2d lattice_xy;   // i * (1, 0) + j * (1/2, sqrt(3)/2)
  Eigen::Vector3d axis;         // unit optical axis in the rig frame
  Eigen::Vector3d position_mm;  // optical centre: radius * axis
  // Eye frame: z along the axis, x and y the rig's x and y carried by the
  // minimal rotation from the rig z to the axis (OpenCV camera axes).
  Pose eye_from_rig;
  SubImage sub_image;
  // Up to six neighbours, counter-clockwise from the +x lattice direction.
  std::vector<int> neighbours;
};

// The paper's measurement unit: n2 holds the sampled pixel, n3 is the
// neighbour its pixel is nearest to, and n1, n4 are the eyes adjacent to
// both. On the patch's edge only one such eye may exist.
struct MeasurementUnit {
  int n2 = 0;
  int n3 = 0;
  std::vector<int> common;  // n1 and n4 (or fewer at the border), ascending
  bool IsComplete() const { return common.size() == 2; }
};

class ShellLayout {
 public:
  // Throws std::invalid_argument on an impossible layout (rings < 1, a
  // sub-image window that leaves the sensor, overlapping sub-image discs).
  // Windows of neighbouring eyes may overlap; their discs may not.
  //
  // An explicit eye list (ShellConfig::eyes) gives each eye's axis; then
  // eyes are neighbours when their axes are less than 1.25 pitch apart
  // (1 pitch on a hexagonal patch, the next eyes sqrt(3) pitch), each
  // eye's ring is its hop count from the reference eye N over that
  // neighbour graph, and lattice_xy = (polar / pitch)(cos, sin)(azimuth).
  // For the axes of a regular patch this gives the regular layout.
  // shell.rings is then set to the largest ring.
  ShellLayout(const ShellConfig& shell, const SensorConfig& sensor);

  const ShellConfig& shell() const { return shell_; }
  const SensorConfig& sensor() const { return sensor_; }
  int EyeCount() const { return static_cast<int>(eyes_.size()); }
  int CentreEyeId() const { return EyeCount(); }
  const NominalEye& Eye(int id) const;
  const std::vector<NominalEye>& Eyes() const { return eyes_; }

  // All nearest-neighbour pairs (first < second), 9K^2 + 3K of them.
  const std::vector<std::pair<int, int>>& AdjacentPairs() const {
    return pairs_;
  }
  bool AreAdjacent(int a, int b) const;
  std::vector<int> CommonNeighbours(int a, int b) const;
  MeasurementUnit UnitFor(int n2, int n3) const;
  // Every triangle of mutually adjacent eyes, as ascending (a, b, c);
  // 6K^2 of them.
  std::vector<std::array<int, 3>> Triangles() const;
  // Every rhombus of four eyes, one per interior edge (n2 < n3).
  std::vector<MeasurementUnit> CompleteMeasurementUnits() const;
  // Every pair of eyes (first < second) that can meet in one measurement
  // unit: the adjacent pairs and the long diagonals of the rhombi (axes
  // 12.13 degrees apart), ascending.
  std::vector<std::pair<int, int>> UnitPairs() const;

 private:
  void CheckDiscsApart() const;

  ShellConfig shell_;
  SensorConfig sensor_;
  std::vector<NominalEye> eyes_;  // eyes_[id - 1]
  std::vector<std::pair<int, int>> pairs_;
};

// Paper eq. 1: the object distance (mm) at which two eyes whose axes are
// beta apart start to share field, for half field alpha and shell radius R:
//   d  = R cos(b/2) + R sin(b/2) cos(a - b/2) / sin(a - b/2)
//   dc = d sin(b/2) / tan(a).
double CriticalDistanceMm(double radius_mm, double alpha_rad, double beta_rad);

double DegToRad(double degrees);
double RadToDeg(double radians);

}  // namespace omma

#endif  // OMMA_MODEL_SHELL_LAYOUT_H_
