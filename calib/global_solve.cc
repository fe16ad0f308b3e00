// The global problem's solves (global_problem.h): the Ceres solve and its
// checked summary, the stages of Run, and the outlier passes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "calib/global_problem.h"
#include "model/statistics.h"

namespace omma {
namespace global_internal {

// Board poses (and far-field directions) are eliminated first by the
// Schur complement, then the eyes, the warp and the radius.
std::shared_ptr<ceres::ParameterBlockOrdering>
GlobalProblem::EliminationOrdering() {
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (BoardParameters& b : boards_) {
    if (!b.used || !problem_->HasParameterBlock(b.pose)) continue;
    ordering->AddElementToGroup(b.pose, 0);
  }
  for (FarFieldBlock& track : far_blocks_) {
    if (problem_->HasParameterBlock(track.direction)) {
      ordering->AddElementToGroup(track.direction, 0);
    }
  }
  for (EyeParameters& eye : eyes_) {
    if (!problem_->HasParameterBlock(eye.q)) continue;
    ordering->AddElementToGroup(eye.intrinsics.data(), 1);
    ordering->AddElementToGroup(eye.q, 1);
    ordering->AddElementToGroup(eye.t, 1);
  }
  if (problem_->HasParameterBlock(warp_)) ordering->AddElementToGroup(warp_, 1);
  if (problem_->HasParameterBlock(&radius_)) {
    ordering->AddElementToGroup(&radius_, 1);
  }
  return ordering;
}

bool GlobalProblem::Solve(const std::string& stage, bool warm, bool coarse,
                          int max_iterations) {
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_SCHUR;
  // Powell's dogleg takes about a third fewer iterations than
  // Levenberg-Marquardt along the narrow field's flat principal-point /
  // rotation valleys (12 against 16 on paper-default).
  solver.trust_region_strategy_type =
      options_.dogleg ? ceres::DOGLEG : ceres::LEVENBERG_MARQUARDT;
  solver.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  solver.num_threads = options_.threads;
  solver.max_num_iterations =
      max_iterations > 0 ? max_iterations : options_.max_iterations;
  solver.function_tolerance =
      coarse ? 1e3 * options_.function_tolerance : options_.function_tolerance;
  solver.gradient_tolerance = options_.gradient_tolerance;
  solver.parameter_tolerance = options_.parameter_tolerance;
  solver.minimizer_progress_to_stdout = options_.verbose;
  if (warm) solver.initial_trust_region_radius = 1e12;
  solver.linear_solver_ordering = EliminationOrdering();
  std::string why;
  if (!solver.IsValid(&why)) throw std::runtime_error("global: " + why);
  Report("global: solving (" + stage + ", " + std::to_string(corner_count_) +
         " corners)");
  ceres::Solve(solver, problem_.get(), &summary_);
  char timing[160];
  std::snprintf(timing, sizeof(timing),
                " [%.2f s: jacobians %.2f s, residuals %.2f s, linear "
                "solver %.2f s]",
                summary_.total_time_in_seconds,
                summary_.jacobian_evaluation_time_in_seconds,
                summary_.residual_evaluation_time_in_seconds,
                summary_.linear_solver_time_in_seconds);
  solve_log_.push_back(stage + ": " + summary_.BriefReport() + timing);
  const bool converged = summary_.IsSolutionUsable() &&
                         summary_.termination_type == ceres::CONVERGENCE;
  if (!converged && (max_iterations == 0 || !summary_.IsSolutionUsable())) {
    ThrowUnconverged(stage, solver.max_num_iterations);
  }
  return converged;
}

void GlobalProblem::ThrowUnconverged(const std::string& stage,
                                     int max_iterations) const {
  // summary_.iterations holds the start (iteration 0) and every step.
  const int steps = static_cast<int>(summary_.iterations.size()) - 1;
  const std::string reason = summary_.termination_type == ceres::NO_CONVERGENCE
                                 ? "the iteration limit (--max_iterations " +
                                       std::to_string(max_iterations) +
                                       ") was reached"
                                 : summary_.message;
  throw std::runtime_error(
      "global: the " + stage + " solve " +
      (summary_.IsSolutionUsable() ? "did not converge" : "failed") +
      " after " + std::to_string(std::max(steps, 0)) +
      " iterations: " + reason + " (try --max_iterations or check the data)");
}

Calibration GlobalProblem::Run() {
  Calibration calibration = EmptyCalibration();
  rejected_per_eye_.assign(layout_.EyeCount(), 0);
  Initialise(calibration);
  HoldStagedTerms();
  BuildProblem();
  // A coarse first solve (the staged terms held), the staged terms the
  // views determine released, the outlier passes, and a final warm solve
  // to the full tolerance (which an outlier pass that rejected corners
  // provides).
  Solve("initial", /*warm=*/false, /*coarse=*/true);
  ReleaseDeterminedTerms();
  const int rejected = OutlierPasses();
  const bool scale_prior = config_.shell_prior && config_.estimate_prior_scale;
  std::optional<NormalInverse> inverse;
  if (scale_prior) inverse = ScalePrior();
  CollectResults(calibration);
  std::string covariance = "not computed";
  if (options_.covariance) {
    Report("global: covariance of every eye's parameters");
    if (!inverse) inverse = InvertNormalMatrix();
    covariance = ComputeUncertainties(calibration, *inverse);
  }
  calibration.record = {
      "global", kGlobalTriangulation, GlobalOptionsToJson({config_, options_}),
      GlobalSummaryToJson(Summary(rejected, covariance, scale_prior)), ""};
  return calibration;
}

// Solve, reject the outliers, solve again (options_.outlier_passes times,
// or until a pass rejects nothing); returns the corners rejected.
int GlobalProblem::OutlierPasses() {
  int rejected = 0;
  bool polished = false;
  for (int pass = 0; pass < options_.outlier_passes; ++pass) {
    const int now = RejectOutliers();
    const int far_now = RejectFarFieldOutliers();
    rejected += now;
    Report("global: rejected " + std::to_string(now) + " outlier corners" +
           (far_field_.empty()
                ? std::string()
                : " and " + std::to_string(far_now) + " far-field views"));
    if (now + far_now == 0) break;
    Solve("after outlier pass " + std::to_string(pass + 1), /*warm=*/true,
          /*coarse=*/false);
    polished = true;
  }
  if (!polished) Solve("final", /*warm=*/true, /*coarse=*/false);
  return rejected;
}

// The shell prior's variance components: estimate, reweight, re-solve, at
// most prior_scale_iterations times. Returns the inverse at the last
// solution when no re-solve followed it (it serves the covariance), else
// nothing.
std::optional<GlobalProblem::NormalInverse> GlobalProblem::ScalePrior() {
  for (int iteration = 0; iteration < config_.prior_scale_iterations;
       ++iteration) {
    NormalInverse inverse = InvertNormalMatrix();
    if (!EstimatePriorScale(inverse, iteration)) return inverse;
    Solve("prior scale " + std::to_string(iteration + 1), /*warm=*/true,
          /*coarse=*/false);
  }
  return std::nullopt;
}

std::vector<double> GlobalProblem::ViewResiduals(const ViewBlock& view) const {
  const EyeParameters& eye = eyes_[view.eye - 1];
  const double* parameters[5] = {eye.intrinsics.data(), eye.q, eye.t,
                                 boards_[view.exposure].pose, warp_};
  std::vector<double> r(2 * view.observations.size(), 0.0);
  // Called after a solve only, whose accepted steps evaluate every block.
  if (!view.cost->Residuals(parameters, r.data())) {
    throw std::logic_error("global: a corner of eye " +
                           std::to_string(view.eye) + " in exposure " +
                           std::to_string(view.exposure) +
                           " does not project at the solution");
  }
  return r;
}

std::vector<double> GlobalProblem::FarFieldResiduals(
    const FarFieldBlock& track) const {
  std::vector<double> r(2 * track.ids.size(), 0.0);
  for (size_t i = 0; i < track.ids.size(); ++i) {
    if (!problem_->EvaluateResidualBlock(track.ids[i],
                                         /*apply_loss_function=*/false, nullptr,
                                         r.data() + 2 * i, nullptr)) {
      throw std::logic_error("global: a far-field view of eye " +
                             std::to_string(track.eyes[i]) +
                             " does not project at the solution");
    }
  }
  return r;
}

double GlobalProblem::RobustSigmaWhitened(
    const std::vector<std::vector<double>>& residuals) {
  std::vector<double> components;
  for (const std::vector<double>& view : residuals) {
    components.insert(components.end(), view.begin(), view.end());
  }
  return UpperMadSigmaAboutZero(components);
}

// Corners beyond the threshold leave their view's block, which is rebuilt
// from the corners kept (or removed with none left). The spread is the larger
// of the measured one (1.4826 MAD) and the stated corner noise (1 in whitened
// units): residuals far below the stated noise (noise-free data, or a detector
// better than stated) would otherwise put the threshold among good corners that
// the coarse solve has not yet converged everywhere.
int GlobalProblem::RejectOutliers() {
  std::vector<std::vector<double>> residuals;
  residuals.reserve(views_.size());
  for (const ViewBlock& view : views_) residuals.push_back(ViewResiduals(view));
  const double threshold =
      options_.outlier_sigmas * std::max(1.0, RobustSigmaWhitened(residuals));
  std::vector<ViewBlock> views = std::move(views_);
  views_.clear();
  corner_count_ = 0;
  int rejected = 0;
  for (size_t v = 0; v < views.size(); ++v) {
    ViewBlock& view = views[v];
    const std::vector<double>& r = residuals[v];
    std::vector<size_t> kept;
    for (size_t i = 0; i < view.observations.size(); ++i) {
      if (std::hypot(r[2 * i], r[2 * i + 1]) <= threshold) {
        kept.push_back(view.observations[i]);
      }
    }
    const int dropped =
        static_cast<int>(view.observations.size() - kept.size());
    if (dropped == 0) {
      corner_count_ += static_cast<int>(kept.size());
      views_.push_back(std::move(view));
      continue;
    }
    rejected += dropped;
    rejected_per_eye_[view.eye - 1] += dropped;
    problem_->RemoveResidualBlock(view.id);
    if (!kept.empty()) AddView(view.eye, view.exposure, std::move(kept));
  }
  return rejected;
}

int GlobalProblem::RejectFarFieldOutliers() {
  std::vector<std::vector<double>> residuals;
  for (const FarFieldBlock& track : far_blocks_) {
    residuals.push_back(FarFieldResiduals(track));
  }
  if (residuals.empty()) return 0;
  const double threshold =
      options_.outlier_sigmas * std::max(1.0, RobustSigmaWhitened(residuals));
  int rejected = 0;
  for (size_t k = 0; k < far_blocks_.size(); ++k) {
    FarFieldBlock& track = far_blocks_[k];
    const std::vector<double>& r = residuals[k];
    std::vector<ceres::ResidualBlockId> ids;
    std::vector<int> eyes;
    for (size_t i = 0; i < track.ids.size(); ++i) {
      if (std::hypot(r[2 * i], r[2 * i + 1]) <= threshold) {
        ids.push_back(track.ids[i]);
        eyes.push_back(track.eyes[i]);
      } else {
        problem_->RemoveResidualBlock(track.ids[i]);
        ++rejected;
      }
    }
    if (ids.size() == 1) {  // a direction seen once constrains nothing
      problem_->RemoveResidualBlock(ids[0]);
      ids.clear();
      eyes.clear();
    }
    if (ids.empty() && problem_->HasParameterBlock(track.direction)) {
      problem_->RemoveParameterBlock(track.direction);
    }
    track.ids = std::move(ids);
    track.eyes = std::move(eyes);
  }
  far_views_rejected_ += rejected;
  return rejected;
}

}  // namespace global_internal
}  // namespace omma
