// The paper's laser-spot experiment, synthesised: laser spots on dark paper
// at known 3D points, rendered into one raw sensor image of a (true) camera
// unit, with the truth of where every eye sees each spot.
//
// Image model, per eye and per spot (all in the eye's UPRIGHT pixels):
//   the spot's image is a Gaussian PSF of sigma s centred on the true
//   projection c = project(eye_from_rig * point) (distortion included),
//   holding N = peak_signal_e * 2 pi s^2 electrons in all, so that its
//   density at c is peak_signal_e per pixel. Pixel (x, y) (its centre at
//   (x, y), OpenCV convention) receives the exact pixel integral
//     N * Dx * Dy,  Dx = (erf((x + 1/2 - cx) / (s sqrt 2))
//                         - erf((x - 1/2 - cx) / (s sqrt 2))) / 2
//   (likewise Dy), evaluated within 6 s of c. Only pixels whose centre lies
//   inside the eye's sub-image disc receive light (the field stop), and the
//   light reaches the raw image through the inversion,
//     raw pixel = SubImage::UprightToRaw(upright pixel).
//   By default only eyes whose disc holds the spot's centre receive its
//   light, so every lit eye is a view of the truth. With tails_from_outside
//   an eye the spot narrowly misses (centre outside its disc by less than
//   6 s) also receives the tail that crosses its disc edge, as a sharp field
//   stop would pass it; such an eye is still not a view.
//
// Sensor: the shared chain of sensor_model.h, with signal = spot light on
// the lit pixels (photon and read noise, full-well and bit-depth clipping;
// background light everywhere), random numbers from the kSpots stream of
// the seed (StreamSeed).
#ifndef OMMA_DATASETS_SYNTHETIC_SPOT_RENDERER_H_
#define OMMA_DATASETS_SYNTHETIC_SPOT_RENDERER_H_

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "datasets-synthetic/sensor_model.h"
#include "model/camera_unit.h"
#include "model/file_io.h"

namespace omma {

struct SpotRenderConfig {
  // Gaussian PSF sigma of the spot image, upright pixels.
  double spot_sigma_px = 1.5;
  // Expected electrons per pixel at the spot centre, over the background
  // (the PSF density at its centre; the pixel there receives about 96 % of
  // it for the default sigma). Above sensor.full_well_e the spot saturates.
  double peak_signal_e = 20000.0;
  // Also light the disc edge of eyes a spot narrowly misses (see above).
  bool tails_from_outside = false;
  // Background (dark paper and stray light, 40 e- per pixel everywhere),
  // read noise 5 e-, full well 30000 e-, 16 bits (gain 30000 / 65535 =
  // 0.458 e- per DN), photon noise on.
  SensorChainConfig sensor;

  // Throws std::invalid_argument naming the first bad field.
  void Check() const;
};

nlohmann::json SpotRenderConfigToJson(const SpotRenderConfig& config);
SpotRenderConfig SpotRenderConfigFromJson(const JsonNode& node);

// Where one eye sees one spot: the true projection of its centre (inside
// the eye's sub-image disc), in the eye's upright pixels and in raw sensor
// pixels (raw_px = sub_image.UprightToRaw(upright_px)).
struct SpotTruth {
  int point = 0;  // index into points_in_rig
  int eye = 0;
  Eigen::Vector2d upright_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d raw_px = Eigen::Vector2d::Zero();
};

struct RenderedSpot {
  // CV_16UC1 (or CV_8UC1 for bit_depth 8), sensor size, raw (inverted)
  // pixels.
  cv::Mat raw;
  // Ordered by point, then eye id.
  std::vector<SpotTruth> views;
  std::vector<Eigen::Vector3d> points_in_rig;
  SpotRenderConfig config;
  uint64_t seed = 0;
};

// Renders every point of `points_in_rig` (mm, rig frame) as seen by the
// true unit `truth`. Points may share a sub-image (their light adds up);
// an empty list gives a background-only image. Deterministic for a seed.
// Throws std::invalid_argument for a bad config.
RenderedSpot RenderSpots(const CameraUnit& truth,
                         const std::vector<Eigen::Vector3d>& points_in_rig,
                         const SpotRenderConfig& config, uint64_t seed);

// "dir/spot.png" -> "dir/spot.truth.json": where WriteSpotImage puts the
// truth beside the image.
std::string SpotTruthPath(const std::string& png_path);

// Writes the image as a PNG and its truth (format "omma.spot_truth" v1,
// docs/formats.md) to SpotTruthPath(png_path), each under a temporary name
// renamed into place. Throws FormatError naming the path on failure.
void WriteSpotImage(const std::string& png_path, const RenderedSpot& spot);

// The truth file read back and validated (everything of RenderedSpot but
// the image). Errors name the file and the key.
struct SpotTruthFile {
  std::string image;  // the PNG's file name, as written
  int width_px = 0;
  int height_px = 0;
  uint64_t seed = 0;
  std::vector<Eigen::Vector3d> points_in_rig;
  std::vector<SpotTruth> views;
  SpotRenderConfig config;
};
nlohmann::json SpotTruthToJson(const RenderedSpot& spot,
                               const std::string& image_name);
SpotTruthFile ReadSpotTruth(const std::string& path);
SpotTruthFile SpotTruthFromJson(const JsonNode& root);

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_SPOT_RENDERER_H_
