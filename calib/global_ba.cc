#include "calib/global_ba.h"

#include <ceres/ceres.h>
#include <ceres/product_manifold.h>
#include <ceres/sphere_manifold.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <optional>
#include <stdexcept>
#include <unordered_map>

#include "calib/cost_functions.h"
#include "calib/opencv_conversions.h"
#include "calib/views.h"
#include "model/eye_parameters.h"
#include "model/parallel.h"
#include "model/statistics.h"

namespace omma {
namespace {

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

// rig_from_board by PnP in the eye that sees the most corners, composed
// with that eye's initial pose; empty when no eye sees enough corners. The
// corners are undistorted through the eye's lens model (its Unproject) to
// the pixels of the pinhole with the same fx fy cx cy, so that PnP needs
// no distortion model of its own.
std::optional<Pose> InitialBoardPose(const ViewIndex& index, int exposure,
                                     const std::vector<EyeParameters>& eyes,
                                     LensModelId lens, int min_corners) {
  const View* best = nullptr;
  for (int eye = 1; eye <= static_cast<int>(eyes.size()); ++eye) {
    const View* view = index.Find(eye, exposure);
    if (view != nullptr && (best == nullptr || view->corner_ids.size() >
                                                   best->corner_ids.size())) {
      best = view;
    }
  }
  if (best == nullptr ||
      static_cast<int>(best->corner_ids.size()) < min_corners) {
    return std::nullopt;
  }
  const EyeParameters& eye = eyes[best->eye - 1];
  const EyeIntrinsics intrinsics(lens, eye.intrinsics);
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (size_t i = 0; i < best->corner_ids.size(); ++i) {
    const std::optional<Eigen::Vector3d> ray =
        intrinsics.Unproject(best->pixels[i]);
    if (!ray || !(ray->z() > 0)) continue;
    const Eigen::Vector3d p = index.board().CornerPoint(best->corner_ids[i]);
    object.emplace_back(p.x(), p.y(), p.z());
    image.emplace_back(intrinsics.fx() * ray->x() / ray->z() + intrinsics.cx(),
                       intrinsics.fy() * ray->y() / ray->z() + intrinsics.cy());
  }
  if (static_cast<int>(object.size()) < min_corners) return std::nullopt;
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(object, image, CameraMatrix(intrinsics),
                    cv::Mat::zeros(1, 5, CV_64F), rvec, tvec, false,
                    cv::SOLVEPNP_ITERATIVE)) {
    return std::nullopt;
  }
  // A degenerate view (e.g. every corner at one pixel) gives no pose.
  if (!cv::checkRange(rvec) || !cv::checkRange(tvec)) return std::nullopt;
  const Pose eye_from_board = PoseFromCv(rvec, tvec);
  return eye.EyeFromRig().Inverse() * eye_from_board;
}

class GlobalProblem {
 public:
  GlobalProblem(const Dataset& dataset, const GlobalConfig& config,
                const GlobalSolverOptions& options,
                const ProgressFunction& progress,
                const std::vector<FarFieldTrack>& far_field)
      : dataset_(dataset),
        config_(config),
        options_(options),
        progress_(progress),
        far_field_(far_field),
        layout_(dataset.manifest.shell, dataset.manifest.sensor),
        index_(dataset.board, dataset.observations, dataset.manifest.eyes) {}

  Calibration Run();

 private:
  void Report(const std::string& message) const {
    if (progress_) progress_(message);
  }
  void Initialise(Calibration& calibration);
  void BuildProblem();
  // `warm`: the problem starts at (or next to) a previous optimum, so the
  // trust region starts wide and Levenberg-Marquardt takes Gauss-Newton
  // steps from the first iteration. `coarse`: stop at a 1e3 times looser
  // function tolerance (a final warm solve follows).
  void Solve(const std::string& stage, bool warm, bool coarse);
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
  nlohmann::json FarFieldSummary() const;
  void CollectResults(Calibration& calibration);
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
  // 1.4826 x the upper median |component| of the views' whitened residuals
  // (UpperMadSigmaAboutZero; the outlier threshold depends on that median).
  static double RobustSigmaWhitened(
      const std::vector<std::vector<double>>& residuals);

  const Dataset& dataset_;
  const GlobalConfig& config_;
  const GlobalSolverOptions& options_;
  const ProgressFunction& progress_;
  const std::vector<FarFieldTrack>& far_field_;
  ShellLayout layout_;
  ViewIndex index_;

  std::vector<EyeParameters> eyes_;
  std::vector<BoardParameters> boards_;
  std::vector<char> eye_observed_;  // eye has residuals in the problem
  std::vector<char> zhang_failed_;  // fixed intrinsics unavailable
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
  nlohmann::json prior_scale_log_ = nlohmann::json::array();
  double estimated_position_sigma_mm_ = 0.0;
  double estimated_axis_sigma_deg_ = 0.0;
  ceres::Solver::Summary summary_;
  std::vector<std::string> solve_log_;
};

void GlobalProblem::Initialise(Calibration& calibration) {
  const int eye_count = layout_.EyeCount();
  eyes_.resize(eye_count);
  zhang_failed_.assign(eye_count, 0);
  ZhangPairsOptions zhang;
  zhang.lens_model = config_.lens_model;
  zhang.fixed_distortion = config_.fixed_distortion;
  zhang.min_markers_per_view = config_.min_markers_per_view;
  zhang.threads = options_.threads;
  std::vector<EyeZhangResult> initial(eye_count);
  if (config_.init_intrinsics_from_zhang) {
    zhang.Check();  // e.g. terms held that OpenCV cannot hold
    Report("global: initial intrinsics by Zhang's method per eye");
    ParallelFor(initial.size(), options_.threads, [&](size_t i) {
      initial[i] =
          CalibrateEyeZhang(index_, calibration.unit.eye(i + 1), zhang);
    });
  }
  for (int id = 1; id <= eye_count; ++id) {
    EyeParameters& eye = eyes_[id - 1];
    const bool from_zhang =
        config_.init_intrinsics_from_zhang && initial[id - 1].stats.calibrated;
    // Eyes left out of the problem keep this start, so that every eye of
    // the result has the lens model.
    EyeIntrinsics& start = calibration.unit.mutable_eye(id).intrinsics;
    start = from_zhang ? initial[id - 1].intrinsics
                       : start.WithoutDistortion(config_.lens_model);
    eye.intrinsics = start.parameters();
    // Fixed intrinsics are Zhang's: without them the eye is not solved.
    if (config_.fix_intrinsics && !from_zhang) zhang_failed_[id - 1] = 1;
    layout_.Eye(id).eye_from_rig.ToArrays(eye.q, eye.t);
  }
  radius_ = dataset_.manifest.shell.radius_mm;

  Report("global: initial board poses by PnP");
  boards_.resize(dataset_.manifest.exposures);
  for (int e = 0; e < dataset_.manifest.exposures; ++e) {
    const std::optional<Pose> pose = InitialBoardPose(
        index_, e, eyes_, config_.lens_model, config_.min_corners_per_exposure);
    if (!pose) {
      ++skipped_exposures_;
      continue;
    }
    boards_[e].used = true;
    pose->ToArrays(boards_[e].pose, boards_[e].pose + 4);
  }
}

void GlobalProblem::BuildProblem() {
  problem_ = std::make_unique<ceres::Problem>();
  const int eye_count = layout_.EyeCount();
  std::vector<char> posed(boards_.size(), 0);
  for (size_t e = 0; e < boards_.size(); ++e) posed[e] = boards_[e].used;
  eye_observed_.assign(eye_count, 0);
  support_problem_.assign(eye_count, "");
  for (int id = 1; id <= eye_count; ++id) {
    support_problem_[id - 1] = config_.SupportProblem(
        SupportOfEye(index_, id, posed, config_.min_corners_per_exposure));
    eye_observed_[id - 1] =
        support_problem_[id - 1].empty() && !zhang_failed_[id - 1];
  }
  // An empty or gauge-free problem would reach Ceres undetermined.
  if (std::count(eye_observed_.begin(), eye_observed_.end(), 1) == 0) {
    throw std::runtime_error(
        "global: no eye has " + std::to_string(config_.min_views_per_eye) +
        " views of >= " + std::to_string(config_.min_corners_per_exposure) +
        " corners in exposures with a board pose; nothing to solve");
  }
  if (!config_.shell_prior && !eye_observed_[layout_.CentreEyeId() - 1]) {
    throw std::runtime_error(
        "global: variant no-shell-prior fixes the gauge by the centre eye " +
        std::to_string(layout_.CentreEyeId()) +
        ", which has too few corners to be solved");
  }
  // The rows of each view, in the dataset's order within the view.
  std::map<std::pair<int, int>, std::vector<size_t>> rows_by_view;
  for (size_t i = 0; i < dataset_.observations.size(); ++i) {
    const Observation& o = dataset_.observations[i];
    if (!boards_[o.exposure].used || !eye_observed_[o.eye - 1]) continue;
    rows_by_view[{o.exposure, o.eye}].push_back(i);
  }
  views_.clear();
  corner_count_ = 0;
  for (auto& [key, rows] : rows_by_view) {
    AddView(key.second, key.first, std::move(rows));
  }
  AddFarFieldTracks();
  for (int id = 1; id <= eye_count; ++id) {
    if (!eye_observed_[id - 1]) continue;
    EyeParameters& eye = eyes_[id - 1];
    problem_->SetManifold(eye.q, new ceres::QuaternionManifold);
    if (config_.fix_intrinsics) {
      problem_->SetParameterBlockConstant(eye.intrinsics.data());
    } else if (!config_.fixed_distortion.empty()) {
      problem_->SetManifold(
          eye.intrinsics.data(),
          new ceres::SubsetManifold(config_.lens_model.parameter_count(),
                                    config_.FixedDistortionIndices()));
    }
  }
  position_sigma_mm_ = config_.position_sigma_mm;
  axis_sigma_deg_ = config_.axis_sigma_deg;
  AddShellPriors();
  if (config_.shell_prior) {
    if (!config_.estimate_shell_radius &&
        problem_->HasParameterBlock(&radius_)) {
      problem_->SetParameterBlockConstant(&radius_);
    }
  } else {
    // Gauge: the centre eye defines the rig frame.
    EyeParameters& centre = eyes_[layout_.CentreEyeId() - 1];
    if (eye_observed_[layout_.CentreEyeId() - 1]) {
      problem_->SetParameterBlockConstant(centre.q);
      problem_->SetParameterBlockConstant(centre.t);
    }
  }
  for (BoardParameters& b : boards_) {
    if (b.used && problem_->HasParameterBlock(b.pose)) {
      problem_->SetManifold(
          b.pose, new ceres::ProductManifold<ceres::QuaternionManifold,
                                             ceres::EuclideanManifold<3>>);
    }
  }
  if (!config_.estimate_board_warp && problem_->HasParameterBlock(warp_)) {
    problem_->SetParameterBlockConstant(warp_);
  }
}

// (Re)places every eye's shell prior with the current sigmas.
void GlobalProblem::AddShellPriors() {
  for (ceres::ResidualBlockId id : prior_blocks_) {
    problem_->RemoveResidualBlock(id);
  }
  prior_blocks_.clear();
  if (!config_.shell_prior) return;
  for (int id = 1; id <= layout_.EyeCount(); ++id) {
    if (!eye_observed_[id - 1]) continue;
    EyeParameters& eye = eyes_[id - 1];
    const NominalEye& nominal = layout_.Eye(id);
    const Eigen::Matrix3d rig_from_eye =
        nominal.eye_from_rig.RotationMatrix().transpose();
    prior_blocks_.push_back(problem_->AddResidualBlock(
        ShellPriorError::Create(nominal.axis, rig_from_eye.col(0),
                                rig_from_eye.col(1), position_sigma_mm_,
                                DegToRad(axis_sigma_deg_)),
        nullptr, eye.q, eye.t, &radius_));
  }
}

void GlobalProblem::Solve(const std::string& stage, bool warm, bool coarse) {
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_SCHUR;
  // Powell's dogleg takes about a third fewer iterations than
  // Levenberg-Marquardt along the narrow field's flat principal-point /
  // rotation valleys (12 against 16 on paper-default).
  solver.trust_region_strategy_type =
      options_.dogleg ? ceres::DOGLEG : ceres::LEVENBERG_MARQUARDT;
  solver.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  solver.num_threads = options_.threads;
  solver.max_num_iterations = options_.max_iterations;
  solver.function_tolerance =
      coarse ? 1e3 * options_.function_tolerance : options_.function_tolerance;
  solver.gradient_tolerance = options_.gradient_tolerance;
  solver.parameter_tolerance = options_.parameter_tolerance;
  solver.minimizer_progress_to_stdout = options_.verbose;
  if (warm) solver.initial_trust_region_radius = 1e12;
  // Board poses are eliminated first (Schur complement), then the eyes.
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
  solver.linear_solver_ordering = ordering;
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
  if (!summary_.IsSolutionUsable() ||
      summary_.termination_type != ceres::CONVERGENCE) {
    // summary_.iterations holds the start (iteration 0) and every step.
    const int steps = static_cast<int>(summary_.iterations.size()) - 1;
    const std::string reason =
        summary_.termination_type == ceres::NO_CONVERGENCE
            ? "the iteration limit (--max_iterations " +
                  std::to_string(solver.max_num_iterations) + ") was reached"
            : summary_.message;
    throw std::runtime_error(
        "global: the " + stage + " solve " +
        (summary_.IsSolutionUsable() ? "did not converge" : "failed") +
        " after " + std::to_string(std::max(steps, 0)) +
        " iterations: " + reason + " (try --max_iterations or check the data)");
  }
}

void GlobalProblem::AddView(int eye_id, int exposure,
                            std::vector<size_t> observations) {
  const Board& board = dataset_.board;
  std::vector<ViewCorner> corners;
  corners.reserve(observations.size());
  for (size_t row : observations) {
    const Observation& o = dataset_.observations[row];
    corners.push_back(
        {o.pixel, board.CornerPoint(board.CornerId(o.grid_row, o.grid_col))});
  }
  ViewCost* cost = CreateViewReprojectionCost(
      config_.lens_model, corners, board.width_mm(), board.height_mm(),
      options_.noise_sigma_px, options_.huber_sigmas);
  EyeParameters& eye = eyes_[eye_id - 1];
  const ceres::ResidualBlockId id =
      problem_->AddResidualBlock(cost, nullptr, eye.intrinsics.data(), eye.q,
                                 eye.t, boards_[exposure].pose, warp_);
  corner_count_ += static_cast<int>(observations.size());
  views_.push_back({eye_id, exposure, std::move(observations), id, cost});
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

void GlobalProblem::AddFarFieldTracks() {
  far_blocks_.clear();
  far_blocks_.resize(far_field_.size());
  for (size_t k = 0; k < far_field_.size(); ++k) {
    std::vector<const FarFieldView*> views;
    for (const FarFieldView& v : far_field_[k].views) {
      if (eye_observed_[v.eye - 1]) views.push_back(&v);
    }
    if (views.size() < 2) continue;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const FarFieldView* v : views) {
      const EyeParameters& eye = eyes_[v->eye - 1];
      const std::optional<Eigen::Vector3d> ray =
          EyeIntrinsics(config_.lens_model, eye.intrinsics).Unproject(v->pixel);
      if (ray) sum += eye.EyeFromRig().RotationMatrix().transpose() * *ray;
    }
    if (!(sum.norm() > 0.0)) continue;
    FarFieldBlock& track = far_blocks_[k];
    Eigen::Map<Eigen::Vector3d>(track.direction) = sum.normalized();
    for (const FarFieldView* v : views) {
      EyeParameters& eye = eyes_[v->eye - 1];
      ceres::LossFunction* loss =
          options_.huber_sigmas > 0.0
              ? new ceres::HuberLoss(options_.huber_sigmas)
              : nullptr;
      track.ids.push_back(problem_->AddResidualBlock(
          CreateFarFieldReprojectionError(config_.lens_model, v->pixel,
                                          v->sigma_px),
          loss, eye.intrinsics.data(), eye.q, track.direction));
      track.eyes.push_back(v->eye);
    }
    problem_->SetManifold(track.direction, new ceres::SphereManifold<3>);
  }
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

bool GlobalProblem::AddFarFieldInformation(const NormalInverse& columns,
                                           Eigen::MatrixXd& info) const {
  constexpr int kDirectionTangent = 2;
  std::unordered_map<const double*, int> first_column;
  for (size_t k = columns.board_blocks; k < columns.blocks.size(); ++k) {
    first_column[columns.blocks[k]] = columns.offset[k] - columns.board_columns;
  }
  std::vector<double*> parameters;
  for (const FarFieldBlock& track : far_blocks_) {
    if (track.ids.empty()) continue;
    // The track's rows: its eye columns (gathered) and its direction.
    std::vector<int> cols;
    std::vector<Eigen::MatrixXd> eye_rows;
    std::vector<std::vector<int>> row_cols;
    Eigen::MatrixXd direction_rows(2 * track.ids.size(), kDirectionTangent);
    for (size_t i = 0; i < track.ids.size(); ++i) {
      problem_->GetParameterBlocksForResidualBlock(track.ids[i], &parameters);
      double* jacobians[3] = {nullptr, nullptr, nullptr};
      std::vector<std::vector<double>> storage(3);
      std::vector<int> view_cols;
      for (int b = 0; b < 3; ++b) {
        const int size = problem_->ParameterBlockTangentSize(parameters[b]);
        const bool free = b == 2 || first_column.count(parameters[b]) > 0;
        if (!free) continue;
        storage[b].assign(2 * size, 0.0);
        jacobians[b] = storage[b].data();
        if (b < 2) {
          for (int c = 0; c < size; ++c) {
            view_cols.push_back(first_column.at(parameters[b]) + c);
          }
        }
      }
      double residual[2];
      if (!problem_->EvaluateResidualBlock(track.ids[i],
                                           /*apply_loss_function=*/true,
                                           nullptr, residual, jacobians)) {
        return false;
      }
      Eigen::MatrixXd rows(2, view_cols.size());
      int col = 0;
      for (int b = 0; b < 2; ++b) {
        if (jacobians[b] == nullptr) continue;
        const int size = static_cast<int>(storage[b].size() / 2);
        rows.middleCols(col, size) = Eigen::Map<
            const Eigen::Matrix<double, 2, Eigen::Dynamic, Eigen::RowMajor>>(
            jacobians[b], 2, size);
        col += size;
      }
      direction_rows.middleRows(2 * i, 2) = Eigen::Map<
          const Eigen::Matrix<double, 2, kDirectionTangent, Eigen::RowMajor>>(
          jacobians[2]);
      eye_rows.push_back(std::move(rows));
      row_cols.push_back(std::move(view_cols));
    }
    // Gather the columns the track touches, then its dense Schur term.
    for (const std::vector<int>& v : row_cols) {
      cols.insert(cols.end(), v.begin(), v.end());
    }
    std::sort(cols.begin(), cols.end());
    cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
    const int n = static_cast<int>(cols.size());
    Eigen::MatrixXd je = Eigen::MatrixXd::Zero(2 * track.ids.size(), n);
    for (size_t i = 0; i < eye_rows.size(); ++i) {
      for (size_t c = 0; c < row_cols[i].size(); ++c) {
        const int at = static_cast<int>(
            std::lower_bound(cols.begin(), cols.end(), row_cols[i][c]) -
            cols.begin());
        je.block(2 * i, at, 2, 1) = eye_rows[i].col(c);
      }
    }
    const Eigen::Matrix2d hdd = direction_rows.transpose() * direction_rows;
    const Eigen::MatrixXd hde = direction_rows.transpose() * je;
    const Eigen::MatrixXd term =
        je.transpose() * je - hde.transpose() * hdd.inverse() * hde;
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) info(cols[a], cols[b]) += term(a, b);
    }
  }
  return true;
}

nlohmann::json GlobalProblem::FarFieldSummary() const {
  int tracks = 0, views = 0;
  double squares = 0.0;
  for (const FarFieldBlock& track : far_blocks_) {
    if (track.ids.empty()) continue;
    ++tracks;
    views += static_cast<int>(track.ids.size());
    for (double r : FarFieldResiduals(track)) squares += r * r;
  }
  return {
      {"tracks_given", far_field_.size()},
      {"tracks_used", tracks},
      {"views_used", views},
      {"views_rejected", far_views_rejected_},
      {"rms_whitened", views > 0 ? std::sqrt(squares / (2.0 * views)) : 0.0}};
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

// The free parameter blocks in the normal matrix's column order (boards
// first, then every eye's intrinsics, rotation and position, the warp and
// the radius), their tangent offsets and where each eye's columns start.
void GlobalProblem::SetNormalColumns(NormalInverse& out) {
  std::vector<double*>& blocks = out.blocks;
  for (BoardParameters& b : boards_) {
    if (b.used && problem_->HasParameterBlock(b.pose)) blocks.push_back(b.pose);
  }
  out.board_blocks = blocks.size();
  out.eye_column.assign(layout_.EyeCount(), -1);
  out.eye_pose_column.assign(layout_.EyeCount(), -1);
  for (int id = 1; id <= layout_.EyeCount(); ++id) {
    if (!eye_observed_[id - 1]) continue;
    EyeParameters& eye = eyes_[id - 1];
    for (double* block : {eye.intrinsics.data(), eye.q, eye.t}) {
      if (!problem_->IsParameterBlockConstant(block)) blocks.push_back(block);
    }
  }
  for (double* block : {warp_, &radius_}) {
    if (problem_->HasParameterBlock(block) &&
        !problem_->IsParameterBlockConstant(block)) {
      blocks.push_back(block);
    }
  }
  out.offset.assign(blocks.size() + 1, 0);
  for (size_t k = 0; k < blocks.size(); ++k) {
    out.offset[k + 1] =
        out.offset[k] + problem_->ParameterBlockTangentSize(blocks[k]);
  }
  for (int id = 1; id <= layout_.EyeCount(); ++id) {
    if (!eye_observed_[id - 1]) continue;
    EyeParameters& eye = eyes_[id - 1];
    for (size_t k = out.board_blocks; k < blocks.size(); ++k) {
      if (blocks[k] == eye.intrinsics.data()) {
        out.eye_column[id - 1] = out.offset[k];
      }
      if (blocks[k] == eye.q) out.eye_pose_column[id - 1] = out.offset[k];
    }
  }
  out.board_columns = out.offset[out.board_blocks];
}

// The Schur complement over the board poses of the Gauss-Newton matrix
// H = J^T J of every residual block (views and priors, whitened, the
// per-corner loss applied as the solve sees it, tangent coordinates):
//   S = H_ee - sum over boards b of H_eb H_bb^-1 H_be,
// accumulated block by block from each residual block's own Jacobian: a
// board couples only the eyes that see it, so its correction is a small
// dense product over their columns.
std::optional<Eigen::MatrixXd> GlobalProblem::ReducedNormalMatrix(
    const NormalInverse& columns) const {
  constexpr int kBoardTangent = 6;  // every board pose: quaternion, t
  const int eye_columns = columns.offset.back() - columns.board_columns;
  std::unordered_map<const double*, size_t> block_index;
  for (size_t k = 0; k < columns.blocks.size(); ++k) {
    block_index[columns.blocks[k]] = k;
  }
  const size_t boards = columns.board_blocks;
  std::vector<Eigen::Matrix<double, 6, 6>> board_info(
      boards, Eigen::Matrix<double, 6, 6>::Zero());
  // H_be per board over all eye columns, and the columns each board touches.
  std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> board_eye(
      boards, Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, eye_columns));
  std::vector<std::vector<char>> touched(boards,
                                         std::vector<char>(eye_columns, 0));
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(eye_columns, eye_columns);

  std::vector<ceres::ResidualBlockId> residual_blocks;
  residual_blocks.reserve(views_.size() + prior_blocks_.size());
  for (const ViewBlock& view : views_) residual_blocks.push_back(view.id);
  residual_blocks.insert(residual_blocks.end(), prior_blocks_.begin(),
                         prior_blocks_.end());
  std::vector<double*> parameters;
  std::vector<double> jacobian_storage;
  std::vector<double*> jacobians;
  std::vector<double> residual;
  std::vector<int> eye_cols;  // the row's eye columns, gathered
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>
      eye_rows, board_rows;
  for (ceres::ResidualBlockId id : residual_blocks) {
    problem_->GetParameterBlocksForResidualBlock(id, &parameters);
    const int rows =
        problem_->GetCostFunctionForResidualBlock(id)->num_residuals();
    // Jacobians of the free blocks only (Ceres rejects constant ones).
    int storage = 0;
    for (double* block : parameters) {
      if (block_index.count(block)) {
        storage += rows * problem_->ParameterBlockTangentSize(block);
      }
    }
    jacobian_storage.assign(storage, 0.0);
    jacobians.assign(parameters.size(), nullptr);
    eye_cols.clear();
    int board = -1, used = 0;
    for (size_t k = 0; k < parameters.size(); ++k) {
      const auto found = block_index.find(parameters[k]);
      if (found == block_index.end()) continue;
      jacobians[k] = jacobian_storage.data() + used;
      const size_t index = found->second;
      const int size = columns.offset[index + 1] - columns.offset[index];
      used += rows * size;
      if (index < boards) {
        board = static_cast<int>(index);
      } else {
        for (int c = 0; c < size; ++c) {
          eye_cols.push_back(columns.offset[index] - columns.board_columns + c);
        }
      }
    }
    residual.resize(rows);
    if (!problem_->EvaluateResidualBlock(id, /*apply_loss_function=*/true,
                                         nullptr, residual.data(),
                                         jacobians.data())) {
      return std::nullopt;
    }
    // The row's Jacobian split into its eye part and its board part.
    const int m = static_cast<int>(eye_cols.size());
    eye_rows.setZero(rows, m);
    board_rows.setZero(rows, kBoardTangent);
    int eye_col = 0;
    for (size_t k = 0; k < parameters.size(); ++k) {
      if (jacobians[k] == nullptr) continue;
      const size_t index = block_index.at(parameters[k]);
      const int size = columns.offset[index + 1] - columns.offset[index];
      const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic,
                                           Eigen::Dynamic, Eigen::RowMajor>>
          j(jacobians[k], rows, size);
      if (index < boards) {
        board_rows = j;  // rows x kBoardTangent
      } else {
        eye_rows.middleCols(eye_col, size) = j;
        eye_col += size;
      }
    }
    const Eigen::MatrixXd eye_info = eye_rows.transpose() * eye_rows;
    for (int a = 0; a < m; ++a) {
      for (int b = 0; b < m; ++b) {
        info(eye_cols[a], eye_cols[b]) += eye_info(a, b);
      }
    }
    if (board < 0) continue;
    board_info[board] += board_rows.transpose() * board_rows;
    const Eigen::Matrix<double, 6, Eigen::Dynamic> coupling =
        board_rows.transpose() * eye_rows;
    for (int a = 0; a < m; ++a) {
      board_eye[board].col(eye_cols[a]) += coupling.col(a);
      touched[board][eye_cols[a]] = 1;
    }
  }
  if (!AddFarFieldInformation(columns, info)) return std::nullopt;
  for (size_t b = 0; b < boards; ++b) {
    std::vector<int> cols;
    for (int c = 0; c < eye_columns; ++c) {
      if (touched[b][c]) cols.push_back(c);
    }
    const int n = static_cast<int>(cols.size());
    Eigen::Matrix<double, 6, Eigen::Dynamic> coupling(6, n);
    for (int i = 0; i < n; ++i) coupling.col(i) = board_eye[b].col(cols[i]);
    const Eigen::MatrixXd correction =
        coupling.transpose() * board_info[b].inverse() * coupling;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) info(cols[i], cols[j]) -= correction(i, j);
    }
  }
  return info;
}

// Marginal covariance of every eye's parameters, Cov(eyes) = S^-1 with S
// the reduced normal matrix (ReducedNormalMatrix), computed after Jacobi
// scaling (D^-1 S D^-1 = L L^T, D = sqrt(diag S)) because the distortion
// columns differ from the focal columns by seven orders of magnitude.
// (ceres::Covariance's SPARSE_QR declares exactly those k3 columns rank
// deficient, hence this direct computation.) Then
//   Cov = D^-1 L^-T L^-1 D^-1 = X^T X,   X = L^-1 D^-1,
// with L^-1 by triangular solves over the trailing rows only (n^3 / 3
// flops beside the n^3 / 3 of the Cholesky factor, against 2 n^3 for the
// dense inverse), its column blocks solved side by side. The a posteriori
// variance factor is applied by the callers.
GlobalProblem::NormalInverse GlobalProblem::InvertNormalMatrix() {
  NormalInverse out;
  SetNormalColumns(out);
  const std::optional<Eigen::MatrixXd> reduced = ReducedNormalMatrix(out);
  if (!reduced) {
    out.failure =
        "not available: a residual cannot be evaluated at the solution";
    return out;
  }
  const Eigen::MatrixXd& info = *reduced;
  const int n = static_cast<int>(info.rows());
  const Eigen::VectorXd scale = info.diagonal().cwiseSqrt();
  const Eigen::LLT<Eigen::MatrixXd> llt(scale.cwiseInverse().asDiagonal() *
                                        info *
                                        scale.cwiseInverse().asDiagonal());
  if (llt.info() != Eigen::Success) {
    out.failure = "not available: the normal matrix is singular";
    return out;
  }
  const Eigen::MatrixXd lower = llt.matrixL();
  Eigen::MatrixXd& x = out.inverse_factor;
  x = Eigen::MatrixXd::Zero(n, n);
  constexpr int kBlockColumns = 32;
  const int column_blocks = (n + kBlockColumns - 1) / kBlockColumns;
  // ParallelFor hands out the blocks in turn, which balances their
  // shrinking trailing solves between the workers.
  ParallelFor(column_blocks, options_.threads, [&](size_t block) {
    const int first = static_cast<int>(block) * kBlockColumns;
    const int count = std::min(kBlockColumns, n - first);
    auto columns = x.block(first, first, n - first, count);
    columns.topRows(count).setIdentity();
    lower.bottomRightCorner(n - first, n - first)
        .triangularView<Eigen::Lower>()
        .solveInPlace(columns);
  });
  x = x * scale.cwiseInverse().asDiagonal();
  return out;
}

// Step 1: per eye, where its parameters sit among the inverse's tangent
// columns (model/eye_parameters.h order; -1: held constant), and the
// Jacobian of its parameters [intrinsics, w, c] with respect to its tangent
// coordinates [intrinsics, delta (3), t (3)]. ceres::QuaternionManifold's
// delta turns eye_from_rig into exp(2 delta) * R, a rotation vector
// phi = 2 delta in the eye frame, the perturbation of EyePoseJacobian.
std::vector<GlobalProblem::EyeCovarianceMap> GlobalProblem::EyeCovarianceMaps(
    const NormalInverse& inverse) const {
  const EyeParameterLayout layout(config_.lens_model);
  const int dimension = layout.dimension();
  const std::vector<int> fixed = config_.FixedDistortionIndices();
  std::vector<EyeCovarianceMap> maps(layout_.EyeCount());
  for (int id = 1; id <= layout_.EyeCount(); ++id) {
    if (!eye_observed_[id - 1]) continue;
    EyeCovarianceMap& map = maps[id - 1];
    map.columns.assign(dimension, -1);
    const int intrinsics = inverse.eye_column[id - 1];
    const int pose = inverse.eye_pose_column[id - 1];
    if (intrinsics >= 0) {
      // Terms held fixed (GlobalConfig::fixed_distortion) have no column.
      int column = intrinsics - inverse.board_columns;
      for (int k = 0; k < layout.intrinsic_count(); ++k) {
        if (std::find(fixed.begin(), fixed.end(), k) == fixed.end()) {
          map.columns[k] = column++;
        }
      }
    }
    if (pose >= 0) {
      for (int k = 0; k < 6; ++k) {
        map.columns[layout.rotation() + k] = pose - inverse.board_columns + k;
      }
    }
    map.to_eye_parameters = Eigen::MatrixXd::Identity(dimension, dimension);
    Eigen::Matrix<double, 6, 6> pose_jacobian =
        EyePoseJacobian(eyes_[id - 1].EyeFromRig());
    pose_jacobian.leftCols<3>() *= 2.0;
    map.to_eye_parameters.block<6, 6>(layout.rotation(), layout.rotation()) =
        pose_jacobian;
  }
  return maps;
}

// Step 2: Cov(eye a, eye b) in the eyes' parameters, row-major:
// variance_factor * J_a C_ab J_b^T.
std::vector<double> GlobalProblem::JointCovariance(const NormalInverse& inverse,
                                                   const EyeCovarianceMap& a,
                                                   const EyeCovarianceMap& b,
                                                   double variance_factor) {
  const int dimension = static_cast<int>(a.columns.size());
  Eigen::MatrixXd tangent = Eigen::MatrixXd::Zero(dimension, dimension);
  for (int i = 0; i < dimension; ++i) {
    for (int j = 0; j < dimension; ++j) {
      if (a.columns[i] >= 0 && b.columns[j] >= 0) {
        tangent(i, j) = inverse.Covariance(a.columns[i], b.columns[j]);
      }
    }
  }
  const Eigen::MatrixXd joint = variance_factor * a.to_eye_parameters *
                                tangent * b.to_eye_parameters.transpose();
  std::vector<double> row_major(static_cast<size_t>(dimension) * dimension);
  for (int i = 0; i < dimension; ++i) {
    for (int k = 0; k < dimension; ++k) {
      row_major[static_cast<size_t>(i) * dimension + k] = joint(i, k);
    }
  }
  return row_major;
}

// Step 3: an eye's uncertainty (its sigmas) from its own covariance.
EyeUncertainty GlobalProblem::UncertaintyFromCovariance(
    const EyeParameterLayout& layout, std::vector<double> covariance) {
  EyeUncertainty u;
  u.intrinsics.resize(layout.intrinsic_count());
  u.covariance = std::move(covariance);
  for (int i = 0; i < layout.intrinsic_count(); ++i) {
    u.intrinsics[i] = std::sqrt(u.Covariance(i, i));
  }
  for (int i = 0; i < 3; ++i) {
    u.rotation_rad[i] =
        std::sqrt(u.Covariance(layout.rotation() + i, layout.rotation() + i));
    u.position_mm[i] =
        std::sqrt(u.Covariance(layout.position() + i, layout.position() + i));
  }
  return u;
}

std::string GlobalProblem::ComputeUncertainties(Calibration& calibration,
                                                const NormalInverse& inverse) {
  if (!inverse.failure.empty()) return inverse.failure;
  // The corner residuals are whitened by the a priori sigma, so their mean
  // square estimates (sigma_true / sigma_a_priori)^2.
  const double variance_factor =
      std::pow(calibration.ReprojectionRms() / options_.noise_sigma_px, 2);
  const std::vector<EyeCovarianceMap> maps = EyeCovarianceMaps(inverse);
  const EyeParameterLayout layout(config_.lens_model);
  for (int id = 1; id <= layout_.EyeCount(); ++id) {
    if (!eye_observed_[id - 1]) continue;
    calibration.eyes[id - 1].uncertainty = UncertaintyFromCovariance(
        layout,
        JointCovariance(inverse, maps[id - 1], maps[id - 1], variance_factor));
  }
  // Step 4: the cross-covariances of every pair of solved eyes.
  calibration.cross_covariances.clear();
  for (const auto& [a, b] : layout_.UnitPairs()) {
    if (!eye_observed_[a - 1] || !eye_observed_[b - 1]) continue;
    calibration.cross_covariances.push_back(
        {a, b,
         JointCovariance(inverse, maps[a - 1], maps[b - 1], variance_factor)});
  }
  return "inverse Schur complement of J^T J over the board poses, scaled "
         "by the a posteriori variance factor " +
         std::to_string(variance_factor);
}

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
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = inverse.blocks;
  evaluate.residual_blocks = prior_blocks_;
  evaluate.num_threads = options_.threads;
  std::vector<double> residuals;
  ceres::CRSMatrix jacobian;
  problem_->Evaluate(evaluate, nullptr, &residuals, nullptr, &jacobian);
  double omega[2] = {0.0, 0.0}, trace[2] = {0.0, 0.0};
  int count[2] = {0, 0};
  for (int row = 0; row < jacobian.num_rows; ++row) {
    const int group = row % 5 < 3 ? 0 : 1;  // ShellPriorError's layout
    omega[group] += residuals[row] * residuals[row];
    ++count[group];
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
    trace[group] += t;
  }
  double omega_corners = 0.0;
  for (const ViewBlock& view : views_) {
    for (double r : ViewResiduals(view)) omega_corners += r * r;
  }
  const double parameters = inverse.offset.back();
  const double redundancy_corners =
      2.0 * corner_count_ - (parameters - trace[0] - trace[1]);
  const double redundancy_position = count[0] - trace[0];
  const double redundancy_axis = count[1] - trace[1];
  if (redundancy_corners <= 0 || redundancy_position <= 1 ||
      redundancy_axis <= 1) {
    return false;
  }
  const double s2_corners = omega_corners / redundancy_corners;
  const double s2_position = omega[0] / redundancy_position;
  const double s2_axis = omega[1] / redundancy_axis;
  estimated_position_sigma_mm_ = position_sigma_mm_ * std::sqrt(s2_position);
  estimated_axis_sigma_deg_ = axis_sigma_deg_ * std::sqrt(s2_axis);
  const double factor_position = std::sqrt(s2_position / s2_corners);
  const double factor_axis = std::sqrt(s2_axis / s2_corners);
  prior_scale_log_.push_back({{"iteration", iteration + 1},
                              {"solve_position_sigma_mm", position_sigma_mm_},
                              {"solve_axis_sigma_deg", axis_sigma_deg_},
                              {"redundancy_position", redundancy_position},
                              {"redundancy_axis", redundancy_axis},
                              {"s2_corners", s2_corners},
                              {"s2_position", s2_position},
                              {"s2_axis", s2_axis}});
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

// Far-field tracks from outside measure/far_field.h are checked as input.
void CheckFarFieldTracks(const std::vector<FarFieldTrack>& tracks,
                         int eye_count) {
  for (size_t k = 0; k < tracks.size(); ++k) {
    for (size_t i = 0; i < tracks[k].views.size(); ++i) {
      const FarFieldView& v = tracks[k].views[i];
      const std::string where = "far-field track " + std::to_string(k) +
                                ", view " + std::to_string(i) + ": ";
      if (v.eye < 1 || v.eye > eye_count) {
        throw std::invalid_argument(where + "eye " + std::to_string(v.eye) +
                                    " is not an eye of the unit (1.." +
                                    std::to_string(eye_count) + ")");
      }
      if (!v.pixel.allFinite() || !std::isfinite(v.sigma_px) ||
          !(v.sigma_px > 0.0)) {
        throw std::invalid_argument(
            where + "expected a finite pixel and a sigma_px > 0");
      }
    }
  }
}

}  // namespace

void GlobalConfig::Check() const {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(position_sigma_mm > 0, "position_sigma_mm must be > 0");
  require(axis_sigma_deg > 0, "axis_sigma_deg must be > 0");
  require(min_markers_per_view >= 1, "min_markers_per_view must be >= 1");
  require(min_corners_per_exposure >= 4,
          "min_corners_per_exposure must be >= 4");
  require(min_corners_per_eye >= 1, "min_corners_per_eye must be >= 1");
  require(min_views_per_eye >= 1, "min_views_per_eye must be >= 1");
  require(!(estimate_shell_radius && !shell_prior),
          "estimate_shell_radius needs the shell prior");
  require(prior_scale_iterations >= 1, "prior_scale_iterations must be >= 1");
  FixedDistortionIndices();  // throws on a name the model does not have
  require(fixed_distortion.empty() || !fix_intrinsics,
          "fixed_distortion does not apply with fix_intrinsics");
  require(!fix_intrinsics || init_intrinsics_from_zhang,
          "fix_intrinsics holds Zhang's intrinsics: set "
          "init_intrinsics_from_zhang");
}

std::string GlobalConfig::SupportProblem(const EyeSupport& support) const {
  if (support.corners < min_corners_per_eye) {
    return "only " + std::to_string(support.corners) +
           " corners in exposures with a board pose (needs " +
           std::to_string(min_corners_per_eye) + ")";
  }
  if (support.views < min_views_per_eye) {
    return "only " + std::to_string(support.views) +
           " views of >= " + std::to_string(min_corners_per_exposure) +
           " corners in exposures with a board pose (needs " +
           std::to_string(min_views_per_eye) +
           "; fewer do not separate its focal length from its pose)";
  }
  return "";
}

std::vector<int> GlobalConfig::FixedDistortionIndices() const {
  try {
    return lens_model.DistortionIndices(fixed_distortion);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("fixed_distortion: ") + e.what());
  }
}

std::string GlobalConfig::MethodName() const {
  if (!shell_prior) return "global/no-shell-prior";
  if (fix_intrinsics) return "global/fixed-intrinsics";
  return "global";
}

void GlobalSolverOptions::Check() const {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(noise_sigma_px > 0, "noise_sigma_px must be > 0");
  require(huber_sigmas >= 0, "huber_sigmas must be >= 0");
  require(outlier_sigmas > 0, "outlier_sigmas must be > 0");
  require(outlier_passes >= 0, "outlier_passes must be >= 0");
  require(max_iterations >= 1, "max_iterations must be >= 1");
  require(threads >= 1, "threads must be >= 1");
}

Calibration GlobalProblem::Run() {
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
  rejected_per_eye_.assign(layout_.EyeCount(), 0);
  Initialise(calibration);
  BuildProblem();
  // A coarse first solve, the outlier passes, and a final warm solve to the
  // full tolerance (which an outlier pass that rejected corners provides).
  Solve("initial", /*warm=*/false, /*coarse=*/true);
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
  // The shell prior's variance components: estimate, reweight, re-solve.
  std::optional<NormalInverse> inverse;
  const bool scale_prior = config_.shell_prior && config_.estimate_prior_scale;
  if (scale_prior) {
    for (int iteration = 0; iteration < config_.prior_scale_iterations;
         ++iteration) {
      inverse = InvertNormalMatrix();
      if (!EstimatePriorScale(*inverse, iteration)) break;
      Solve("prior scale " + std::to_string(iteration + 1), /*warm=*/true,
            /*coarse=*/false);
      inverse.reset();
    }
  }
  CollectResults(calibration);
  std::string covariance = "not computed";
  if (options_.covariance) {
    Report("global: covariance of every eye's parameters");
    if (!inverse) inverse = InvertNormalMatrix();
    covariance = ComputeUncertainties(calibration, *inverse);
  }
  nlohmann::json log = solve_log_;
  calibration.solver = {
      {"library", "Ceres " CERES_VERSION_STRING},
      {"linear_solver",
       "SPARSE_SCHUR, SuiteSparse, board poses eliminated, "
       "one residual block per view"},
      {"lens_model", config_.lens_model.name()},
      {"fixed_distortion", config_.fixed_distortion},
      {"shell_prior", config_.shell_prior},
      {"fix_intrinsics", config_.fix_intrinsics},
      {"board_warp_estimated", config_.estimate_board_warp},
      {"board_warp_mm", {warp_[0], warp_[1]}},
      {"shell_radius_mm", radius_},
      {"shell_radius_estimated", config_.estimate_shell_radius},
      {"position_sigma_mm", config_.position_sigma_mm},
      {"axis_sigma_deg", config_.axis_sigma_deg},
      {"noise_sigma_px", options_.noise_sigma_px},
      {"huber_scale_px", options_.huber_sigmas * options_.noise_sigma_px},
      {"outlier_threshold_sigmas", options_.outlier_sigmas},
      {"corners_rejected", rejected},
      {"exposures_skipped", skipped_exposures_},
      {"corner_residuals", 2 * corner_count_},
      {"parameters", summary_.num_effective_parameters},
      // Ceres' count less each view block's slack row (ViewCost).
      {"residuals", summary_.num_residuals - static_cast<int>(views_.size())},
      {"iterations", summary_.iterations.size()},
      {"solve_seconds", summary_.total_time_in_seconds},
      {"termination", summary_.message},
      {"covariance", covariance},
      {"log", log}};
  if (!far_field_.empty()) calibration.solver["far_field"] = FarFieldSummary();
  if (scale_prior) {
    calibration.solver["shell_prior_scale"] = {
        {"stated_position_sigma_mm", config_.position_sigma_mm},
        {"stated_axis_sigma_deg", config_.axis_sigma_deg},
        {"estimated_position_sigma_mm", estimated_position_sigma_mm_},
        {"estimated_axis_sigma_deg", estimated_axis_sigma_deg_},
        {"solve_position_sigma_mm", position_sigma_mm_},
        {"solve_axis_sigma_deg", axis_sigma_deg_},
        {"iterations", prior_scale_log_}};
  }
  return calibration;
}

Calibration CalibrateGlobal(const Dataset& dataset, const GlobalConfig& config,
                            const GlobalSolverOptions& options,
                            const ProgressFunction& progress,
                            const std::vector<FarFieldTrack>& far_field) {
  config.Check();
  options.Check();
  CheckFarFieldTracks(far_field, dataset.manifest.shell.EyeCount());
  GlobalProblem problem(dataset, config, options, progress, far_field);
  return problem.Run();
}

}  // namespace omma
