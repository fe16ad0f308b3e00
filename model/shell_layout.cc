#include "model/shell_layout.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace omma {
namespace {

// The six lattice directions in axial coordinates, counter-clockwise from +x.
const Eigen::Vector2i kDirections[6] = {{1, 0},  {0, 1},  {-1, 1},
                                        {-1, 0}, {0, -1}, {1, -1}};

Eigen::Vector2d LatticeToPlane(const Eigen::Vector2i& axial) {
  return {axial.x() + 0.5 * axial.y(), std::sqrt(3.0) / 2.0 * axial.y()};
}

// Lattice points of ring k, counter-clockwise from the corner k * (1, 0):
// side s runs from corner k e_s towards k e_{s+1} along e_{s+2}.
std::vector<Eigen::Vector2i> RingPoints(int k) {
  std::vector<Eigen::Vector2i> points;
  for (int side = 0; side < 6; ++side) {
    for (int step = 0; step < k; ++step) {
      points.push_back(k * kDirections[side] +
                       step * kDirections[(side + 2) % 6]);
    }
  }
  return points;
}

SubImage MakeSubImage(const Eigen::Vector2d& centre, double radius) {
  SubImage sub;
  sub.centre_px = centre;
  sub.radius_px = radius;
  sub.window_size = 2 * static_cast<int>(std::ceil(radius)) + 4;
  sub.window_x =
      static_cast<int>(std::lround(centre.x() - 0.5 * (sub.window_size - 1)));
  sub.window_y =
      static_cast<int>(std::lround(centre.y() - 0.5 * (sub.window_size - 1)));
  return sub;
}

}  // namespace

double DegToRad(double degrees) { return degrees * M_PI / 180.0; }
double RadToDeg(double radians) { return radians * 180.0 / M_PI; }

Eigen::Vector2d SubImage::RawToUpright(const Eigen::Vector2d& raw) const {
  const double last = window_size - 1;
  return {window_x + last - raw.x(), window_y + last - raw.y()};
}

Eigen::Vector2d SubImage::UprightToRaw(const Eigen::Vector2d& upright) const {
  // The point reflection is its own inverse.
  return RawToUpright(upright);
}

bool SubImage::ContainsUpright(const Eigen::Vector2d& upright) const {
  return (upright - UprightCentre()).squaredNorm() <= radius_px * radius_px;
}

ShellLayout::ShellLayout(const ShellConfig& shell, const SensorConfig& sensor)
    : shell_(shell), sensor_(sensor) {
  if (shell.rings < 1) {
    throw std::invalid_argument("shell.rings: expected at least 1 ring, got " +
                                std::to_string(shell.rings));
  }
  std::vector<Eigen::Vector2i> lattice;
  std::vector<int> rings;
  for (int k = 1; k <= shell.rings; ++k) {
    for (const Eigen::Vector2i& p : RingPoints(k)) {
      lattice.push_back(p);
      rings.push_back(k);
    }
  }
  lattice.push_back(Eigen::Vector2i::Zero());
  rings.push_back(0);

  const double pitch = DegToRad(shell.pitch_deg);
  const Eigen::Vector2d sensor_centre(0.5 * (sensor.width_px - 1),
                                      0.5 * (sensor.height_px - 1));
  std::map<std::pair<int, int>, int> id_of;
  for (size_t index = 0; index < lattice.size(); ++index) {
    NominalEye eye;
    eye.id = static_cast<int>(index) + 1;
    eye.ring = rings[index];
    eye.lattice = lattice[index];
    eye.lattice_xy = LatticeToPlane(eye.lattice);
    const double polar = eye.lattice_xy.norm() * pitch;
    const double azimuth = std::atan2(eye.lattice_xy.y(), eye.lattice_xy.x());
    eye.axis =
        Eigen::Vector3d(std::sin(polar) * std::cos(azimuth),
                        std::sin(polar) * std::sin(azimuth), std::cos(polar));
    eye.position_mm = shell.radius_mm * eye.axis;
    const Eigen::Quaterniond rig_from_eye =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), eye.axis);
    eye.eye_from_rig = Pose(rig_from_eye, eye.position_mm).Inverse();
    eye.sub_image =
        MakeSubImage(sensor_centre + sensor.pixels_per_pitch * eye.lattice_xy,
                     sensor.subimage_radius_px);
    const SubImage& s = eye.sub_image;
    if (s.window_x < 0 || s.window_y < 0 ||
        s.window_x + s.window_size > sensor.width_px ||
        s.window_y + s.window_size > sensor.height_px) {
      throw std::invalid_argument(
          "sensor: the sub-image of eye " + std::to_string(eye.id) +
          " leaves the " + std::to_string(sensor.width_px) + " x " +
          std::to_string(sensor.height_px) +
          " sensor (reduce pixels_per_pitch or subimage_radius_px)");
    }
    id_of[{eye.lattice.x(), eye.lattice.y()}] = eye.id;
    eyes_.push_back(eye);
  }
  if (sensor.pixels_per_pitch < 2.0 * sensor.subimage_radius_px) {
    throw std::invalid_argument(
        "sensor: pixels_per_pitch " + std::to_string(sensor.pixels_per_pitch) +
        " is less than the sub-image diameter " +
        std::to_string(2.0 * sensor.subimage_radius_px) +
        " px: neighbouring sub-images would overlap");
  }
  for (NominalEye& eye : eyes_) {
    for (const Eigen::Vector2i& d : kDirections) {
      const Eigen::Vector2i q = eye.lattice + d;
      const auto it = id_of.find({q.x(), q.y()});
      if (it == id_of.end()) continue;
      eye.neighbours.push_back(it->second);
      if (eye.id < it->second) pairs_.emplace_back(eye.id, it->second);
    }
  }
  std::sort(pairs_.begin(), pairs_.end());
}

const NominalEye& ShellLayout::Eye(int id) const {
  if (id < 1 || id > EyeCount()) {
    throw std::out_of_range("eye " + std::to_string(id) +
                            " does not exist (eyes are 1.." +
                            std::to_string(EyeCount()) + ")");
  }
  return eyes_[id - 1];
}

bool ShellLayout::AreAdjacent(int a, int b) const {
  const std::vector<int>& n = Eye(a).neighbours;
  return std::find(n.begin(), n.end(), b) != n.end();
}

std::vector<int> ShellLayout::CommonNeighbours(int a, int b) const {
  std::vector<int> common;
  for (int c : Eye(a).neighbours) {
    if (AreAdjacent(b, c)) common.push_back(c);
  }
  std::sort(common.begin(), common.end());
  return common;
}

MeasurementUnit ShellLayout::UnitFor(int n2, int n3) const {
  if (!AreAdjacent(n2, n3)) {
    throw std::invalid_argument("eyes " + std::to_string(n2) + " and " +
                                std::to_string(n3) + " are not adjacent");
  }
  return {n2, n3, CommonNeighbours(n2, n3)};
}

std::vector<std::array<int, 3>> ShellLayout::Triangles() const {
  std::vector<std::array<int, 3>> triangles;
  for (const auto& [a, b] : pairs_) {
    for (int c : CommonNeighbours(a, b)) {
      if (c > b) triangles.push_back({a, b, c});
    }
  }
  std::sort(triangles.begin(), triangles.end());
  return triangles;
}

std::vector<MeasurementUnit> ShellLayout::CompleteMeasurementUnits() const {
  std::vector<MeasurementUnit> units;
  for (const auto& [a, b] : pairs_) {
    MeasurementUnit unit = UnitFor(a, b);
    if (unit.IsComplete()) units.push_back(unit);
  }
  return units;
}

std::vector<std::pair<int, int>> ShellLayout::UnitPairs() const {
  std::vector<std::pair<int, int>> unit_pairs = pairs_;
  for (const MeasurementUnit& unit : CompleteMeasurementUnits()) {
    unit_pairs.emplace_back(unit.common[0], unit.common[1]);
  }
  std::sort(unit_pairs.begin(), unit_pairs.end());
  unit_pairs.erase(std::unique(unit_pairs.begin(), unit_pairs.end()),
                   unit_pairs.end());
  return unit_pairs;
}

double CriticalDistanceMm(double radius_mm, double alpha_rad, double beta_rad) {
  const double half_beta = 0.5 * beta_rad;
  const double d =
      radius_mm * std::cos(half_beta) + radius_mm * std::sin(half_beta) *
                                            std::cos(alpha_rad - half_beta) /
                                            std::sin(alpha_rad - half_beta);
  return d * std::sin(half_beta) / std::tan(alpha_rad);
}

}  // namespace omma
