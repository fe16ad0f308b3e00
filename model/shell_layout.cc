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

namespace {

// An eye on the shell from its lattice position: polar angle = |lattice_xy|
// pitch, azimuth = the lattice azimuth (azimuthal equidistant mapping).
NominalEye EyeAt(int id, const Eigen::Vector2d& lattice_xy,
                 const ShellConfig& shell) {
  NominalEye eye;
  eye.id = id;
  eye.lattice_xy = lattice_xy;
  const double polar = lattice_xy.norm() * DegToRad(shell.pitch_deg);
  const double azimuth = std::atan2(lattice_xy.y(), lattice_xy.x());
  eye.axis =
      Eigen::Vector3d(std::sin(polar) * std::cos(azimuth),
                      std::sin(polar) * std::sin(azimuth), std::cos(polar));
  eye.position_mm = shell.radius_mm * eye.axis;
  const Eigen::Quaterniond rig_from_eye =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), eye.axis);
  eye.eye_from_rig = Pose(rig_from_eye, eye.position_mm).Inverse();
  return eye;
}

// The axial lattice coordinates nearest to a plane point.
Eigen::Vector2i NearestAxial(const Eigen::Vector2d& xy) {
  const double j = xy.y() * 2.0 / std::sqrt(3.0);
  const double i = xy.x() - 0.5 * j;
  return {static_cast<int>(std::lround(i)), static_cast<int>(std::lround(j))};
}

std::vector<NominalEye> RegularEyes(const ShellConfig& shell) {
  if (shell.rings < 1) {
    throw std::invalid_argument("shell.rings: expected at least 1 ring, got " +
                                std::to_string(shell.rings));
  }
  std::vector<NominalEye> eyes;
  const auto add = [&](const Eigen::Vector2i& axial, int ring) {
    NominalEye eye =
        EyeAt(static_cast<int>(eyes.size()) + 1, LatticeToPlane(axial), shell);
    eye.lattice = axial;
    eye.ring = ring;
    eyes.push_back(eye);
  };
  for (int k = 1; k <= shell.rings; ++k) {
    for (const Eigen::Vector2i& p : RingPoints(k)) add(p, k);
  }
  add(Eigen::Vector2i::Zero(), 0);
  return eyes;
}

std::string EyeName(int id) { return "shell.eyes: eye " + std::to_string(id); }

std::vector<NominalEye> ExplicitEyes(const ShellConfig& shell) {
  const int n = static_cast<int>(shell.eyes.size());
  std::vector<const DesignEye*> by_id(n, nullptr);
  for (const DesignEye& e : shell.eyes) {
    if (e.id < 1 || e.id > n) {
      throw std::invalid_argument("shell.eyes: eye id " + std::to_string(e.id) +
                                  " is outside 1.." + std::to_string(n));
    }
    if (by_id[e.id - 1] != nullptr) {
      throw std::invalid_argument(EyeName(e.id) + " is listed twice");
    }
    by_id[e.id - 1] = &e;
  }
  if (by_id[n - 1]->polar_deg != 0.0) {
    throw std::invalid_argument(
        EyeName(n) +
        ": the last eye is the reference eye of the rig frame "
        "and must have polar_deg 0");
  }
  std::vector<NominalEye> eyes;
  const double pitch = DegToRad(shell.pitch_deg);
  for (const DesignEye* e : by_id) {
    const double radius = DegToRad(e->polar_deg) / pitch;
    const double azimuth = DegToRad(e->azimuth_deg);
    NominalEye eye = EyeAt(
        e->id, radius * Eigen::Vector2d(std::cos(azimuth), std::sin(azimuth)),
        shell);
    eye.lattice = NearestAxial(eye.lattice_xy);
    eyes.push_back(eye);
  }
  return eyes;
}

// Neighbours of an explicit layout: axes less than 1.25 pitch apart,
// counter-clockwise from the +x lattice direction as on the regular patch.
void ExplicitNeighbours(const ShellConfig& shell,
                        std::vector<NominalEye>* eyes) {
  constexpr double kNeighbourPitches = 1.25;
  const double limit = kNeighbourPitches * DegToRad(shell.pitch_deg);
  for (NominalEye& eye : *eyes) {
    std::vector<std::pair<double, int>> around;
    for (const NominalEye& other : *eyes) {
      if (other.id == eye.id) continue;
      const double angle =
          std::acos(std::clamp(eye.axis.dot(other.axis), -1.0, 1.0));
      if (angle >= limit) continue;
      const Eigen::Vector2d d = other.lattice_xy - eye.lattice_xy;
      double azimuth = std::atan2(d.y(), d.x());
      if (azimuth < -1e-9) azimuth += 2.0 * M_PI;
      around.emplace_back(azimuth, other.id);
    }
    std::sort(around.begin(), around.end());
    for (const auto& [azimuth, id] : around) eye.neighbours.push_back(id);
  }
}

// Rings of an explicit layout: hop counts from the reference eye N.
void ExplicitRings(std::vector<NominalEye>* eyes, int* max_ring) {
  const int n = static_cast<int>(eyes->size());
  std::vector<int> ring(n, -1);
  std::vector<int> queue = {n};
  ring[n - 1] = 0;
  for (size_t head = 0; head < queue.size(); ++head) {
    for (int next : (*eyes)[queue[head] - 1].neighbours) {
      if (ring[next - 1] >= 0) continue;
      ring[next - 1] = ring[queue[head] - 1] + 1;
      queue.push_back(next);
    }
  }
  *max_ring = 0;
  for (NominalEye& eye : *eyes) {
    if (ring[eye.id - 1] < 0) {
      throw std::invalid_argument(
          EyeName(eye.id) +
          " has no chain of neighbours (axes within 1.25 pitch) to the "
          "reference eye " +
          std::to_string(n));
    }
    eye.ring = ring[eye.id - 1];
    *max_ring = std::max(*max_ring, eye.ring);
  }
}

}  // namespace

ShellLayout::ShellLayout(const ShellConfig& shell, const SensorConfig& sensor)
    : shell_(shell), sensor_(sensor) {
  eyes_ = shell.IsExplicit() ? ExplicitEyes(shell) : RegularEyes(shell);
  if (sensor.pixels_per_pitch < 2.0 * sensor.subimage_radius_px) {
    throw std::invalid_argument(
        "sensor: pixels_per_pitch " + std::to_string(sensor.pixels_per_pitch) +
        " is less than the sub-image diameter " +
        std::to_string(2.0 * sensor.subimage_radius_px) +
        " px: neighbouring sub-images would overlap");
  }
  const Eigen::Vector2d sensor_centre(0.5 * (sensor.width_px - 1),
                                      0.5 * (sensor.height_px - 1));
  for (NominalEye& eye : eyes_) {
    Eigen::Vector2d centre =
        sensor_centre + sensor.pixels_per_pitch * eye.lattice_xy;
    if (shell.IsExplicit()) {
      const DesignEye& design =
          *std::find_if(shell.eyes.begin(), shell.eyes.end(),
                        [&](const DesignEye& e) { return e.id == eye.id; });
      if (design.has_subimage_centre) centre = design.subimage_centre_px;
    }
    eye.sub_image = MakeSubImage(centre, sensor.subimage_radius_px);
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
  }
  if (shell.IsExplicit()) {
    ExplicitNeighbours(shell, &eyes_);
    ExplicitRings(&eyes_, &shell_.rings);
    CheckDiscsApart();
  } else {
    std::map<std::pair<int, int>, int> id_of;
    for (const NominalEye& eye : eyes_) {
      id_of[{eye.lattice.x(), eye.lattice.y()}] = eye.id;
    }
    for (NominalEye& eye : eyes_) {
      for (const Eigen::Vector2i& d : kDirections) {
        const Eigen::Vector2i q = eye.lattice + d;
        const auto it = id_of.find({q.x(), q.y()});
        if (it != id_of.end()) eye.neighbours.push_back(it->second);
      }
    }
  }
  for (const NominalEye& eye : eyes_) {
    for (int other : eye.neighbours) {
      if (eye.id < other) pairs_.emplace_back(eye.id, other);
    }
  }
  std::sort(pairs_.begin(), pairs_.end());
}

// Explicit sub-image centres may be anywhere: no two discs may overlap.
void ShellLayout::CheckDiscsApart() const {
  for (size_t a = 0; a < eyes_.size(); ++a) {
    for (size_t b = a + 1; b < eyes_.size(); ++b) {
      const SubImage& p = eyes_[a].sub_image;
      const SubImage& q = eyes_[b].sub_image;
      if ((p.centre_px - q.centre_px).norm() < p.radius_px + q.radius_px) {
        throw std::invalid_argument("shell.eyes: the sub-image discs of eyes " +
                                    std::to_string(eyes_[a].id) + " and " +
                                    std::to_string(eyes_[b].id) + " overlap");
      }
    }
  }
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
