// The staged solve of the global problem (global_problem.h; docs/
// calibration.md, "Staged solves"). OpenCV's rational terms k4, k5, k6
// start at zero, where their Jacobian columns are those of k1, k2, k3 up to
// terms of order r^8: over a narrow field the cost is flat along them to
// rounding and a free solve wanders down a long valley (opencv12 on the
// 19-eye unit: 318 iterations for 0.2 % of the cost, k1 = -27.8 against
// k4 = -27.6). So the first solve holds them; then they are released for
// a probe of kProbeIterations iterations, kept released when the probe
// converges or lowers the cost by at least kMinReleaseGain, and otherwise
// held at zero again from the probe's start, named in the summary.
#include <algorithm>
#include <cstdio>
#include <cstring>

#include "calib/global_problem.h"

namespace omma {
namespace global_internal {
namespace {

constexpr int kProbeIterations = 25;
constexpr double kMinReleaseGain = 0.01;  // of the held solve's cost

}  // namespace

void GlobalProblem::HoldStagedTerms() {
  held_indices_ = config_.FixedDistortionIndices();
  staged_indices_.clear();
  if (config_.fix_intrinsics) return;
  for (int k : config_.lens_model.RationalIndices()) {
    if (std::find(held_indices_.begin(), held_indices_.end(), k) ==
        held_indices_.end()) {
      staged_indices_.push_back(k);
    }
  }
  held_indices_.insert(held_indices_.end(), staged_indices_.begin(),
                       staged_indices_.end());
  std::sort(held_indices_.begin(), held_indices_.end());
}

void GlobalProblem::ApplyHeldTerms() {
  if (config_.fix_intrinsics) return;
  for (int id = 1; id <= layout_.EyeCount(); ++id) {
    if (!eye_observed_[id - 1]) continue;
    double* intrinsics = eyes_[id - 1].intrinsics.data();
    if (!held_indices_.empty()) {
      problem_->SetManifold(
          intrinsics, new ceres::SubsetManifold(
                          config_.lens_model.parameter_count(), held_indices_));
    } else if (problem_->HasManifold(intrinsics)) {
      problem_->SetManifold(intrinsics, nullptr);
    }
  }
}

GlobalProblem::ParameterSnapshot GlobalProblem::SaveParameters() const {
  ParameterSnapshot s;
  s.eyes = eyes_;
  s.boards = boards_;
  for (const FarFieldBlock& track : far_blocks_) {
    s.directions.emplace_back(track.direction, track.direction + 3);
  }
  std::copy(warp_, warp_ + 2, s.warp);
  s.radius = radius_;
  return s;
}

// Restores the values in place: Ceres holds the blocks' addresses.
void GlobalProblem::RestoreParameters(const ParameterSnapshot& s) {
  for (size_t i = 0; i < eyes_.size(); ++i) {
    eyes_[i].intrinsics = s.eyes[i].intrinsics;
    std::copy(s.eyes[i].q, s.eyes[i].q + 4, eyes_[i].q);
    std::copy(s.eyes[i].t, s.eyes[i].t + 3, eyes_[i].t);
  }
  for (size_t e = 0; e < boards_.size(); ++e) {
    std::copy(s.boards[e].pose, s.boards[e].pose + 7, boards_[e].pose);
  }
  for (size_t k = 0; k < far_blocks_.size(); ++k) {
    std::copy(s.directions[k].begin(), s.directions[k].end(),
              far_blocks_[k].direction);
  }
  std::copy(s.warp, s.warp + 2, warp_);
  radius_ = s.radius;
}

void GlobalProblem::ReleaseDeterminedTerms() {
  if (staged_indices_.empty()) return;
  std::string names;
  for (int k : staged_indices_) {
    names += (names.empty() ? "" : " ") +
             std::string(config_.lens_model.parameter_name(k));
  }
  const ParameterSnapshot held = SaveParameters();
  const double held_cost = summary_.final_cost;
  held_indices_ = config_.FixedDistortionIndices();
  ApplyHeldTerms();
  Report("global: releasing " + names + " (the rational terms)");
  // Not warm: a trust region as wide as a warm start's would put the first
  // steps far down the valley, where they are rejected one after another.
  const bool converged = Solve("rational terms released", /*warm=*/false,
                               /*coarse=*/false, kProbeIterations);
  const double gain = (held_cost - summary_.final_cost) / held_cost;
  if (converged || gain >= kMinReleaseGain) return;
  RestoreParameters(held);
  HoldStagedTerms();
  ApplyHeldTerms();
  for (int k : staged_indices_) {
    held_names_.push_back(config_.lens_model.parameter_name(k));
  }
  char text[240];
  std::snprintf(text, sizeof(text),
                "global: %s held at zero: releasing them lowered the cost by "
                "%.3f %% in %d iterations without converging (the views do "
                "not determine them)",
                names.c_str(), 100.0 * gain, kProbeIterations);
  Report(text);
}

}  // namespace global_internal
}  // namespace omma
