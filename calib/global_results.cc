// The global problem's results (global_problem.h): the calibration's
// estimates and statistics, and the record's summary.
#include <cmath>
#include <map>

#include "calib/global_problem.h"

namespace omma {
namespace global_internal {

void GlobalProblem::CollectResults(Calibration& calibration) {
  const int eye_count = layout_.EyeCount();
  // Per eye and exposure: sum of squared pixel residuals and corners.
  std::vector<std::map<int, ReprojectionSum>> per_view(eye_count);
  const double sigma = options_.noise_sigma_px;
  for (const ViewBlock& view : views_) {
    ReprojectionSum& sum = per_view[view.eye - 1][view.exposure];
    for (double r : ViewResiduals(view)) {
      sum.sum_squared += sigma * sigma * r * r;
    }
    sum.corners += static_cast<int>(view.observations.size());
  }
  calibration.eyes.clear();
  for (int id = 1; id <= eye_count; ++id) {
    EyeCalibration stats;
    stats.id = id;
    stats.corners_rejected = rejected_per_eye_[id - 1];
    if (!eye_observed_[id - 1]) {
      stats.failure = zhang_failed_[id - 1]
                          ? "fixed intrinsics come from Zhang's method, "
                            "which failed for this eye"
                          : support_problem_[id - 1];
      calibration.eyes.push_back(stats);
      continue;
    }
    const EyeParameters& eye = eyes_[id - 1];
    Eye& out = calibration.unit.mutable_eye(id);
    out.intrinsics = EyeIntrinsics(config_.lens_model, eye.intrinsics);
    out.eye_from_rig = eye.EyeFromRig();
    ReprojectionSum total;
    for (const auto& [exposure, sum] : per_view[id - 1]) {
      stats.views.push_back({exposure, sum.corners, sum.Rms()});
      total.sum_squared += sum.sum_squared;
      total.corners += sum.corners;
    }
    stats.calibrated = true;
    stats.views_used = static_cast<int>(stats.views.size());
    stats.corners_used = total.corners;
    stats.rms_px = total.Rms();
    calibration.eyes.push_back(stats);
  }
  calibration.board_poses.clear();
  for (int e = 0; e < static_cast<int>(boards_.size()); ++e) {
    if (!boards_[e].used || !problem_->HasParameterBlock(boards_[e].pose)) {
      continue;
    }
    calibration.board_poses.push_back(
        {e, Pose::FromArrays(boards_[e].pose, boards_[e].pose + 4)});
  }
  calibration.board_warp = {warp_[0], warp_[1]};
  calibration.pairs.clear();
  for (const auto& [a, b] : layout_.AdjacentPairs()) {
    PairCalibration pair;
    pair.first = a;
    pair.second = b;
    pair.calibrated =
        calibration.eye(a).calibrated && calibration.eye(b).calibrated;
    if (pair.calibrated) {
      pair.second_from_first = calibration.unit.EyeBFromEyeA(a, b);
      for (const ViewResidual& va : calibration.eye(a).views) {
        for (const ViewResidual& vb : calibration.eye(b).views) {
          pair.views_used += va.exposure == vb.exposure;
        }
      }
    } else {
      pair.failure = "an eye of the pair is not calibrated";
    }
    calibration.pairs.push_back(pair);
  }
}

Calibration GlobalProblem::EmptyCalibration() const {
  Calibration calibration;
  calibration.method = config_.MethodName();
  calibration.dataset = dataset_.folder;
  calibration.unit = dataset_.NominalUnit();
  calibration.extrinsics = ExtrinsicsKind::kRig;
  calibration.rig_frame.description =
      config_.shell_prior
          ? "the shell frame: origin at the sphere centre, z along the "
            "centre eye's nominal axis, x towards the ring start; the eyes "
            "fit their nominal places on the shell (the shell prior)"
          : "the centre eye " + std::to_string(layout_.CentreEyeId()) +
                " held at its nominal pose in the shell frame";
  return calibration;
}

GlobalSummary::FarField GlobalProblem::FarFieldSummary() const {
  GlobalSummary::FarField out;
  out.tracks_given = static_cast<int>(far_field_.size());
  double squares = 0.0;
  for (const FarFieldBlock& track : far_blocks_) {
    if (track.ids.empty()) continue;
    ++out.tracks_used;
    out.views_used += static_cast<int>(track.ids.size());
    for (double r : FarFieldResiduals(track)) squares += r * r;
  }
  out.views_rejected = far_views_rejected_;
  out.rms_whitened =
      out.views_used > 0 ? std::sqrt(squares / (2.0 * out.views_used)) : 0.0;
  out.source = far_source_;
  return out;
}

GlobalSummary GlobalProblem::Summary(int corners_rejected,
                                     const std::string& covariance,
                                     bool scale_prior) const {
  GlobalSummary s;
  s.library = "Ceres " CERES_VERSION_STRING;
  s.linear_solver =
      "SPARSE_SCHUR, SuiteSparse, board poses eliminated, one residual block "
      "per view";
  s.shell_radius_mm = radius_;
  s.held_distortion = held_names_;
  s.corners_rejected = corners_rejected;
  s.exposures_skipped = skipped_exposures_;
  s.corner_residuals = 2 * corner_count_;
  s.parameters = summary_.num_effective_parameters;
  // Ceres' count less each view block's slack row (ViewCost).
  s.residuals = summary_.num_residuals - static_cast<int>(views_.size());
  s.iterations = static_cast<int>(summary_.iterations.size());
  s.solve_seconds = summary_.total_time_in_seconds;
  s.termination = summary_.message;
  s.covariance = covariance;
  s.log = solve_log_;
  if (!far_field_.empty()) s.far_field = FarFieldSummary();
  if (scale_prior) {
    GlobalSummary::PriorScale p;
    p.stated_position_sigma_mm = config_.position_sigma_mm;
    p.stated_axis_sigma_deg = config_.axis_sigma_deg;
    p.estimated_position_sigma_mm = estimated_position_sigma_mm_;
    p.estimated_axis_sigma_deg = estimated_axis_sigma_deg_;
    p.solve_position_sigma_mm = position_sigma_mm_;
    p.solve_axis_sigma_deg = axis_sigma_deg_;
    p.iterations = prior_scale_log_;
    s.shell_prior_scale = p;
  }
  return s;
}

}  // namespace global_internal
}  // namespace omma
