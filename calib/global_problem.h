// The global bundle adjustment's problem (calib/global_ba.h), internal to
// calib/: its parameter blocks and the class whose named steps live in
// global_setup.cc (initialisation and the problem's blocks),
// global_solve.cc (the solves and outlier passes), global_staging.cc (the
// staged lens terms), global_covariance.cc (the reduced normal matrix and
// the covariances), global_variance.cc (the shell prior's variance
// components) and global_results.cc (the calibration and its summary).
#ifndef OMMA_CALIB_GLOBAL_PROBLEM_H_
#define OMMA_CALIB_GLOBAL_PROBLEM_H_

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "calib/cost_functions.h"
#include "calib/global_ba.h"
#include "calib/views.h"
#include "model/calibration.h"
#include "model/dataset.h"
#include "model/far_field.h"
#include "model/shell_layout.h"

namespace omma {
namespace global_internal {

// Parameter blocks of one eye.
struct EyeParameters {
  EyeIntrinsics::Parameters intrinsics;  // the lens model's parameters
  double q[4];                           // eye_from_rig
  double t[3];
  Pose EyeFromRig() const { return Pose::FromArrays(q, t); }
};

struct BoardParameters {
  bool used = false;
  double pose[7];  // rig_from_board: quaternion (w, x, y, z), translation
};

// A far-field track in the problem: its direction and one residual block
// per view kept.
struct FarFieldBlock {
  double direction[3] = {0.0, 0.0, 1.0};  // unit, rig frame
  std::vector<int> eyes;
  std::vector<ceres::ResidualBlockId> ids;
};

// One view's residual block: the corners of an eye in an exposure.
struct ViewBlock {
  int eye = 0;
  int exposure = 0;
  std::vector<size_t> observations;  // indices into the dataset's rows
  ceres::ResidualBlockId id = nullptr;
  const ViewCost* cost = nullptr;  // owned by the problem
};

class GlobalProblem {
 public:
  GlobalProblem(const Dataset& dataset, const GlobalConfig& config,
                const GlobalSolverOptions& options,
                const ProgressFunction& progress,
                const std::vector<FarFieldTrack>& far_field,
                const std::optional<FarFieldSource>& far_source)
      : dataset_(dataset),
        config_(config),
        options_(options),
        progress_(progress),
        far_field_(far_field),
        far_source_(far_source),
        layout_(dataset.manifest.shell, dataset.manifest.sensor),
        index_(dataset.board, dataset.observations, dataset.manifest.eyes) {}

  Calibration Run();

 private:
  void Report(const std::string& message) const {
    if (progress_) progress_(message);
  }
  void Initialise(Calibration& calibration);
  void BuildProblem();
  void SelectSolvedEyes();
  void AddViews();
  void FixGauge();
  // The calibration's frame and kind before any solve.
  Calibration EmptyCalibration() const;
  // `warm`: the problem starts at (or next to) a previous optimum, so the
  // trust region starts wide and Levenberg-Marquardt takes Gauss-Newton
  // steps from the first iteration. `coarse`: stop at a 1e3 times looser
  // function tolerance (a final warm solve follows). `max_iterations` (0:
  // the options') given, a solve that reaches it returns false instead of
  // throwing (a probe); otherwise it throws unless it converged.
  bool Solve(const std::string& stage, bool warm, bool coarse,
             int max_iterations = 0);
  [[noreturn]] void ThrowUnconverged(const std::string& stage,
                                     int max_iterations) const;
  std::shared_ptr<ceres::ParameterBlockOrdering> EliminationOrdering();
  int OutlierPasses();
  // Adds the residual block of `observations` (one view) to the problem.
  void AddView(int eye, int exposure, std::vector<size_t> observations);
  // The whitened corner residuals of a view without the loss (2 per corner).
  std::vector<double> ViewResiduals(const ViewBlock& view) const;
  int RejectOutliers();
  // One direction block per far-field track with two or more views of
  // solved eyes, started at the mean of the views' rays.
  void AddFarFieldTracks();
  // The whitened residuals (2 per view, no loss) of a track's blocks.
  std::vector<double> FarFieldResiduals(const FarFieldBlock& track) const;
  // As RejectOutliers, per far-field view; a track left with one view
  // leaves the problem. Returns the views rejected.
  int RejectFarFieldOutliers();
  GlobalSummary::FarField FarFieldSummary() const;
  void CollectResults(Calibration& calibration);
  // The record's summary of the finished solve (global_results.cc).
  GlobalSummary Summary(int corners_rejected, const std::string& covariance,
                        bool scale_prior) const;
  // The staged solve (global_staging.cc): the model's higher terms
  // (LensModelId's staged terms: rational and thin prism) are held at zero
  // for the first solve; afterwards each is released only when the views
  // determine it, and the others stay held and are named in the summary.
  void HoldStagedTerms();
  void ReleaseDeterminedTerms();
  // Sets every eye's intrinsics manifold for the terms held now.
  void ApplyHeldTerms();
  // Every parameter block's values, to return to after a probe.
  struct ParameterSnapshot {
    std::vector<EyeParameters> eyes;
    std::vector<BoardParameters> boards;
    std::vector<std::vector<double>> directions;
    double warp[2] = {0.0, 0.0};
    double radius = 0.0;
  };
  ParameterSnapshot SaveParameters() const;
  void RestoreParameters(const ParameterSnapshot& snapshot);
  // The inverse of the Schur complement over the board poses of the
  // Gauss-Newton matrix J^T J (whitened residuals, loss applied) at the
  // current solution, in the tangent coordinates of the free eye, warp and
  // radius blocks; empty (with the reason) when singular.
  struct NormalInverse {
    std::vector<double*> blocks;  // boards first, then eyes, warp, radius
    size_t board_blocks = 0;
    std::vector<int> offset;      // tangent column of each block
    std::vector<int> eye_column;  // first intrinsics column, -1: none
    std::vector<int> eye_pose_column;
    int board_columns = 0;
    // The covariance of the eye columns (numbered from board_columns) is
    // C = X^T X with X lower triangular (X = L^-1 D^-1, see
    // InvertNormalMatrix), so that one entry costs a dot product and no
    // dense n x n inverse is formed.
    Eigen::MatrixXd inverse_factor;
    double Covariance(int i, int j) const {
      const int first = std::max(i, j);
      const int rows = static_cast<int>(inverse_factor.rows()) - first;
      return inverse_factor.col(i).tail(rows).dot(
          inverse_factor.col(j).tail(rows));
    }
    std::string failure;
  };
  NormalInverse InvertNormalMatrix();
  void SetNormalColumns(NormalInverse& out);
  // Empty when a residual cannot be evaluated at the solution.
  std::optional<Eigen::MatrixXd> ReducedNormalMatrix(
      const NormalInverse& columns) const;
  struct SplitJacobian;
  // False when the block cannot be evaluated.
  bool EvaluateSplitJacobian(
      ceres::ResidualBlockId id, const NormalInverse& columns,
      const std::unordered_map<const double*, size_t>& block_index,
      SplitJacobian& out) const;
  // Per board: H_bb, H_be over every eye column and the columns it
  // touches; Eliminate subtracts H_eb H_bb^-1 H_be from the eyes' matrix.
  class BoardCoupling {
   public:
    BoardCoupling(size_t boards, int eye_columns);
    void Add(const SplitJacobian& jacobian);
    void Eliminate(Eigen::MatrixXd& info) const;

   private:
    int eye_columns_;
    std::vector<Eigen::Matrix<double, 6, 6>> board_info_;
    std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> board_eye_;
    std::vector<std::vector<char>> touched_;
  };
  // Adds the far-field tracks' part of the reduced normal matrix, their
  // directions eliminated: per track, J_e^T J_e - J_e^T J_d (J_d^T J_d)^-1
  // J_d^T J_e over the eye columns it touches. False when a residual
  // cannot be evaluated.
  bool AddFarFieldInformation(const NormalInverse& columns,
                              Eigen::MatrixXd& info) const;
  // Every eye's uncertainty and the cross-covariances from the inverse, in
  // named steps (EyeCovarianceMaps, JointCovariance,
  // UncertaintyFromCovariance). Returns how the covariance was obtained, or
  // why it is not available.
  std::string ComputeUncertainties(Calibration& calibration,
                                   const NormalInverse& inverse);
  struct EyeCovarianceMap {
    std::vector<int> columns;           // per eye parameter; -1: constant
    Eigen::MatrixXd to_eye_parameters;  // d(eye parameters) / d(tangent)
  };
  std::vector<EyeCovarianceMap> EyeCovarianceMaps(
      const NormalInverse& inverse) const;
  static std::vector<double> JointCovariance(const NormalInverse& inverse,
                                             const EyeCovarianceMap& a,
                                             const EyeCovarianceMap& b,
                                             double variance_factor);
  static EyeUncertainty UncertaintyFromCovariance(
      const EyeParameterLayout& layout, std::vector<double> covariance);
  void AddShellPriors();
  // One variance-component step (docs/calibration.md); returns false when
  // the prior's weights did not change.
  bool EstimatePriorScale(const NormalInverse& inverse, int iteration);
  struct PriorGroups {
    double omega[2] = {0.0, 0.0};
    double trace[2] = {0.0, 0.0};
    int count[2] = {0, 0};
  };
  PriorGroups EvaluatePriorGroups(const NormalInverse& inverse) const;
  std::optional<NormalInverse> ScalePrior();
  // 1.4826 x the upper median |component| of the views' whitened residuals
  // (UpperMadSigmaAboutZero; the outlier threshold depends on that median).
  static double RobustSigmaWhitened(
      const std::vector<std::vector<double>>& residuals);

  const Dataset& dataset_;
  const GlobalConfig& config_;
  const GlobalSolverOptions& options_;
  const ProgressFunction& progress_;
  const std::vector<FarFieldTrack>& far_field_;
  std::optional<FarFieldSource> far_source_;
  ShellLayout layout_;
  ViewIndex index_;

  std::vector<EyeParameters> eyes_;
  std::vector<BoardParameters> boards_;
  std::vector<char> eye_observed_;  // eye has residuals in the problem
  std::vector<char> zhang_failed_;  // fixed intrinsics unavailable
  // The intrinsics held at their start: GlobalConfig::fixed_distortion
  // and the staged terms not (yet) released, sorted.
  std::vector<int> held_indices_;
  std::vector<int> staged_indices_;      // the model's rational terms, if free
  std::vector<std::string> held_names_;  // the staged ones the solve kept
  // Why an eye's views cannot determine it (GlobalConfig::SupportProblem).
  std::vector<std::string> support_problem_;
  std::vector<int> rejected_per_eye_;
  double warp_[2] = {0.0, 0.0};
  double radius_ = 0.0;
  int skipped_exposures_ = 0;
  std::unique_ptr<ceres::Problem> problem_;
  std::vector<ViewBlock> views_;
  int corner_count_ = 0;  // corners in views_
  // Sized once (the directions' addresses are Ceres' parameter blocks).
  std::vector<FarFieldBlock> far_blocks_;
  int far_views_rejected_ = 0;
  std::vector<ceres::ResidualBlockId> prior_blocks_;
  // The shell prior's sigmas as the solve uses them (the stated ones,
  // rescaled by the variance components), and the estimated spread.
  double position_sigma_mm_ = 0.0;
  double axis_sigma_deg_ = 0.0;
  std::vector<GlobalSummary::PriorScaleStep> prior_scale_log_;
  double estimated_position_sigma_mm_ = 0.0;
  double estimated_axis_sigma_deg_ = 0.0;
  ceres::Solver::Summary summary_;
  std::vector<std::string> solve_log_;
};

}  // namespace global_internal
}  // namespace omma

#endif  // OMMA_CALIB_GLOBAL_PROBLEM_H_
