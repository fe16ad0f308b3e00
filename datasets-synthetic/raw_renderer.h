// Raw sensor images of the CALTag calibration: the printed sheet
// (printed_sheet.h) photographed by every eye of a true camera unit, with
// the truth of where every grid corner lies.
//
// Image model, per eye, in its UPRIGHT window pixels (the intrinsics'
// pixels; raw pixel = SubImage::UprightToRaw(upright pixel)):
//  1. Geometry. Pixel (x, y) covers [x - 1/2, x + 1/2] x [y - 1/2, y + 1/2].
//     The ray of every pixel corner is unprojected once through the eye's
//     TRUE distorted model (EyeIntrinsics::Unproject; the ray table, the
//     one-off cost) and, per exposure, carried into the board frame with
//     board_from_eye = (rig_from_board)^-1 * (eye_from_rig)^-1 and
//     intersected with the board: first the plane z = 0, then twice the
//     plane z = h(x, y) at the previous hit, h the BoardWarp sag (the
//     printed pattern point (x, y) sits at (x, y, h(x, y))). An eye behind
//     the printed face, or a ray that misses the plane, sees the surround.
//  2. Pixel integral. The four corner hits bound the pixel's footprint on
//     the board; when the sheet is one shade over their bounding box
//     (PrintedSheet::UniformShadeIn) the pixel takes it, else the mean of
//     supersampling^2 samples placed on a regular grid in the pixel and
//     mapped bilinearly between the corner hits (the pixel-to-board map is
//     smooth: its curvature across one pixel is far below 1e-3 px).
//     Reflectance: white paper 1, printed black black_reflectance, beyond
//     the sheet surround_reflectance; irradiance = white_e * reflectance.
//  3. Optics: PSF, vignetting and field stop (subimage_optics.h, shared
//     with the scene renderer).
//  4. Sensor: the chain of sensor_model.h on every pixel, signal inside
//     the discs, background_e only in the dark gaps between them
//     (SubImageOptics::Expose).
// The flat field is the same chain with a uniform white target
// (irradiance white_e * V inside every disc).
//
// Deterministic: the geometry has no randomness, and the noise of an image
// comes from its own seed (ExposureNoiseSeed, FlatFieldNoiseSeed), band by
// band, whatever the number of threads.
#ifndef OMMA_DATASETS_SYNTHETIC_RAW_RENDERER_H_
#define OMMA_DATASETS_SYNTHETIC_RAW_RENDERER_H_

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "datasets-synthetic/printed_sheet.h"
#include "datasets-synthetic/subimage_optics.h"
#include "datasets-synthetic/synthetic_config.h"
#include "model/board.h"
#include "model/camera_unit.h"
#include "model/observations.h"
#include "model/pose.h"

namespace omma {

// The noise seed of exposure `exposure`'s image and of the flat field:
// the kRawImages and kFlatField streams of the dataset seed.
uint64_t ExposureNoiseSeed(uint64_t seed, int exposure);
uint64_t FlatFieldNoiseSeed(uint64_t seed);

class RawRenderer {
 public:
  // Builds every eye's ray table (subimage_optics.h; parallel; a pixel
  // corner whose ray cannot be unprojected sees the surround). Throws
  // std::invalid_argument for a bad config.
  RawRenderer(const CameraUnit& truth, const Board& board,
              const BoardWarp& warp, const RenderConfig& config);

  // The raw sensor image (sensor size, CV_8UC1 or CV_16UC1) of the sheet
  // at rig_from_board.
  cv::Mat RenderExposure(const Pose& rig_from_board, uint64_t noise_seed) const;
  cv::Mat RenderFlatField(uint64_t noise_seed) const;

  // Step 1-3 of one eye without noise: the expected signal electrons of
  // every pixel of its upright window (CV_32FC1, window_size square), zero
  // outside the disc.
  cv::Mat EyeSignal(int eye_id, const Pose& rig_from_board) const;

  const PrintedSheet& sheet() const { return sheet_; }
  const RenderConfig& config() const { return optics_.config(); }

 private:
  // An eye in the board frame: board_from_eye's rotation and the eye's
  // centre.
  struct EyeInBoard {
    Eigen::Matrix3d rotation;
    Eigen::Vector3d centre;
  };
  EyeInBoard PlaceEye(int eye_id, const Pose& rig_from_board) const;
  double Reflectance(Shade shade) const;
  // The board (x, y) where the ray of pixel corner (i, j) meets the
  // printed surface; NaN when it misses.
  Eigen::Vector2f CornerHit(const EyeRayTable& rays, int i, int j,
                            const EyeInBoard& eye) const;
  // False when no ray of the window can reach the sheet (the surround).
  bool MaySeeSheet(const EyeRayTable& rays, const EyeInBoard& eye) const;
  // Step 2: the mean reflectance over a pixel from its corner hits.
  double PixelReflectance(const Eigen::Vector2f& c00,
                          const Eigen::Vector2f& c10,
                          const Eigen::Vector2f& c01,
                          const Eigen::Vector2f& c11) const;
  // Steps 1-2: the irradiance of one eye's window before the PSF.
  void Irradiance(const EyeRayTable& rays, const EyeInBoard& eye,
                  cv::Mat* window) const;
  // Steps 1-3.
  cv::Mat Signal(const EyeRayTable& rays, const EyeInBoard& eye) const;

  SubImageOptics optics_;
  PrintedSheet sheet_;
  BoardWarp warp_;
};

// The truth of the rendered images, in the observations format
// (model/observations.h; upright pixels of the true, noise-free
// projection of the warped board's grid corners), sorted.
struct ImageCornerTruth {
  // Every corner in front of the eye, on the printed face's side, whose
  // projection lies inside the eye's disc.
  std::vector<Observation> visible;
  // Those with a decodable marker beside them: at least one of the up to
  // four markers touching the corner has all four corners inside the disc
  // with decodable_margin_px to spare and seen within max_obliquity_rad of
  // the board normal (a CALTag detector finds corners through decoded
  // markers).
  std::vector<Observation> decodable;
};

// Adds the corners of one exposure (index `exposure`).
void AddImageCornerTruth(const CameraUnit& truth, const Board& board,
                         const BoardWarp& warp, const Pose& rig_from_board,
                         int exposure, double decodable_margin_px,
                         double max_obliquity_rad, ImageCornerTruth* out);

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_RAW_RENDERER_H_
