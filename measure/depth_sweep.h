// Step 2 of the depth map (depth_map.h): the sweep of inverse-range
// hypotheses along a reference eye n2's rays, scored by the ZNCC of a
// window of n2 against each partner j of the core pixel's measurement
// unit.
//
// Hypotheses: inverse ranges w (1/mm) from n2's optical centre along the
// pixel's unit ray r (n2's frame). The point of hypothesis w is r / w; in
// partner j's frame, scaled by w (projection is blind to scale),
//   R r + w t,   (R, t) = j_from_n2 (Triangulator::EyeFromReference),
// so j sees it at p_j(w) = project_j(R r + w t), the calibration's own
// epipolar curve, distortion included (w < 0 continues the curve "beyond
// infinity"). Since |dp_j/dw| <= f_j |t|, the spacing
//   w_step = sweep_step_px / max_j (f_j |t_j|)
// moves the fastest partner's image sweep_step_px per step. The
// hypotheses run from 1 / max_range - w_step to 1 / min_range + w_step:
// one step beyond each end, so that a peak at an end is bracketed by its
// neighbours for the parabola of step 3.
//
// ZNCC of n2's window I against j's samples J at the same hypothesis for
// every window pixel q (a sweep of spheres about n2's centre), from box
// sums over the window of n = (2h + 1)^2 pixels:
//   ZNCC = (S_IJ - S_I S_J / n) / sqrt((S_II - S_I^2 / n)(S_JJ - S_J^2 / n)),
// 0 where either window is flat, NaN where j does not see the hypothesis
// (its pixel less than h + 1 px inside j's disc). J is sampled
// bilinearly; a partner pixel outside j's window contributes 0.
#ifndef OMMA_MEASURE_DEPTH_SWEEP_H_
#define OMMA_MEASURE_DEPTH_SWEEP_H_

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "measure/depth_core.h"
#include "measure/depth_map.h"
#include "measure/panorama.h"
#include "measure/triangulation.h"
#include "model/pose.h"

namespace omma {

// The hypotheses w_k = w_min + k w_step, k = 0 .. count - 1; a fractional
// index k is a hypothesis between them.
struct InverseRangeHypotheses {
  double w_min = 0.0;
  double w_step = 0.0;
  int count = 0;
  float W(double index) const {
    return static_cast<float>(w_min + index * w_step);
  }
};

// One partner j of the reference eye, for the core pixels whose unit
// holds it.
struct SweepPartner {
  int eye = 0;
  const EyeGeometry* geometry = nullptr;
  const cv::Mat* image = nullptr;  // upright, centred DN
  Pose pose;                       // j_from_n2
  Eigen::Vector3f translation;     // t
  cv::Rect region;                 // the ROI part the windows of `pixels` cover
  std::vector<int> pixels;         // core indices needing this partner
  std::vector<int> at;             // their region indices
  // Per region pixel (row-major over `region`): R r, structure of arrays,
  // and the reference level.
  std::vector<float> ax, ay, az, reference;
  // Per region row: the columns [first, last] that some needed window
  // covers ({0, -1}: none), for the sweep's windows and for the
  // refinement's wide ones.
  std::vector<std::pair<int, int>> spans, fine_spans;
  // The coarse sweep's ZNCC, pixels x hypotheses (pixel i's curve at
  // i * count); in the workspace.
  std::vector<float>* curve = nullptr;
};

// Buffers reused from eye to eye by each worker thread (large arrays
// freed and allocated again would page-fault on every eye).
struct SweepWorkspace {
  std::vector<float> px, py;     // one row's partner pixels
  std::vector<float> j, jj, ij;  // per region pixel: J, J^2, I J
  std::vector<float> sums, scratch;
  std::vector<float> distance2;            // partner pixel to its disc centre
  std::vector<std::vector<float>> curves;  // one per partner
};

// The calibrated partners of the core's pixels (an eye without a pose
// relative to n2 is left out), with their regions, rotated rays and spans.
std::vector<SweepPartner> PrepareSweepPartners(
    const ReferenceCore& core, const Panorama& panorama,
    const Triangulator& triangulator, const std::vector<cv::Mat>& images);

// The hypotheses for these partners (file comment).
InverseRangeHypotheses SpaceHypotheses(
    const std::vector<SweepPartner>& partners, const DepthMapOptions& options);

// The ZNCC of every pixel of `partner` with the hypotheses w(q) (per
// region pixel, or the constant `w` when `field` is null) into out[i] for
// partner.pixels[i] over the core's window, and into wide[i] over its wide
// window when `wide` is not null (then the fine spans are sampled).
void SweepZncc(const ReferenceCore& core, const SweepPartner& partner,
               const std::vector<float>* field, float w, SweepWorkspace* work,
               std::vector<float>* out, std::vector<float>* wide = nullptr);

// The coarse sweep: every partner's ZNCC at every hypothesis, into the
// workspace's curves (partner.curve).
void CoarseSweep(const ReferenceCore& core,
                 const InverseRangeHypotheses& hypotheses, SweepWorkspace* work,
                 std::vector<SweepPartner>* partners);

}  // namespace omma

#endif  // OMMA_MEASURE_DEPTH_SWEEP_H_
