// Raw sensor images of a 3D scene (scene.h) through a true camera unit,
// with the true depth of every sub-image pixel: the input of the depth-map
// study (`omma render-scene`, eval/depth_evaluation.h).
//
// Image model, per eye, in its UPRIGHT window pixels (the intrinsics'
// pixels; raw pixel = SubImage::UprightToRaw(upright pixel)):
//  1. Geometry. The ray table of subimage_optics.h (every pixel corner
//     unprojected through the eye's TRUE distorted model), carried into
//     the rig frame (rig_from_eye) from the eye's true optical centre and
//     traced through the scene (Scene::Intersect: the nearest surface).
//  2. Pixel value. The pixel centre's ray (the mean of its four corner
//     rays in normalised coordinates) meets a surface; when the four
//     corner rays meet the same smooth surface (SceneHit::SurfaceId) the
//     pixel takes the texture's reflectance at the centre's hit (the
//     texture is band-limited to the pixel footprint, scene.h, so one
//     sample does not alias); else, at an object's outline, the mean of
//     supersampling^2 rays mapped bilinearly between the corner rays.
//     A ray that meets nothing sees the background (the scene's
//     background_reflectance, no texture). Irradiance = white_e *
//     reflectance (uniform light, matte surfaces: every eye sees a point
//     equally bright).
//  3. Optics and sensor: PSF, vignetting, field stop and the sensor chain,
//     shared with the CALTag renderer (subimage_optics.h, sensor_model.h).
// True depth: the range (mm) from the eye's true optical centre to the
// surface along the pixel centre's ray, for every pixel whose centre lies
// in the disc; 0 where the ray meets nothing (the background) and outside
// the discs.
//
// Deterministic: the geometry has no randomness and the noise comes from
// the seed (SceneNoiseSeed), band by band, whatever the number of threads.
#ifndef OMMA_DATASETS_SYNTHETIC_SCENE_RENDERER_H_
#define OMMA_DATASETS_SYNTHETIC_SCENE_RENDERER_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "datasets-synthetic/scene.h"
#include "datasets-synthetic/subimage_optics.h"
#include "datasets-synthetic/synthetic_config.h"
#include "model/camera_unit.h"

namespace omma {

// The noise seed of a scene image: the kScenes stream of `seed`.
uint64_t SceneNoiseSeed(uint64_t seed);

struct RenderedScene {
  cv::Mat raw;  // sensor size, CV_8UC1 or CV_16UC1, raw pixels
  // The same sensor photographing a uniform white target (white_e through
  // every eye, vignetting and noise included, its own noise seed), as
  // simulate --render's flat_field.png: what a user records once to divide
  // the vignetting out.
  cv::Mat flat;
  cv::Mat depth_mm;  // sensor size, CV_32FC1, raw pixels (see above)
  std::vector<int> eyes_seeing_scene;  // ascending
};

class SceneRenderer {
 public:
  // Builds the ray tables. Throws std::invalid_argument for a bad config.
  SceneRenderer(const CameraUnit& truth, const Scene& scene,
                const RenderConfig& config);

  // The raw image, its flat field (noise from flat_seed) and the true
  // depth. Throws std::invalid_argument naming the scene when no eye sees
  // any of its objects (behind the camera or outside the field).
  RenderedScene Render(uint64_t noise_seed, uint64_t flat_seed) const;

  // One eye without noise, upright window (window_size square): the
  // expected signal electrons (CV_32FC1, zero outside the disc).
  cv::Mat EyeSignal(int eye_id) const;

  const Scene& scene() const { return scene_; }
  const RenderConfig& config() const { return optics_.config(); }

 private:
  struct EyeTrace {
    cv::Mat irradiance;  // CV_32FC1, before the optics
    cv::Mat depth;       // CV_32FC1
    bool sees_scene = false;
  };
  EyeTrace Trace(int eye_id) const;

  SubImageOptics optics_;
  Scene scene_;
};

// "dir/raw.png" -> "dir/raw.depth.tiff", "dir/raw.flat.png" and
// "dir/raw.truth.json".
std::string SceneDepthPath(const std::string& png_path);
std::string SceneFlatPath(const std::string& png_path);
std::string SceneTruthPath(const std::string& png_path);

// What render-scene writes beside the image ("omma.scene_truth" v1,
// docs/formats.md).
struct SceneImageInfo {
  std::string scene_file;
  std::string truth_file;
  uint64_t seed = 0;
};

// Writes raw.png, raw.flat.png, raw.depth.tiff (float32) and
// raw.truth.json, each under a
// temporary name renamed into place. Throws FormatError naming the path.
void WriteRenderedScene(const std::string& png_path,
                        const RenderedScene& rendered,
                        const SceneRenderer& renderer,
                        const SceneImageInfo& info);

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_SCENE_RENDERER_H_
