// The depth map of one raw image (the paper's Fig. 12c): for every
// panorama pixel (panorama.h) that at least two eyes see, the range of its
// point from its reference eye n2, found by matching n2's sub-image with
// the other eyes of its measurement unit (measurement_unit.h) along the
// epipolar curves the calibration gives, and triangulated by averaged
// binocular (the paper) or n-view. docs/depth.md explains the method and
// its figures.
//
// Per reference eye n2 (parallel over eyes), in n2's upright pixels:
//  1. Core: the pixels of n2's cell (Panorama::InCell), grown by 2 px so
//     the panorama's bilinear look-ups stay inside; their rays (unit, n2's
//     frame) r and their measurement unit (AddressMeasurementUnitInEye):
//     the partners n1, n3, n4.
//  2. Coarse sweep. Depth hypotheses along r, uniform in inverse range
//     w = 1 / rho between 1 / max_range and 1 / min_range, spaced so the
//     fastest-moving partner's image moves sweep_step_px per step, and one
//     step beyond each end (w < 0 is "beyond infinity" along the epipolar
//     curve), so that a peak at an end is bracketed for step 4. A
//     partner j sees the hypothesis at the pixel
//       p_j(w) = project_j(R r + w t),   (R, t) = j_from_n2
//     (j_from_n2 from Triangulator::EyeFromReference: the pair extrinsics
//     for zhang-pairs, the rig for global), which is the epipolar curve of
//     the calibration, distortion included (the camera model's
//     ProjectToPixel). The cost is the ZNCC of the (2h+1)^2 window of n2
//     around the pixel with the partner's image sampled (bilinearly) at
//     the same hypothesis for every window pixel: the classical plane
//     sweep, here a sweep of spheres about n2's centre, with box sums.
//     A partner counts at a hypothesis when its pixel lies h + 2 px inside
//     its disc.
//  3. Selection and consistency. The unit's cost C(k) is the mean ZNCC of
//     the partners that see hypothesis k; k* its maximum. A partner is kept
//     when its own ZNCC at k* is at least min_zncc and its own peak lies
//     within one step of k* (an occluded or mismatching eye is dropped, and
//     k* chosen again from those kept). A pixel needs one kept partner
//     (min_zncc_single when it is the only one, as no other eye confirms
//     it), a reference window with texture (standard deviation
//     min_texture_dn), and C(k*) >= min_zncc.
//  4. Sub-pixel refinement per kept partner. The parabola through the
//     partner's ZNCC at k* - 1, k*, k* + 1 gives a start b; its window
//     mean b~ (over kept pixels) is a smooth hypothesis surface, and a
//     second sweep evaluates the ZNCC with every window pixel at
//     b~ + f, f in {-1/2, -1/4, 0, 1/4, 1/2} steps; the parabola through
//     the best f and its neighbours gives f*, and w_j = w(b~ + f*). (A
//     parabola on the 1-step samples alone is biased by up to ~0.05 px,
//     "pixel locking"; on quarter steps the bias is below 0.005 px.) When
//     the best f is an end of the range the start b is kept. Then an
//     outlier (more than 8 % off the median inverse range 2 px around it)
//     has no depth, and after it a pixel whose window holds inverse ranges
//     more than 20 % apart (a depth edge) has none either.
//  5. Triangulation. Each partner's correspondence (n2's pixel, p_j(w_j))
//     lies on its epipolar curve, so its binocular point (the optimal
//     two-view triangulation, Triangulator) is r / w_j on n2's ray:
//       avg-binocular:  rho = mean_j (1 / w_j)   (paper eqs. 5-6),
//       nview:          w = sum_j q_j w_j / sum_j q_j,  rho = 1 / w,
//     q_j = curvature of the partner's ZNCC peak / (1 - its peak ZNCC), its
//     inverse variance in w up to a common factor (the Fisher information
//     of a window match): the n-view minimum of the reprojection error
//     along n2's ray with each partner's pixel sigma from its match.
//  6. Fusion on the panorama. Every panorama pixel owned by n2 samples n2's
//     results at its upright pixel x2: bilinear in inverse range where its
//     four neighbours are valid and within 5 % of each other, else the
//     nearest valid one.
#ifndef OMMA_MEASURE_DEPTH_MAP_H_
#define OMMA_MEASURE_DEPTH_MAP_H_

#include <Eigen/Core>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "measure/panorama.h"
#include "measure/triangulation.h"
#include "model/calibration.h"

namespace omma {

struct DepthMapOptions {
  double min_range_mm = 400.0;
  double max_range_mm = 30000.0;
  // Coarse hypothesis spacing: the image shift of the fastest partner.
  double sweep_step_px = 1.5;
  int window_half = 4;  // h: windows of (2h + 1)^2 px
  // H: the refinement's wide window where the surface is smooth over it.
  int fine_window_half = 10;
  double min_zncc = 0.6;
  double min_zncc_single = 0.8;
  // Reference windows flatter than this (DN of an 8-bit image; scaled
  // for 16-bit) have no texture to match.
  double min_texture_dn = 1.5;
  int threads = 1;
  // The triangulations to make from the one matching (range_mm[i] is
  // methods[i]'s).
  std::vector<TriangulationMethod> methods = {TriangulationMethod::kNView};
  // Keep every n-th matched pixel's correspondences (0: none), for checks
  // against the Triangulator.
  int keep_correspondences_every = 0;
  void Check() const;  // throws std::invalid_argument
};

// One matched pixel of a reference eye: its views (the reference eye's
// pixel first, then each kept partner's pixel on its epipolar curve with
// the sigma of its match) and the ranges the depth map gives it.
struct PixelCorrespondence {
  int reference_eye = 0;
  Eigen::Vector2d upright_px = Eigen::Vector2d::Zero();
  std::vector<PointView> views;
  std::vector<double> ranges_mm;  // per method
};

struct DepthMapStats {
  int panorama_pixels = 0;  // owned by an eye
  int matched_pixels = 0;   // with a depth
  int eyes_matched = 0;
  double seconds_cells = 0.0;
  double seconds_matching = 0.0;  // sweep, selection, refinement, fusion
  double seconds_image = 0.0;     // the reconstructed image
};

struct DepthMap {
  Panorama panorama;
  std::vector<TriangulationMethod> methods;
  // Per method, CV_32FC1 on the panorama: the range (mm) of the pixel's
  // point from its reference eye's optical centre along the pixel's ray;
  // NaN where there is none.
  std::vector<cv::Mat> range_mm;
  cv::Mat confidence;     // CV_32FC1: the mean ZNCC of the kept partners, 0
  cv::Mat unit_n3;        // CV_16SC1: n3 of the pixel's measurement unit, 0
  cv::Mat eyes_used;      // CV_8UC1: 1 + kept partners, 0 where no depth
  cv::Mat reconstructed;  // CV_8UC1: the reconstructed image (Fig. 12b)
  std::vector<PixelCorrespondence> correspondences;
  DepthMapStats stats;
};

using DepthProgress = std::function<void(const std::string&)>;

// `flat` (may be empty) is a flat field of the unit (a uniformly lit white
// target; image/raw_image.h FlatDarkCorrection divides it out): without
// it the vignetting's slope across a window biases the matches
// (docs/depth.md). Throws FormatError naming the image for one that is not
// the calibration's sensor size or whose sub-image discs are not where the
// calibration puts them (a calibration of another unit), and
// std::invalid_argument for bad options.
DepthMap ComputeDepthMap(const Calibration& calibration, const cv::Mat& raw,
                         const std::string& image_name, const cv::Mat& flat,
                         const std::string& flat_name,
                         const DepthMapOptions& options,
                         const DepthProgress& progress = nullptr);

// Every eye's upright sub-image (UprightWindow) as float DN with the
// vignetting divided out when `flat` is not empty (the flat smoothed
// inside the discs, each eye's gain normalised to its median flat level):
// ZNCC is blind to a gain, not to a gain that changes across the window,
// and two eyes see a point at different places of their discs. Checks
// both images' size and the discs' place (as ComputeDepthMap) first.
std::vector<cv::Mat> FlatCorrectedSubImages(
    const CameraUnit& unit, const cv::Mat& raw, const std::string& image_name,
    const cv::Mat& flat, const std::string& flat_name, int threads);

// The disc check of ComputeDepthMap: per calibrated eye the mean level
// 3 px inside its disc's edge against 4 px outside (the dark gap between
// the discs); throws FormatError when fewer than half the eyes show their
// edge (inside brighter than outside by 3 noise levels).
void CheckSubImagesMatch(const cv::Mat& raw, const CameraUnit& unit,
                         const std::string& image_name);

}  // namespace omma

#endif  // OMMA_MEASURE_DEPTH_MAP_H_
