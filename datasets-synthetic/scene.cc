#include "datasets-synthetic/scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace omma {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Hits nearer than this (mm) to the ray's origin are ignored.
constexpr double kMinRangeMm = 1e-6;
// The band limit of the texture, in pixel footprints (see scene.h).
constexpr double kFadeStartFootprints = 1.5;
constexpr double kFadeEndFootprints = 3.0;
// Incidence cosines below this count as this (the footprint of a grazing
// pixel is long but finite).
constexpr double kMinIncidenceCosine = 0.05;

uint64_t Mix64(uint64_t z) {
  // SplitMix64's finaliser.
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// The lattice value at integer point (x, y, z) of octave `key`, in [-1, 1].
double LatticeValue(int64_t x, int64_t y, int64_t z, uint64_t key) {
  const uint64_t h =
      Mix64(key ^ (static_cast<uint64_t>(x) * 0x9E3779B97F4A7C15ULL) ^
            (static_cast<uint64_t>(y) * 0xC2B2AE3D27D4EB4FULL) ^
            (static_cast<uint64_t>(z) * 0x165667B19E3779F9ULL));
  return static_cast<double>(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

double Quintic(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

// 3D value noise at p (lattice units), in [-1, 1].
double ValueNoise(const Eigen::Vector3d& p, uint64_t key) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()),
               fz = std::floor(p.z());
  const int64_t x = static_cast<int64_t>(fx), y = static_cast<int64_t>(fy),
                z = static_cast<int64_t>(fz);
  const double u = Quintic(p.x() - fx), v = Quintic(p.y() - fy),
               w = Quintic(p.z() - fz);
  double plane[2];
  for (int k = 0; k < 2; ++k) {
    const double c00 = LatticeValue(x, y, z + k, key);
    const double c10 = LatticeValue(x + 1, y, z + k, key);
    const double c01 = LatticeValue(x, y + 1, z + k, key);
    const double c11 = LatticeValue(x + 1, y + 1, z + k, key);
    const double bottom = c00 + u * (c10 - c00);
    const double top = c01 + u * (c11 - c01);
    plane[k] = bottom + v * (top - bottom);
  }
  return plane[0] + w * (plane[1] - plane[0]);
}

void CheckKeys(const JsonNode& node, const std::set<std::string>& allowed) {
  if (!node.Raw().is_object()) node.Fail("expected an object");
  for (auto it = node.Raw().begin(); it != node.Raw().end(); ++it) {
    if (allowed.count(it.key()) == 0) {
      std::string list;
      for (const std::string& key : allowed) {
        list += (list.empty() ? "" : ", ") + key;
      }
      node[it.key()].Fail("unknown key (expected one of " + list + ")");
    }
  }
}

Eigen::Vector3d Vector3(const JsonNode& node) {
  const std::vector<double> v = node.Numbers(3);
  return {v[0], v[1], v[2]};
}

Eigen::Vector3d UnitVector(const JsonNode& node) {
  const Eigen::Vector3d v = Vector3(node);
  if (!(v.norm() > 1e-12) || !v.allFinite()) {
    node.Fail("expected a non-zero direction");
  }
  return v.normalized();
}

SceneTexture TextureFromJson(const JsonNode& node, SceneTexture texture) {
  CheckKeys(node, {"seed", "finest_mm", "coarsest_mm", "mean", "contrast"});
  if (node.Has("seed")) {
    if (!node.Raw()["seed"].is_number_unsigned()) {
      node["seed"].Fail("expected a non-negative integer");
    }
    texture.seed = node.Raw()["seed"].get<uint64_t>();
  }
  if (node.Has("finest_mm")) {
    texture.finest_mm = node.NumberAbove("finest_mm", 0.0);
  }
  if (node.Has("coarsest_mm")) {
    texture.coarsest_mm = node.NumberAbove("coarsest_mm", 0.0);
  }
  if (node.Has("mean")) texture.mean = node.NumberIn("mean", 0.0, 1.0);
  if (node.Has("contrast")) {
    texture.contrast = node.NumberIn("contrast", 0.0, 1.0);
  }
  if (texture.finest_mm > texture.coarsest_mm) {
    node.Fail("expected finest_mm <= coarsest_mm, got " +
              std::to_string(texture.finest_mm) + " > " +
              std::to_string(texture.coarsest_mm));
  }
  return texture;
}

// Object axes for a plane of normal n: x from the hint projected into the
// plane (rig x, or rig y when n is along x), y = z cross x.
Eigen::Matrix3d PlaneAxes(const Eigen::Vector3d& normal,
                          const std::optional<Eigen::Vector3d>& x_hint,
                          const JsonNode& node) {
  Eigen::Vector3d hint = x_hint.value_or(Eigen::Vector3d::UnitX());
  Eigen::Vector3d x = hint - hint.dot(normal) * normal;
  if (x.norm() < 1e-6) {
    if (x_hint) node["x_axis"].Fail("expected a direction not along normal");
    hint = Eigen::Vector3d::UnitY();
    x = hint - hint.dot(normal) * normal;
  }
  x.normalize();
  Eigen::Matrix3d axes;
  axes.col(0) = x;
  axes.col(1) = normal.cross(x);
  axes.col(2) = normal;
  return axes;
}

Eigen::Matrix3d RotationFromDegrees(const Eigen::Vector3d& degrees) {
  const Eigen::Vector3d r = degrees * M_PI / 180.0;
  return (Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

SceneObject ObjectFromJson(const JsonNode& node, size_t index,
                           const SceneTexture& defaults) {
  const std::string type = node.String("type");
  SceneObject o;
  SceneTexture texture = defaults;
  texture.seed = defaults.seed + index;
  const std::set<std::string> common = {"type", "name", "texture"};
  auto allowed = [&](std::set<std::string> keys) {
    keys.insert(common.begin(), common.end());
    return keys;
  };
  if (type == "plane") {
    CheckKeys(node, allowed({"centre_mm", "normal", "x_axis", "size_mm"}));
    o.type = SceneObjectType::kPlane;
    o.centre_mm = Vector3(node["centre_mm"]);
    std::optional<Eigen::Vector3d> hint;
    if (node.Has("x_axis")) hint = UnitVector(node["x_axis"]);
    o.rig_from_object = PlaneAxes(UnitVector(node["normal"]), hint, node);
    o.half_size_mm = Eigen::Vector3d(kInfinity, kInfinity, 0.0);
    if (node.Has("size_mm")) {
      const std::vector<double> size = node["size_mm"].Numbers(2);
      if (!(size[0] > 0.0) || !(size[1] > 0.0)) {
        node["size_mm"].Fail("expected two sizes > 0");
      }
      o.half_size_mm = Eigen::Vector3d(0.5 * size[0], 0.5 * size[1], 0.0);
    }
  } else if (type == "ground") {
    CheckKeys(node, allowed({"height_mm"}));
    o.type = SceneObjectType::kPlane;
    o.centre_mm = Eigen::Vector3d(0.0, node.Number("height_mm"), 0.0);
    o.rig_from_object =
        PlaneAxes(-Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX(), node);
    o.half_size_mm = Eigen::Vector3d(kInfinity, kInfinity, 0.0);
  } else if (type == "box") {
    CheckKeys(node, allowed({"centre_mm", "size_mm", "rotation_deg"}));
    o.type = SceneObjectType::kBox;
    o.centre_mm = Vector3(node["centre_mm"]);
    const Eigen::Vector3d size = Vector3(node["size_mm"]);
    if (!(size.minCoeff() > 0.0)) node["size_mm"].Fail("expected sizes > 0");
    o.half_size_mm = 0.5 * size;
    if (node.Has("rotation_deg")) {
      o.rig_from_object = RotationFromDegrees(Vector3(node["rotation_deg"]));
    }
  } else if (type == "sphere") {
    CheckKeys(node, allowed({"centre_mm", "radius_mm"}));
    o.type = SceneObjectType::kSphere;
    o.centre_mm = Vector3(node["centre_mm"]);
    o.radius_mm = node.NumberAbove("radius_mm", 0.0);
  } else {
    node["type"].Fail("expected plane, ground, box or sphere, got \"" + type +
                      "\"");
  }
  o.name = node.Has("name") ? node.String("name")
                            : type + "#" + std::to_string(index);
  if (node.Has("texture")) texture = TextureFromJson(node["texture"], texture);
  o.texture = texture;
  return o;
}

// True when every point of the object has z <= 0 (rig frame).
bool LiesBehindCamera(const SceneObject& o) {
  switch (o.type) {
    case SceneObjectType::kSphere:
      return o.centre_mm.z() + o.radius_mm <= 0.0;
    case SceneObjectType::kPlane:
      if (std::isinf(o.half_size_mm.x())) {
        // Unbounded: only a plane z = const <= 0 stays behind.
        return std::abs(o.rig_from_object.col(2).z()) > 1.0 - 1e-12 &&
               o.centre_mm.z() <= 0.0;
      }
      [[fallthrough]];
    case SceneObjectType::kBox:
      for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d sign(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1,
                                   corner & 4 ? 1 : -1);
        const Eigen::Vector3d p =
            o.centre_mm + o.rig_from_object * sign.cwiseProduct(o.half_size_mm);
        if (p.z() > 0.0) return false;
      }
      return true;
  }
  return false;
}

// Ray (o, unit d) against one object; the ray parameter of the hit, its
// face and its normal (unnormalised is fine), or nothing.
struct ObjectHit {
  double t = kInfinity;
  int face = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

std::optional<ObjectHit> IntersectObject(const SceneObject& object,
                                         const Eigen::Vector3d& o,
                                         const Eigen::Vector3d& d) {
  const Eigen::Matrix3d& r = object.rig_from_object;
  switch (object.type) {
    case SceneObjectType::kPlane: {
      const Eigen::Vector3d n = r.col(2);
      const double dn = d.dot(n);
      if (std::abs(dn) < 1e-15) return std::nullopt;
      const double t = (object.centre_mm - o).dot(n) / dn;
      if (!(t > kMinRangeMm)) return std::nullopt;
      if (!std::isinf(object.half_size_mm.x())) {
        const Eigen::Vector3d local =
            r.transpose() * (o + t * d - object.centre_mm);
        if (std::abs(local.x()) > object.half_size_mm.x() ||
            std::abs(local.y()) > object.half_size_mm.y()) {
          return std::nullopt;
        }
      }
      return ObjectHit{t, 0, n};
    }
    case SceneObjectType::kSphere: {
      const Eigen::Vector3d oc = o - object.centre_mm;
      const double b = oc.dot(d);
      const double c = oc.squaredNorm() - object.radius_mm * object.radius_mm;
      const double disc = b * b - c;
      if (disc < 0.0) return std::nullopt;
      const double root = std::sqrt(disc);
      double t = -b - root;
      if (!(t > kMinRangeMm)) t = -b + root;  // inside the sphere
      if (!(t > kMinRangeMm)) return std::nullopt;
      return ObjectHit{t, 0, o + t * d - object.centre_mm};
    }
    case SceneObjectType::kBox: {
      const Eigen::Vector3d lo = r.transpose() * (o - object.centre_mm);
      const Eigen::Vector3d ld = r.transpose() * d;
      double t_near = -kInfinity, t_far = kInfinity;
      int axis_near = 0, axis_far = 0;
      for (int k = 0; k < 3; ++k) {
        const double h = object.half_size_mm[k];
        if (std::abs(ld[k]) < 1e-15) {
          if (std::abs(lo[k]) > h) return std::nullopt;
          continue;
        }
        double t0 = (-h - lo[k]) / ld[k];
        double t1 = (h - lo[k]) / ld[k];
        if (t0 > t1) std::swap(t0, t1);
        if (t0 > t_near) {
          t_near = t0;
          axis_near = k;
        }
        if (t1 < t_far) {
          t_far = t1;
          axis_far = k;
        }
      }
      if (t_near > t_far) return std::nullopt;
      double t = t_near;
      int axis = axis_near;
      if (!(t > kMinRangeMm)) {
        t = t_far;  // inside the box: its inner wall
        axis = axis_far;
      }
      if (!(t > kMinRangeMm)) return std::nullopt;
      const double coordinate = lo[axis] + t * ld[axis];
      const int face = 2 * axis + (coordinate > 0.0 ? 0 : 1);
      Eigen::Vector3d local_normal = Eigen::Vector3d::Zero();
      local_normal[axis] = coordinate > 0.0 ? 1.0 : -1.0;
      return ObjectHit{t, face, r * local_normal};
    }
  }
  return std::nullopt;
}

}  // namespace

double SceneTexture::Reflectance(const Eigen::Vector3d& local,
                                 double footprint_mm) const {
  if (!IsTextured()) return mean;
  double sum = 0.0, weights = 0.0;
  int octave = 0;
  for (double s = coarsest_mm; s >= finest_mm * (1.0 - 1e-9);
       s *= 0.5, ++octave) {
    const double ratio = s / std::max(footprint_mm, 1e-12);
    if (ratio <= kFadeStartFootprints) continue;
    const double weight =
        std::min(1.0, (ratio - kFadeStartFootprints) /
                          (kFadeEndFootprints - kFadeStartFootprints));
    weights += weight * weight;
    const uint64_t key = Mix64(seed * 0x9E3779B97F4A7C15ULL + octave);
    // A per-octave lattice offset, so the octaves' lattice points do not
    // coincide.
    const Eigen::Vector3d offset(static_cast<double>(Mix64(key + 1) >> 40),
                                 static_cast<double>(Mix64(key + 2) >> 40),
                                 static_cast<double>(Mix64(key + 3) >> 40));
    sum += weight *
           ValueNoise(local / s + offset / static_cast<double>(1 << 24), key);
  }
  if (!(weights > 0.0)) return mean;
  // Normalised by the octaves the footprint leaves, so a far surface
  // keeps its contrast in the octaves it shows.
  const double noise = sum / std::sqrt(weights);
  return std::clamp(mean * (1.0 + contrast * std::clamp(noise, -1.0, 1.0)), 0.0,
                    1.0);
}

std::optional<SceneHit> Scene::Intersect(
    const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
  const Eigen::Vector3d d = direction.normalized();
  std::optional<SceneHit> best;
  for (size_t i = 0; i < objects.size(); ++i) {
    const std::optional<ObjectHit> hit = IntersectObject(objects[i], origin, d);
    if (!hit || (best && hit->t >= best->range_mm)) continue;
    SceneHit h;
    h.object = static_cast<int>(i);
    h.face = hit->face;
    h.range_mm = hit->t;
    h.point = origin + hit->t * d;
    h.normal = hit->normal.normalized();
    best = h;
  }
  return best;
}

double Scene::Reflectance(const SceneHit& hit, const Eigen::Vector3d& direction,
                          double pixel_angle_rad) const {
  const SceneObject& object = objects[static_cast<size_t>(hit.object)];
  const double cosine = std::max(
      kMinIncidenceCosine, std::abs(direction.normalized().dot(hit.normal)));
  const double footprint = pixel_angle_rad * hit.range_mm / cosine;
  const Eigen::Vector3d local =
      object.rig_from_object.transpose() * (hit.point - object.centre_mm);
  return object.texture.Reflectance(local, footprint);
}

Scene SceneFromJson(const JsonNode& node) {
  node.CheckFormat("omma.scene", 1);
  CheckKeys(node, {"format", "version", "name", "background_reflectance",
                   "texture", "objects"});
  Scene scene;
  scene.name = node.String("name");
  if (node.Has("background_reflectance")) {
    scene.background_reflectance =
        node.NumberIn("background_reflectance", 0.0, 1.0);
  }
  SceneTexture defaults;
  if (node.Has("texture"))
    defaults = TextureFromJson(node["texture"], defaults);
  const JsonNode objects = node["objects"];
  if (!objects.Raw().is_array() || objects.Raw().empty()) {
    objects.Fail("expected a list of at least one object (an empty scene)");
  }
  for (size_t i = 0; i < objects.Size(); ++i) {
    scene.objects.push_back(ObjectFromJson(objects[i], i, defaults));
  }
  bool any_in_front = false;
  for (const SceneObject& o : scene.objects) {
    any_in_front |= !LiesBehindCamera(o);
  }
  if (!any_in_front) {
    objects.Fail(
        "every object lies behind the camera (z <= 0 in the rig frame; the "
        "camera looks along +z)");
  }
  return scene;
}

Scene ReadScene(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  return SceneFromJson(JsonNode::Root(json, path));
}

}  // namespace omma
