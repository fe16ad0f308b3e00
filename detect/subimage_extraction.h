// Sub-image extraction: from one raw compound image, find every eye's disc
// (centre, radius, sub-pixel), number it with the layout, and cut eyes'
// sub-images out as upright windows with a validity mask.
//
// Finding the discs (FindSubImages). The layout says where every disc
// should be; the search goes out from there instead of segmenting blobs,
// because neighbouring discs are only 10 px apart (390 px pitch, 190 px
// radius) and a textured exposure splits a disc into many pieces.
//   Levels: the dark level D (median) and noise s (1.4826 MAD, at least
//   0.5 DN) of the pixels, on a 4 px grid, that lie farther than
//   radius + max_offset_px from every layout centre (the gaps and the
//   sensor outside the hexagonal patch).
//   Edge rays: from a predicted centre c, `rays` rays at angles 2 pi k / n;
//   along each, the profile p(t) = I(c + t u) (bilinear, 0.5 px steps) is
//   searched over a band of radii [r - w, r + w] about the predicted radius
//   r, cut short 2 px before the predicted disc of any neighbour the ray
//   would enter. The outer end of the band must be dark (p < D + lit s,
//   `lit_sigmas`); the outermost lit sample marks the edge; the edge is then
//   the outermost crossing of the half level (I_in + D) / 2, with I_in the
//   median of p over 2.5 .. 5 px inside the edge (iterated three times, so
//   that a blurred edge's tail does not bias it), linearly interpolated
//   between samples. A ray has no edge when I_in - D is under
//   `edge_contrast_sigmas` s (a black square or an unlit part of the disc
//   at its rim), or when the rim is not uniform: a sample from 5 to 0.5 px
//   inside the edge above I_in, or one from 5 to 2.5 px below it, by more
//   than 25 % of the contrast (or 6 s) - a board edge at the rim would put
//   the half level of another square there.
//   Circle: a robust geometric fit to the ray edges (detect/circle_fit.h),
//   candidates with edges outside them penalised 4 times: texture can hide
//   the rim (a black square darker than the lit threshold) and so put an
//   edge inside it, never outside.
//   Pass 1 (coarse): a quarter of the rays, 1 px steps, from every layout
//   centre, band w = max_offset_px + 2, radius held at the layout's,
//   inliers within 3 px.
//   Sensor mounting: a similarity found = p + s R(theta) (n - p) + t about
//   the sensor centre p, least squares over the found discs, the worst disc
//   dropped and the fit repeated while a residual exceeds misplaced_px (a
//   shift or a rotation of the sensor against the relay; the scale is the
//   relay's).
//   Pass 2 (fine): rays from the mounting's prediction (or from the pass-1
//   centre where that lies farther than 4 px from it), band w = 6 px,
//   radius free when the inlier edges leave no angular gap over 120 deg,
//   otherwise held at the median radius of the discs fitted free (a disc
//   mostly dark); inliers within inlier_px. The mounting is fitted again.
//   Numbering: a disc belongs to the eye whose predicted place it was
//   searched from; it is found when at least min_edge_fraction of the rays
//   give inlier edges spanning at least 60 deg, and misplaced when its
//   centre lies more than misplaced_px from the mounting's prediction.
//   Unmatched blobs: lit pixels (> D + lit s) of the 4 px grid farther than
//   6 px outside every eye's disc (found, or predicted), as 8-connected
//   components (of grid pixels, 16 px each) of at least min_blob_area_px.
//
// Cutting (CutUpright). The cut image is the layout's fixed window of the
// eye, flipped into upright pixels exactly as model/shell_layout.h defines:
// upright pixel (x, y) is raw pixel (window_x + S - 1 - x,
// window_y + S - 1 - y), a point reflection about the window centre. It is
// NOT re-centred on the found disc: observations must stay in the frame of
// the calibration's intrinsics, where a shift of the real disc against the
// layout is absorbed by the principal point (and the eye's rotation). The
// found disc only gives the validity mask (upright pixels within
// radius - mask_margin_px of the found centre) and the check that the eye
// is where the layout says: FoundDisc::offset_px, with a warning when it
// exceeds offset_warning_px and window_clip_px when the masked disc leaves
// the window (its outer part is then lost).
#ifndef OMMA_DETECT_SUBIMAGE_EXTRACTION_H_
#define OMMA_DETECT_SUBIMAGE_EXTRACTION_H_

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "model/camera_unit.h"
#include "model/shell_layout.h"

namespace omma {

struct SubImageSearchOptions {
  // Largest distance (px) of a disc from its layout place that the first
  // pass searches: covers a sensor shift plus its rotation at the outer
  // ring (1 deg at 2340 px is 41 px). Must be under a quarter of the disc
  // radius.
  double max_offset_px = 40.0;
  int rays = 360;  // edge rays per disc, at least 16
  // Lit: above D + lit_sigmas s. An edge needs an inside level at least
  // edge_contrast_sigmas s above D (at least twice lit_sigmas, so the half
  // level is lit).
  double lit_sigmas = 5.0;
  double edge_contrast_sigmas = 12.0;
  // A disc is found with inlier edges on at least this share of the rays.
  double min_edge_fraction = 0.05;
  double inlier_px = 1.0;  // final circle fit: inlier band
  // A found disc farther than this from the mounting's prediction is
  // misplaced (not this eye's disc, or a broken fit). A relay whose
  // mapping departs from the layout's equidistant one by more needs more.
  double misplaced_px = 5.0;
  // Warn when a disc is farther than this from its layout centre.
  double offset_warning_px = 2.0;
  // The validity mask stops this far inside the found disc edge (the
  // blurred, vignetted rim). The CALTag detector keeps its own margin from
  // the mask; 1 px lets it reach corners 8 px inside the disc (a quarter
  // of a marker) at unchanged accuracy.
  double mask_margin_px = 1.0;
  // Lit regions outside every disc smaller than this are ignored.
  double min_blob_area_px = 400.0;
  int threads = 0;  // worker threads over eyes; 0 = all hardware threads

  // Throws std::invalid_argument naming the first bad field.
  void Check() const;
};

enum class DiscStatus { kFound, kMisplaced, kNotFound };

// One eye's disc on the raw sensor image (raw pixels, OpenCV convention).
struct FoundDisc {
  int eye = 0;
  DiscStatus status = DiscStatus::kNotFound;
  // The fitted circle; for kNotFound the mounting's prediction (so that a
  // caller may still cut and mask the eye).
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  double radius_px = 0.0;
  bool radius_fitted = false;  // false: held at the image's median radius
  Eigen::Vector2d centre_sigma_px = Eigen::Vector2d::Zero();  // 1 sigma
  // The validity mask's radius: radius_px - mask_margin_px.
  double mask_radius_px = 0.0;
  // centre_px minus the layout's centre of this eye.
  Eigen::Vector2d offset_px = Eigen::Vector2d::Zero();
  // |centre_px - mounting prediction|.
  double residual_px = 0.0;
  // How far (px) the masked disc reaches beyond the layout window; 0 when
  // it lies inside.
  double window_clip_px = 0.0;
  int rays = 0;         // rays cast
  int edge_rays = 0;    // rays that gave an edge
  int inlier_rays = 0;  // edges the circle fit kept
  double edge_rms_px = 0.0;
  // One line naming the eye: why it was not found or is misplaced (empty
  // for kFound).
  std::string message;
  // One line naming the eye when it is found off its layout place (offset
  // over offset_warning_px); empty otherwise.
  std::string warning;
};

// found = pivot + scale R(rotation) (nominal - pivot) + shift.
struct SensorMounting {
  Eigen::Vector2d pivot_px = Eigen::Vector2d::Zero();  // the sensor centre
  double scale = 1.0;
  double rotation_rad = 0.0;
  Eigen::Vector2d shift_px = Eigen::Vector2d::Zero();
  int eyes_used = 0;    // discs the fit used (scale and rotation need 2)
  double rms_px = 0.0;  // RMS of their residual norms

  Eigen::Vector2d Apply(const Eigen::Vector2d& nominal_px) const;
};

// Lit pixels outside every eye's disc: another disc (a layout of the wrong
// size, or a disc shifted beyond max_offset_px), stray light.
struct UnmatchedBlob {
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
  double area_px = 0.0;
  cv::Rect bounding_box;  // raw pixels
};

struct SubImageMap {
  std::vector<FoundDisc> discs;  // one per eye, discs[id - 1]
  SensorMounting mounting;
  std::vector<int> missing_eyes;               // kNotFound, ascending
  std::vector<int> misplaced_eyes;             // kMisplaced, ascending
  std::vector<UnmatchedBlob> unmatched_blobs;  // largest first
  double dark_dn = 0.0;                        // D
  double noise_dn = 0.0;                       // s

  // Throws std::out_of_range for an eye that does not exist.
  const FoundDisc& disc(int eye) const;
  // No eye missing or misplaced and no unmatched blob.
  bool AllFound() const;
  // A few lines: counts and levels, the mounting, one line per missing or
  // misplaced eye and per unmatched blob, then the warnings (discs off
  // their layout places, masked discs the layout windows cut) as eye lists.
  std::string Summary() const;
};

// Throws FormatError "<image_name>: expected a W x H single-channel 8- or
// 16-bit image (the layout's sensor), got ..." for an empty image or one of
// another size or type, std::invalid_argument for bad options. What the
// image shows never throws: see the statuses.
SubImageMap FindSubImages(const cv::Mat& raw, const ShellLayout& layout,
                          const SubImageSearchOptions& options,
                          const std::string& image_name = "raw image");
// The unit's own sub-image windows and centres (a nominal unit, or a
// calibrated one read from a file).
SubImageMap FindSubImages(const cv::Mat& raw, const CameraUnit& unit,
                          const SubImageSearchOptions& options,
                          const std::string& image_name = "raw image");

// One eye's sub-image in upright pixels.
struct UprightSubImage {
  cv::Mat image;  // S x S, raw's type; image(y, x) = raw at UprightToRaw(x, y)
  cv::Mat mask;   // S x S CV_8UC1: 255 inside the validity disc, else 0
  SubImage window;
  Eigen::Vector2d disc_centre_px = Eigen::Vector2d::Zero();  // upright
  double mask_radius_px = 0.0;
};

// The layout window `window` of raw (one eye's SubImage from the layout or
// unit the discs were found with) flipped upright, and the mask of upright
// pixels (x, y) with |(x, y) - RawToUpright(disc.centre_px)| <=
// disc.mask_radius_px. The image is a copy (raw is never modified). Throws
// std::invalid_argument when the window leaves raw or raw is not 8- or
// 16-bit single-channel.
UprightSubImage CutUpright(const cv::Mat& raw, const SubImage& window,
                           const FoundDisc& disc);

}  // namespace omma

#endif  // OMMA_DETECT_SUBIMAGE_EXTRACTION_H_
