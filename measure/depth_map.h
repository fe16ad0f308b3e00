// The depth map of one raw image (the paper's Fig. 12c): for every
// panorama pixel (panorama.h) that at least two eyes see, the range of its
// point from its reference eye n2, found by matching n2's sub-image with
// the other eyes of its measurement unit (measurement_unit.h) along the
// epipolar curves the calibration gives, and triangulated by averaged
// binocular (the paper) or n-view. docs/depth.md explains the method and
// its figures.
//
// Per reference eye n2 (parallel over eyes), in n2's upright pixels, each
// step in its own file (the maths and conventions are there):
//  1. Core (depth_core.h): the pixels of n2's cell (Panorama::InCell),
//     grown by 2 px so the panorama's bilinear look-ups stay inside; their
//     rays r (unit, n2's frame) and their measurement unit
//     (AddressMeasurementUnitInEye): the partners n1, n3, n4.
//  2. Coarse sweep (depth_sweep.h). Depth hypotheses along r, uniform in
//     inverse range w = 1 / rho between 1 / max_range and 1 / min_range
//     and one step beyond each end, spaced so the fastest-moving
//     partner's image moves sweep_step_px per step. A partner j sees the
//     hypothesis at p_j(w) = project_j(R r + w t), (R, t) = j_from_n2
//     (Triangulator::EyeFromReference: the pair extrinsics for
//     zhang-pairs, the rig for global), the calibration's epipolar curve,
//     distortion included; the cost is the ZNCC of the (2h+1)^2 window of
//     n2 with the partner's image sampled at the same hypothesis for
//     every window pixel (a plane sweep, here of spheres about n2's
//     centre), from box sums (box_sums.h).
//  3. Selection and consistency (depth_selection.h): the unit's mean ZNCC,
//     its peak k*, the partners whose own peaks agree with it, the
//     texture tests; each kept partner's start b.
//  4. Sub-pixel refinement per kept partner (depth_refinement.h): a
//     second sweep at quarter steps about the smoothed starts, with the
//     wide (2H+1)^2 window where the start surface is smooth over it, and
//     a parabola on it; then outliers and depth edges lose their depth
//     (depth_outliers.h).
//  5. Triangulation and confidence (depth_triangulation.h): avg-binocular
//     (the paper's eqs. 5-6) and n-view along n2's ray, the confidence
//     the kept partners' mean ZNCC.
//  6. Fusion on the panorama (depth_fusion.h): every panorama pixel owned
//     by n2 samples n2's results at its upright pixel x2.
// The sub-images are read through sub_image_levels.h (the flat field
// divided out) and centred on each eye's mean level.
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
// calibration puts them (a calibration of another unit; sub_image_levels.h),
// and std::invalid_argument for bad options.
DepthMap ComputeDepthMap(const Calibration& calibration, const cv::Mat& raw,
                         const std::string& image_name, const cv::Mat& flat,
                         const std::string& flat_name,
                         const DepthMapOptions& options,
                         const DepthProgress& progress = nullptr);

}  // namespace omma

#endif  // OMMA_MEASURE_DEPTH_MAP_H_
