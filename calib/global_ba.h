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
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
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
  // With the shell prior: the eyes of `solvable` (ascending) that share no
  // exposure with another of them (ConnectedEyeGroups' groups of one),
  // with why they cannot be solved: the prior holds an eye's centre and
  // axis, not its roll, and only shared board poses fix that. Empty
  // without the prior (there SeparateGroupsProblem applies) or with fewer
  // than two eyes. The one rule of the solver and of calib/coverage.h.
  std::vector<std::pair<int, std::string>> UnlinkedEyes(
      const ViewIndex& index, const std::vector<int>& solvable) const;
  // The parameter indices of fixed_distortion, sorted; throws
  // std::invalid_argument for a name that is not one of the model's
  // distortion terms.
  std::vector<int> FixedDistortionIndices() const;
  // "global" or "global/<variant>" for reports.
  std::string MethodName() const;
};

// How to solve (does not change the optimum it aims at). `threads` and
// `verbose` change only how fast and how loud, and are left out of the
// record.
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

// The triangulation a global calibration is measured with by default:
// every eye that sees a point (the rig relates them all).
inline constexpr char kGlobalTriangulation[] = "nview";

// The global strategy's options record (written into the calibration,
// read back whole by whatever re-solves it): what the problem is and how
// it is solved. docs/formats.md lists the keys.
struct GlobalOptions {
  GlobalConfig problem;
  GlobalSolverOptions solve;
};
nlohmann::json GlobalOptionsToJson(const GlobalOptions& options);
// Every key required and none unknown; FormatError naming the key.
GlobalOptions GlobalOptionsFromJson(const JsonNode& node);

// What a global solve did and found besides the estimates (the record's
// summary; docs/formats.md).
struct GlobalSummary {
  std::string library;        // "Ceres 2.1.0"
  std::string linear_solver;  // how the normal equations are solved
  double shell_radius_mm = 0.0;
  // Terms of the lens model the staged solve held at zero because the
  // views do not determine them (docs/calibration.md, "Staged solves").
  std::vector<std::string> held_distortion;
  int corners_rejected = 0;
  int exposures_skipped = 0;  // without a board pose
  int corner_residuals = 0;   // 2 per corner used
  int parameters = 0;         // Ceres' effective (tangent) parameters
  int residuals = 0;          // corners' and priors' (without the slack rows)
  int iterations = 0;         // of the last solve
  double solve_seconds = 0.0;
  std::string termination;       // Ceres' message of the last solve
  std::string covariance;        // how it was obtained, or why it was not
  std::vector<std::string> log;  // one line per solve
  // The far-field tracks solved beside the corners, when there were some.
  struct FarField {
    int tracks_given = 0;
    int tracks_used = 0;
    int views_used = 0;
    int views_rejected = 0;
    double rms_whitened = 0.0;
    std::optional<FarFieldSource> source;  // what the command matched
  };
  std::optional<FarField> far_field;
  // The shell prior's variance components, when they were estimated.
  struct PriorScaleStep {
    int iteration = 0;
    double solve_position_sigma_mm = 0.0;
    double solve_axis_sigma_deg = 0.0;
    double redundancy_position = 0.0;
    double redundancy_axis = 0.0;
    double s2_corners = 0.0;
    double s2_position = 0.0;
    double s2_axis = 0.0;
  };
  struct PriorScale {
    double stated_position_sigma_mm = 0.0;
    double stated_axis_sigma_deg = 0.0;
    double estimated_position_sigma_mm = 0.0;
    double estimated_axis_sigma_deg = 0.0;
    double solve_position_sigma_mm = 0.0;
    double solve_axis_sigma_deg = 0.0;
    std::vector<PriorScaleStep> iterations;
  };
  std::optional<PriorScale> shell_prior_scale;
};
nlohmann::json GlobalSummaryToJson(const GlobalSummary& summary);
GlobalSummary GlobalSummaryFromJson(const JsonNode& node);
// The options and the summary of a calibration the global strategy made;
// throw FormatError naming the calibration's file when it is not one
// (another strategy, or a file without the record).
GlobalOptions RecordedGlobalOptions(const Calibration& calibration);
GlobalSummary RecordedGlobalSummary(const Calibration& calibration);

using ProgressFunction = std::function<void(const std::string&)>;

// Throws std::runtime_error when the solve fails or does not converge, with
// Ceres' reason. The result's record holds the strategy "global", the
// options and the summary. `far_field`: far-field tracks (model/far_field.h,
// found by measure/far_field.h) solved beside the corners, each direction a
// parameter block eliminated like the board poses, in the solve and in the
// covariance; views of eyes without enough corners are left out, and a
// track needs two views left. `far_source` (where the tracks came from)
// goes into the summary.
Calibration CalibrateGlobal(
    const Dataset& dataset, const GlobalConfig& config,
    const GlobalSolverOptions& options,
    const ProgressFunction& progress = nullptr,
    const std::vector<FarFieldTrack>& far_field = {},
    const std::optional<FarFieldSource>& far_source = std::nullopt);

}  // namespace omma

#endif  // OMMA_CALIB_GLOBAL_BA_H_
