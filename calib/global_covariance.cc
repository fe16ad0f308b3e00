// The global problem's covariance (global_problem.h): the reduced normal
// matrix (board poses and far-field directions eliminated), its inverse,
// and every eye's covariance and cross-covariances from it.
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "calib/global_problem.h"
#include "model/eye_parameters.h"
#include "model/parallel.h"

namespace omma {
namespace global_internal {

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

// One residual block's Jacobian over the free blocks (Ceres rejects
// constant ones), split into its eye part (rows x eye_cols.size(), the
// eye columns it touches, gathered) and its board part (rows x 6; board
// is the board's index among the normal matrix's blocks, -1: none).
struct GlobalProblem::SplitJacobian {
  std::vector<int> eye_cols;
  int board = -1;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>
      eye_rows, board_rows;
  // Scratch kept between blocks.
  std::vector<double*> parameters;
  std::vector<double> jacobian_storage;
  std::vector<double*> jacobians;
  std::vector<double> residual;
};

bool GlobalProblem::EvaluateSplitJacobian(
    ceres::ResidualBlockId id, const NormalInverse& columns,
    const std::unordered_map<const double*, size_t>& block_index,
    SplitJacobian& out) const {
  constexpr int kBoardTangent = 6;  // every board pose: quaternion, t
  const size_t boards = columns.board_blocks;
  std::vector<double*>& parameters = out.parameters;
  problem_->GetParameterBlocksForResidualBlock(id, &parameters);
  const int rows =
      problem_->GetCostFunctionForResidualBlock(id)->num_residuals();
  int storage = 0;
  for (double* block : parameters) {
    if (block_index.count(block)) {
      storage += rows * problem_->ParameterBlockTangentSize(block);
    }
  }
  out.jacobian_storage.assign(storage, 0.0);
  out.jacobians.assign(parameters.size(), nullptr);
  out.eye_cols.clear();
  out.board = -1;
  int used = 0;
  for (size_t k = 0; k < parameters.size(); ++k) {
    const auto found = block_index.find(parameters[k]);
    if (found == block_index.end()) continue;
    out.jacobians[k] = out.jacobian_storage.data() + used;
    const size_t index = found->second;
    const int size = columns.offset[index + 1] - columns.offset[index];
    used += rows * size;
    if (index < boards) {
      out.board = static_cast<int>(index);
    } else {
      for (int c = 0; c < size; ++c) {
        out.eye_cols.push_back(columns.offset[index] - columns.board_columns +
                               c);
      }
    }
  }
  out.residual.resize(rows);
  if (!problem_->EvaluateResidualBlock(id, /*apply_loss_function=*/true,
                                       nullptr, out.residual.data(),
                                       out.jacobians.data())) {
    return false;
  }
  out.eye_rows.setZero(rows, static_cast<int>(out.eye_cols.size()));
  out.board_rows.setZero(rows, kBoardTangent);
  int eye_col = 0;
  for (size_t k = 0; k < parameters.size(); ++k) {
    if (out.jacobians[k] == nullptr) continue;
    const size_t index = block_index.at(parameters[k]);
    const int size = columns.offset[index + 1] - columns.offset[index];
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                         Eigen::RowMajor>>
        j(out.jacobians[k], rows, size);
    if (index < boards) {
      out.board_rows = j;  // rows x kBoardTangent
    } else {
      out.eye_rows.middleCols(eye_col, size) = j;
      eye_col += size;
    }
  }
  return true;
}

// The Schur complement over the board poses of the Gauss-Newton matrix
// H = J^T J of every residual block (views and priors, whitened, the
// per-corner loss applied as the solve sees it, tangent coordinates):
//   S = H_ee - sum over boards b of H_eb H_bb^-1 H_be,
// accumulated block by block from each residual block's own Jacobian: a
// board couples only the eyes that see it, so its correction is a small
// dense product over their columns (EliminateBoards).
std::optional<Eigen::MatrixXd> GlobalProblem::ReducedNormalMatrix(
    const NormalInverse& columns) const {
  const int eye_columns = columns.offset.back() - columns.board_columns;
  std::unordered_map<const double*, size_t> block_index;
  for (size_t k = 0; k < columns.blocks.size(); ++k) {
    block_index[columns.blocks[k]] = k;
  }
  BoardCoupling boards(columns.board_blocks, eye_columns);
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(eye_columns, eye_columns);
  std::vector<ceres::ResidualBlockId> residual_blocks;
  residual_blocks.reserve(views_.size() + prior_blocks_.size());
  for (const ViewBlock& view : views_) residual_blocks.push_back(view.id);
  residual_blocks.insert(residual_blocks.end(), prior_blocks_.begin(),
                         prior_blocks_.end());
  SplitJacobian jacobian;
  for (ceres::ResidualBlockId id : residual_blocks) {
    if (!EvaluateSplitJacobian(id, columns, block_index, jacobian)) {
      return std::nullopt;
    }
    const int m = static_cast<int>(jacobian.eye_cols.size());
    const Eigen::MatrixXd eye_info =
        jacobian.eye_rows.transpose() * jacobian.eye_rows;
    for (int a = 0; a < m; ++a) {
      for (int b = 0; b < m; ++b) {
        info(jacobian.eye_cols[a], jacobian.eye_cols[b]) += eye_info(a, b);
      }
    }
    if (jacobian.board >= 0) boards.Add(jacobian);
  }
  if (!AddFarFieldInformation(columns, info)) return std::nullopt;
  boards.Eliminate(info);
  return info;
}

GlobalProblem::BoardCoupling::BoardCoupling(size_t boards, int eye_columns)
    : eye_columns_(eye_columns),
      board_info_(boards, Eigen::Matrix<double, 6, 6>::Zero()),
      board_eye_(boards, Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(
                             6, eye_columns)),
      touched_(boards, std::vector<char>(eye_columns, 0)) {}

void GlobalProblem::BoardCoupling::Add(const SplitJacobian& jacobian) {
  const int board = jacobian.board;
  board_info_[board] += jacobian.board_rows.transpose() * jacobian.board_rows;
  const Eigen::Matrix<double, 6, Eigen::Dynamic> coupling =
      jacobian.board_rows.transpose() * jacobian.eye_rows;
  for (size_t a = 0; a < jacobian.eye_cols.size(); ++a) {
    board_eye_[board].col(jacobian.eye_cols[a]) += coupling.col(a);
    touched_[board][jacobian.eye_cols[a]] = 1;
  }
}

void GlobalProblem::BoardCoupling::Eliminate(Eigen::MatrixXd& info) const {
  for (size_t b = 0; b < board_info_.size(); ++b) {
    std::vector<int> cols;
    for (int c = 0; c < eye_columns_; ++c) {
      if (touched_[b][c]) cols.push_back(c);
    }
    const int n = static_cast<int>(cols.size());
    Eigen::Matrix<double, 6, Eigen::Dynamic> coupling(6, n);
    for (int i = 0; i < n; ++i) coupling.col(i) = board_eye_[b].col(cols[i]);
    const Eigen::MatrixXd correction =
        coupling.transpose() * board_info_[b].inverse() * coupling;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) info(cols[i], cols[j]) -= correction(i, j);
    }
  }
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
  const std::vector<int>& fixed = held_indices_;
  std::vector<EyeCovarianceMap> maps(layout_.EyeCount());
  for (int id = 1; id <= layout_.EyeCount(); ++id) {
    if (!eye_observed_[id - 1]) continue;
    EyeCovarianceMap& map = maps[id - 1];
    map.columns.assign(dimension, -1);
    const int intrinsics = inverse.eye_column[id - 1];
    const int pose = inverse.eye_pose_column[id - 1];
    if (intrinsics >= 0) {
      // Terms held (GlobalConfig::fixed_distortion and the staged ones the
      // solve kept at zero) have no column.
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

}  // namespace global_internal
}  // namespace omma
