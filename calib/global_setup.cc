// The global problem's initialisation and blocks (global_problem.h): the
// start of every eye and board, the views' residual blocks, the far-field
// tracks, the shell prior and the gauge.
#include <ceres/product_manifold.h>
#include <ceres/sphere_manifold.h>

#include <map>
#include <opencv2/calib3d.hpp>
#include <stdexcept>

#include "calib/global_problem.h"
#include "calib/opencv_conversions.h"
#include "calib/views.h"
#include "model/parallel.h"

namespace omma {
namespace global_internal {
namespace {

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

}  // namespace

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
  SelectSolvedEyes();
  AddViews();
  AddFarFieldTracks();
  for (int id = 1; id <= layout_.EyeCount(); ++id) {
    if (!eye_observed_[id - 1]) continue;
    EyeParameters& eye = eyes_[id - 1];
    problem_->SetManifold(eye.q, new ceres::QuaternionManifold);
    if (config_.fix_intrinsics) {
      problem_->SetParameterBlockConstant(eye.intrinsics.data());
    }
  }
  ApplyHeldTerms();
  position_sigma_mm_ = config_.position_sigma_mm;
  axis_sigma_deg_ = config_.axis_sigma_deg;
  AddShellPriors();
  FixGauge();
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

// The eyes the problem solves: those whose views determine them
// (GlobalConfig::SupportProblem) and, with fixed intrinsics, that Zhang's
// method calibrated. An empty or gauge-free problem would reach Ceres
// undetermined, so both are errors here: without the shell prior the
// centre eye must be solved and every solved eye connected to it through
// shared board views (SeparateGroupsProblem).
void GlobalProblem::SelectSolvedEyes() {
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
  std::vector<int> solvable;
  for (int id = 1; id <= eye_count; ++id) {
    if (eye_observed_[id - 1]) solvable.push_back(id);
  }
  for (const auto& [id, reason] : config_.UnlinkedEyes(index_, solvable)) {
    eye_observed_[id - 1] = 0;
    support_problem_[id - 1] = reason;
  }
  if (std::count(eye_observed_.begin(), eye_observed_.end(), 1) == 0) {
    throw std::runtime_error(
        "global: no eye has " + std::to_string(config_.min_views_per_eye) +
        " views of >= " + std::to_string(config_.min_corners_per_exposure) +
        " corners in exposures with a board pose; nothing to solve");
  }
  if (config_.shell_prior) return;
  if (!eye_observed_[layout_.CentreEyeId() - 1]) {
    throw std::runtime_error(
        "global: variant no-shell-prior fixes the gauge by the centre eye " +
        std::to_string(layout_.CentreEyeId()) +
        ", which has too few corners to be solved");
  }
  const std::string separate =
      SeparateGroupsProblem(index_, solvable, layout_.CentreEyeId(),
                            config_.min_corners_per_exposure);
  if (!separate.empty()) throw std::runtime_error("global: " + separate);
}

// One residual block per view of a solved eye in an exposure with a board
// pose, its rows in the dataset's order.
void GlobalProblem::AddViews() {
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
}

// The gauge (global_ba.h): with the shell prior, the radius is held unless
// estimated; without it, the centre eye's pose defines the rig frame.
void GlobalProblem::FixGauge() {
  if (config_.shell_prior) {
    if (!config_.estimate_shell_radius &&
        problem_->HasParameterBlock(&radius_)) {
      problem_->SetParameterBlockConstant(&radius_);
    }
    return;
  }
  EyeParameters& centre = eyes_[layout_.CentreEyeId() - 1];
  if (eye_observed_[layout_.CentreEyeId() - 1]) {
    problem_->SetParameterBlockConstant(centre.q);
    problem_->SetParameterBlockConstant(centre.t);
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

}  // namespace global_internal
}  // namespace omma
