// Laser-spot centroids in the sub-images of one raw sensor image (the
// paper's 3D experiment: a spot on black paper, seen by every eye whose
// field holds it).
//
// Per eye, over the pixels of its sub-image disc only (raw pixel (u, v)
// with (u - u0)^2 + (v - v0)^2 <= r^2 about the disc centre):
//   background B = median, noise s = max(1.4826 MAD, 1/sqrt(12) DN) (the
//   MAD of a Gaussian scaled to its sigma; the floor is the quantisation
//   noise, so a noise-free image still has a finite threshold);
//   spot pixels: value > B + k s, grouped into 8-connected components;
//   components smaller than min_pixels are noise (hot pixels).
// Status: kNoSpot without a component; kMultipleSpots with two or more;
// kSaturated when a pixel of the one component reaches the saturation
// level; otherwise kFound.
//
// Centroid (raw pixels, OpenCV convention: the centre of the first pixel
// is (0, 0)): over the disc pixels i of a square window of half-size h
// (window_radius_px) about the peak pixel, with weights w_i = I_i - B (not
// clipped, so the noise averages out),
//   c = sum_i w_i x_i / S,  S = sum_i w_i;
// the window is then re-centred on the pixel nearest c and c recomputed,
// up to three times, so that it sits within half a pixel of the spot.
// Upright: SubImage::RawToUpright(c) (a point reflection).
//
// Uncertainty (1 sigma per axis, the same in raw and upright pixels): the
// weighted mean's error propagation with independent pixel noise,
//   var(c_x) = sum_i (x_i - c_x)^2 var(I_i) / S^2,
//   var(I_i) = s^2 + max(I_i - B, 0) / g + 1/12  (DN^2),
// i.e. the background noise (read + background photons, as measured),
// the spot's own photon noise for a gain g in e- per DN, and rounding.
// The background's own error (its median over ~1e5 pixels) is neglected.
#ifndef OMMA_MEASURE_SPOT_CENTROID_H_
#define OMMA_MEASURE_SPOT_CENTROID_H_

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "model/camera_unit.h"

namespace omma {

struct SpotDetectionOptions {
  // Threshold: k robust background sigmas above the background median.
  double threshold_sigmas = 5.0;
  // Components smaller than this are noise. At the default k a component
  // of five 8-connected noise pixels has a probability far below 1e-20 per
  // disc.
  int min_pixels = 5;
  // Pixels at or above this DN are saturated; 0 = the largest value of the
  // image type (65535 for CV_16UC1, 255 for CV_8UC1).
  int saturation_dn = 0;
  // Half-size h of the square centroid window (pixels), about 4 sigmas of
  // the default 1.5 px spot.
  int window_radius_px = 6;
  // A spot whose centroid lies within this many spot sizes of the disc
  // edge is flagged at_disc_edge: beyond 3 sigmas the edge cuts off less
  // than 0.13 % of a Gaussian spot's light (a centroid bias below 0.01 px
  // for the default spot).
  double edge_margin_sigmas = 3.0;
  // Conversion gain (e- per DN) for the spot's photon noise in the
  // uncertainty; the simulator's 16-bit default, 30000 e- / 65535 DN. 0
  // leaves the photon noise out.
  double gain_e_per_dn = 30000.0 / 65535.0;
  // Worker threads over eyes; 0 = all hardware threads.
  int threads = 0;

  // Throws std::invalid_argument naming the first bad field.
  void Check() const;
};

enum class SpotStatus { kFound, kNoSpot, kMultipleSpots, kSaturated };

// The spot of one eye's sub-image.
struct SubImageSpot {
  int eye = 0;
  SpotStatus status = SpotStatus::kNoSpot;
  // Centroid and its 1-sigma uncertainty per axis; valid for kFound and
  // kSaturated (a saturated centroid is computed but not to be trusted).
  Eigen::Vector2d raw_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d upright_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d sigma_px = Eigen::Vector2d::Zero();
  // Spot size: the RMS radius per axis of the background-subtracted light
  // in the window, sqrt(sum w_i |x_i - c|^2 / (2 S)); about the PSF sigma
  // (for a pixel-integrated Gaussian, sqrt(sigma^2 + 1/12)).
  double size_px = 0.0;
  // How far inside the disc edge the centroid lies: r - |c - disc centre|.
  double edge_distance_px = 0.0;
  // edge_distance_px < edge_margin_sigmas * max(size_px, 0.5): the eye's
  // field stop may cut the spot (or this is the tail of a spot outside the
  // field) and pull its centroid towards the disc centre; do not trust it.
  bool at_disc_edge = false;
  double background_dn = 0.0;  // B
  double noise_dn = 0.0;       // s
  double peak_dn = 0.0;        // largest pixel of the component
  double signal_dn = 0.0;      // S, background-subtracted window sum
  int pixels = 0;              // pixels of the component over threshold
  // Sizes (px) of every component of at least min_pixels, largest first.
  std::vector<int> component_pixels;
  // Empty for kFound; otherwise one line naming the eye, e.g.
  // "eye 25: two spots in the sub-image (components of 31 and 28 px)".
  std::string message;
};

// Throws FormatError "<name>: expected a W x H single-channel 8- or 16-bit
// image (the unit's sensor), got ..." unless `raw` fits the unit.
void CheckRawImage(const cv::Mat& raw, const CameraUnit& unit,
                   const std::string& name = "raw image");

// One eye's sub-image of `raw` (checked with CheckRawImage).
SubImageSpot FindSpotInEye(const cv::Mat& raw, const CameraUnit& unit,
                           int eye_id, const SpotDetectionOptions& options);

// Every eye, in id order. Never throws for what the image shows (see the
// statuses and SummariseSpots); throws FormatError for an image that does
// not fit the unit, std::invalid_argument for bad options.
std::vector<SubImageSpot> FindSpots(const cv::Mat& raw, const CameraUnit& unit,
                                    const SpotDetectionOptions& options);

// The verdict on one laser-spot image. ok: no eye saw two spots or a
// saturated spot, and at least one eye found the spot. The message is the
// error, checked in this order:
//   "no spot found in any sub-image"
//   "two or more spots in the image (eyes 25, 26): eye 25: two spots ..."
//   "saturated spot in eye 127 (peak 65535 DN): reduce exposure"
// or, when ok, "spot found in 4 sub-images (eyes 25, 26, 127, 128)".
struct SpotImageSummary {
  bool ok = false;
  int found = 0;          // eyes with status kFound
  std::vector<int> eyes;  // their ids, ascending
  std::string message;
};
SpotImageSummary SummariseSpots(const std::vector<SubImageSpot>& spots);

}  // namespace omma

#endif  // OMMA_MEASURE_SPOT_CENTROID_H_
