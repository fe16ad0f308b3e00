// The global bundle adjustment: one sparse Ceres problem over every eye's
// intrinsics, every eye's eye_from_rig and every exposure's rig_from_board,
// over all corners, anchored on the spherical shell.
//
// Gauge (docs/calibration.md, "The gauge"): with the shell prior, the rig frame
// is the frame in which the eyes' optical centres and axes best fit their
// nominal places on the shell (weighted by the manufacturing spread); the
// priors on centres fix the translation and those on axes at different azimuths
// fix the rotation, so the normal equations have full rank. Without the prior
// (variant no-shell-prior) the centre eye's eye_from_rig is held at its
// nominal value instead, and the rig frame is the centre eye's.
#ifndef OMMA_CALIB_GLOBAL_BA_H_
#define OMMA_CALIB_GLOBAL_BA_H_

#include <functional>
#include <string>
#include <vector>

#include "calib/views.h"
#include "calib/zhang_pairs.h"
#include "model/calibration.h"
#include "model/dataset.h"
#include "model/far_field.h"
#include "model/unit_design.h"

namespace omma {

// What is estimated and how the problem is posed (what varies between
// strategies).
struct GlobalConfig {
  // The lens model of every eye (model/lens_models.h).
  LensModelId lens_model;
  // Distortion terms of the model held at their start (zero from the
  // nominal start), by name, as OpenCV's CALIB_FIX_K3 ... flags: a richer
  // model's terms that the field cannot determine (docs/calibration.md,
  // "Choosing a lens model").
  std::vector<std::string> fixed_distortion;
  bool shell_prior = true;          // variant "no-shell-prior" turns it off
  bool fix_intrinsics = false;      // variant "fixed-intrinsics": Zhang's
  bool estimate_board_warp = true;  // two sags, as the simulator's model
  bool estimate_shell_radius = false;
  // Initial intrinsics: per-eye Zhang, or the nominal pinhole (the default:
  // the solve converges from it to the same optimum, 37 s sooner on
  // paper-default). fix_intrinsics needs Zhang's.
  bool init_intrinsics_from_zhang = false;
  // Manufacturing spread that weighs the shell prior (docs/simulator.md):
  // by default a design's default tolerances.
  double position_sigma_mm = ShellTolerances{}.position_sigma_mm;
  double axis_sigma_deg = ShellTolerances{}.axis_sigma_deg;
  // Estimate the prior's true spread from its residuals (variance
  // components, docs/calibration.md) and reweight it, at most
  // prior_scale_iterations re-solves; off: trust the stated spread.
  bool estimate_prior_scale = true;
  int prior_scale_iterations = 4;
  // For the Zhang initialisation, the baseline's rule.
  int min_markers_per_view = ZhangPairsOptions().min_markers_per_view;
  int min_corners_per_exposure = 12;  // PnP of the exposure's board pose
  int min_corners_per_eye = 12;
  // Views (of >= min_corners_per_exposure corners, in exposures with a
  // board pose) an eye needs to be solved at all: from one or two views of
  // a plane its focal length and pose trade against each other, and the
  // shell prior alone does not tell them apart (one view gave fx 1877
  // against the true 1551). Below it the eye is left out, and named, with
  // or without --allow_missing.
  int min_views_per_eye = 3;

  // Throws std::invalid_argument naming the field.
  void Check() const;
  // Why an eye with this support cannot be solved ("only 2 views ..."), or
  // "" when it can: the one rule of the solver and of calib/coverage.h.
  std::string SupportProblem(const EyeSupport& support) const;
  // The parameter indices of fixed_distortion, sorted; throws
  // std::invalid_argument for a name that is not one of the model's
  // distortion terms.
  std::vector<int> FixedDistortionIndices() const;
  // "global" or "global/<variant>" for reports.
  std::string MethodName() const;
};

// How to solve (does not change the optimum it aims at).
struct GlobalSolverOptions {
  double noise_sigma_px = 0.25;  // a priori corner noise, per coordinate
  double huber_sigmas = 3.0;     // Huber scale = huber_sigmas * sigma;
                                 // 0 disables the robust loss
  double outlier_sigmas = 5.0;   // reject |r| > outlier_sigmas * sigma_hat
  int outlier_passes = 1;        // solve, reject, solve again
  bool dogleg = true;            // else Levenberg-Marquardt
  int max_iterations = 100;
  double function_tolerance = 1e-7;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-9;
  int threads = 2;
  bool covariance = true;  // per-eye covariances (docs/calibration.md)
  bool verbose = false;

  void Check() const;
};

using ProgressFunction = std::function<void(const std::string&)>;

// Throws std::runtime_error when the solve fails or does not converge, with
// Ceres' reason. `far_field`: far-field tracks (model/far_field.h, found by
// measure/far_field.h) solved beside the corners, each direction a
// parameter block eliminated like the board poses, in the solve and in the
// covariance; views of eyes without enough corners are left out, and a
// track needs two views left.
Calibration CalibrateGlobal(const Dataset& dataset, const GlobalConfig& config,
                            const GlobalSolverOptions& options,
                            const ProgressFunction& progress = nullptr,
                            const std::vector<FarFieldTrack>& far_field = {});

}  // namespace omma

#endif  // OMMA_CALIB_GLOBAL_BA_H_
