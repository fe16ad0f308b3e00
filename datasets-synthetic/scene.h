// A 3D scene with known geometry, the input of the scene renderer
// (scene_renderer.h, `omma render-scene`) and of the depth study
// (eval/depth_evaluation.h): textured planes (finite or infinite,
// fronto-parallel or slanted), a ground plane, boxes and spheres, in the
// rig frame, and a uniform background where a ray meets nothing (the sky:
// no texture, no depth).
//
// Geometry: millimetres, rig frame (docs/formats.md: z along the centre
// eye's axis, towards the scene; y points down in the upright images, so
// the ground is the plane y = +height). Rays are traced exactly: planes,
// slab-tested boxes and spheres, the nearest hit in front of the origin.
//
// Texture: every surface carries a solid procedural texture, a sum of
// octaves of 3D value noise (a hashed random lattice, quintic
// interpolation) evaluated at the surface point in the object's own frame,
// lattice spacings from coarsest_mm halving down to finest_mm, so that a
// matcher has something to lock onto from 0.5 m to 20 m:
//   N(p) = sum_o w_o n_o(p / s_o) / sqrt(sum_o w_o^2),  n_o in [-1, 1],
//   reflectance = clamp(mean * (1 + contrast * N), 0, 1).
// Band limit: an octave whose lattice spacing s_o is below 3 pixel
// footprints on the surface fades out (w_o = 0 below 1.5 footprints,
// linear to 1 at 3), so a point sample of the texture does not alias and
// every eye sees the same pattern (their footprints differ by the
// baseline over the distance, under 2 %); the normalisation by the octaves
// left keeps the contrast of a far surface. The footprint is the
// renderer's (range / focal length / |cos incidence|).
//
// File format "omma.scene" v1 (docs/formats.md); errors name the file and
// the key.
#ifndef OMMA_DATASETS_SYNTHETIC_SCENE_H_
#define OMMA_DATASETS_SYNTHETIC_SCENE_H_

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "model/file_io.h"

namespace omma {

struct SceneTexture {
  uint64_t seed = 1;
  double finest_mm = 2.0;      // lattice spacing of the finest octave
  double coarsest_mm = 256.0;  // ... of the coarsest
  double mean = 0.5;           // mean reflectance
  double contrast = 0.8;       // relative amplitude; 0: untextured
  bool IsTextured() const { return contrast > 0.0; }
  // The reflectance at `local` (mm, the object's frame) for a pixel
  // footprint of `footprint_mm` on the surface (see the file comment).
  double Reflectance(const Eigen::Vector3d& local, double footprint_mm) const;
};

enum class SceneObjectType { kPlane, kBox, kSphere };

struct SceneObject {
  SceneObjectType type = SceneObjectType::kPlane;
  std::string name;
  Eigen::Vector3d centre_mm = Eigen::Vector3d::Zero();
  // Columns: the object's x, y, z axes in the rig frame. A plane's z is its
  // normal.
  Eigen::Matrix3d rig_from_object = Eigen::Matrix3d::Identity();
  // Plane: half width and height along its x and y (infinite for an
  // unbounded plane); box: half sizes along x, y, z.
  Eigen::Vector3d half_size_mm = Eigen::Vector3d::Zero();
  double radius_mm = 0.0;  // sphere
  SceneTexture texture;
};

// Where a ray meets the scene.
struct SceneHit {
  int object = -1;        // index into Scene::objects
  int face = 0;           // box: 0..5 (+x, -x, +y, -y, +z, -z); else 0
  double range_mm = 0.0;  // distance from the ray's origin
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   // rig frame
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // rig frame, unit
  // One id per smooth surface: object * 8 + face.
  int SurfaceId() const { return object * 8 + face; }
};

struct Scene {
  std::string name;
  double background_reflectance = 0.03;
  std::vector<SceneObject> objects;

  // The nearest hit of the ray origin + t d, t > 0, d = the normalised
  // direction (so range_mm is the distance from the origin).
  std::optional<SceneHit> Intersect(const Eigen::Vector3d& origin,
                                    const Eigen::Vector3d& direction) const;
  // The reflectance seen along a ray that hit the scene, for a pixel of
  // `pixel_angle_rad` (the angle one pixel subtends).
  double Reflectance(const SceneHit& hit, const Eigen::Vector3d& direction,
                     double pixel_angle_rad) const;
  bool IsTextured(const SceneHit& hit) const {
    return objects[static_cast<size_t>(hit.object)].texture.IsTextured();
  }
};

// Validates every key (docs/formats.md); throws FormatError naming the
// file and the key: an empty object list, an unknown type, a zero normal,
// a non-positive size or radius, a texture with finest_mm > coarsest_mm,
// and a scene whose objects all lie behind the camera (z <= 0 in the rig
// frame; the camera looks along +z).
Scene SceneFromJson(const JsonNode& node);
Scene ReadScene(const std::string& path);

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_SCENE_H_
