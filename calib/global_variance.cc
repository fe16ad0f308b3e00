// The shell prior's variance components (global_problem.h).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "calib/global_problem.h"

namespace omma {
namespace global_internal {

// Variance components (Foerstner): for each group k of residuals, whitened
// by the sigmas the solve uses, E[Omega_k] = s_k^2 r_k with Omega_k the
// sum of squares and r_k = n_k - tr(J_k C J_k^T) its redundancy share
// (C = (J^T J)^-1; the shares add up to residuals - parameters). The
// groups are the corners, the prior's centres (3 per eye) and its axes
// (2 per eye); s_k^2 estimates (true sigma / solve sigma)^2. The solution
// depends only on the weights' ratios, so the corners keep their a priori
// sigma and the prior's sigmas are multiplied by sqrt(s_k^2 / s_c^2); the
// estimated spread is the solve sigma times s_k. Weights are changed only
// when a factor differs from 1 by more than kPriorScaleTolerance, and are
// kept within [1/10, 10] times the stated spread.
bool GlobalProblem::EstimatePriorScale(const NormalInverse& inverse,
                                       int iteration) {
  constexpr double kPriorScaleTolerance = 0.1;
  if (!inverse.failure.empty() || prior_blocks_.empty()) return false;
  const PriorGroups groups = EvaluatePriorGroups(inverse);
  double omega_corners = 0.0;
  for (const ViewBlock& view : views_) {
    for (double r : ViewResiduals(view)) omega_corners += r * r;
  }
  const double parameters = inverse.offset.back();
  const double redundancy_corners =
      2.0 * corner_count_ - (parameters - groups.trace[0] - groups.trace[1]);
  const double redundancy_position = groups.count[0] - groups.trace[0];
  const double redundancy_axis = groups.count[1] - groups.trace[1];
  if (redundancy_corners <= 0 || redundancy_position <= 1 ||
      redundancy_axis <= 1) {
    return false;
  }
  const double s2_corners = omega_corners / redundancy_corners;
  const double s2_position = groups.omega[0] / redundancy_position;
  const double s2_axis = groups.omega[1] / redundancy_axis;
  // A singular or broken normal inverse gives no estimate: the stated
  // weights stay.
  if (!std::isfinite(s2_corners) || !(s2_corners > 0) ||
      !std::isfinite(s2_position) || !std::isfinite(s2_axis)) {
    return false;
  }
  estimated_position_sigma_mm_ = position_sigma_mm_ * std::sqrt(s2_position);
  estimated_axis_sigma_deg_ = axis_sigma_deg_ * std::sqrt(s2_axis);
  const double factor_position = std::sqrt(s2_position / s2_corners);
  const double factor_axis = std::sqrt(s2_axis / s2_corners);
  prior_scale_log_.push_back(
      {iteration + 1, position_sigma_mm_, axis_sigma_deg_, redundancy_position,
       redundancy_axis, s2_corners, s2_position, s2_axis});
  char text[200];
  std::snprintf(text, sizeof(text),
                "global: shell prior spread estimated %.3f mm, %.3f deg "
                "(stated %.3f mm, %.3f deg)",
                estimated_position_sigma_mm_, estimated_axis_sigma_deg_,
                config_.position_sigma_mm, config_.axis_sigma_deg);
  Report(text);
  if (std::abs(factor_position - 1.0) <= kPriorScaleTolerance &&
      std::abs(factor_axis - 1.0) <= kPriorScaleTolerance) {
    return false;
  }
  position_sigma_mm_ = std::clamp(position_sigma_mm_ * factor_position,
                                  0.1 * config_.position_sigma_mm,
                                  10 * config_.position_sigma_mm);
  axis_sigma_deg_ =
      std::clamp(axis_sigma_deg_ * factor_axis, 0.1 * config_.axis_sigma_deg,
                 10 * config_.axis_sigma_deg);
  AddShellPriors();
  return true;
}

// The prior's two groups (centres, axes): their sums of squares Omega_k,
// counts n_k and traces tr(J_k C J_k^T) at the current solution.
GlobalProblem::PriorGroups GlobalProblem::EvaluatePriorGroups(
    const NormalInverse& inverse) const {
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = inverse.blocks;
  evaluate.residual_blocks = prior_blocks_;
  evaluate.num_threads = options_.threads;
  std::vector<double> residuals;
  ceres::CRSMatrix jacobian;
  problem_->Evaluate(evaluate, nullptr, &residuals, nullptr, &jacobian);
  PriorGroups groups;
  for (int row = 0; row < jacobian.num_rows; ++row) {
    const int group = row % 5 < 3 ? 0 : 1;  // ShellPriorError's layout
    groups.omega[group] += residuals[row] * residuals[row];
    ++groups.count[group];
    double t = 0.0;
    for (int i = jacobian.rows[row]; i < jacobian.rows[row + 1]; ++i) {
      const int ci = jacobian.cols[i] - inverse.board_columns;
      for (int j = jacobian.rows[row]; j < jacobian.rows[row + 1]; ++j) {
        const int cj = jacobian.cols[j] - inverse.board_columns;
        if (ci >= 0 && cj >= 0) {
          t += jacobian.values[i] * jacobian.values[j] *
               inverse.Covariance(ci, cj);
        }
      }
    }
    groups.trace[group] += t;
  }
  return groups;
}

}  // namespace global_internal
}  // namespace omma
