// Far-field tracks (model/far_field.h) from one raw image of a scene at
// infinity, for the global solve (calib/global_ba.h, docs/calibration.md
// "Far-field tracks").
//
// Per eye a, on a grid of its upright pixels u_a (grid_step_px apart,
// (2h + 1)^2 windows inside its disc):
//  1. The direction d = R_a^T unproject_a(u_a) (rig frame) is predicted in
//     every layout neighbour b at p_b = project_b(R_b d), the calibration's
//     infinity map, and the map's local Jacobian A (central differences,
//     1 px) shapes the window: b is sampled at p_b + o + A x for the
//     template pixel x of a's window.
//  2. Integer search: the offset o in [-search_px, search_px]^2 of the
//     best ZNCC; a best offset on the search's border is no match (the
//     calibration is too far off there).
//  3. Lucas-Kanade refinement of o with a grey-level gain that may change
//     linearly across the window, and an offset: Gauss-Newton on
//       sum_x (I_b(p_b + o + A x) - (g + g_x x_1 / h + g_y x_2 / h) T(x)
//              - c)^2
//     (bilinear samples; the gradient from half-pixel differences of the
//     same interpolant) until the step is below 1e-4 px. The gain's slope
//     takes up the vignetting's across the window (what the flat field
//     leaves of it, or all of it without one).
//  4. Kept when the refined ZNCC is at least min_zncc, the window has
//     texture (min_texture_dn) and the refinement stayed within 1 px of
//     the integer offset. The view's sigma is the fit's: s^2 (J^T J)^-1
//     (s^2 the residual variance), averaged over x and y, at least
//     kMinFarFieldSigmaPx. It carries the noise of both windows, as the
//     residual does; the solve gives each of the two views that sigma, so
//     that their difference has twice the variance the fit states for one
//     image.
// A track is a's pixel (its sigma the median of its partners') with every
// neighbour kept.
#ifndef OMMA_MEASURE_FAR_FIELD_H_
#define OMMA_MEASURE_FAR_FIELD_H_

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "model/calibration.h"
#include "model/far_field.h"

namespace omma {

inline constexpr double kMinFarFieldSigmaPx = 0.005;

// `flat` (may be empty) as ComputeDepthMap's. Throws FormatError naming the
// image (wrong size, a calibration of another unit) and
// std::invalid_argument for bad options.
std::vector<FarFieldTrack> MatchFarField(const Calibration& calibration,
                                         const cv::Mat& raw,
                                         const std::string& image_name,
                                         const cv::Mat& flat,
                                         const std::string& flat_name,
                                         const FarFieldOptions& options,
                                         FarFieldStats* stats = nullptr);

}  // namespace omma

#endif  // OMMA_MEASURE_FAR_FIELD_H_
