#include "plan/calibration_planner.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

#include "measure/predicted_error.h"
#include "measure/spot_points.h"
#include "model/file_io.h"
#include "model/parallel.h"
#include "model/statistics.h"
#include "plan/information.h"

namespace omma {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct Candidate {
  PoseSet set;
  int tilt_index = 0;  // 0 untilted, 1..4 the four tilts
  Eigen::Vector3d aim;
  Pose pose;
  ExposureInformation information;
  std::vector<int> seen;       // eyes with any corner
  std::vector<int> view_eyes;  // eyes with >= min_corners_per_view
};

std::vector<double> CandidateDistancesMm(const PlannerOptions& o) {
  std::vector<double> out;
  for (double d = o.min_distance_m; d < o.max_distance_m * (1 - 1e-3);
       d *= o.distance_ratio) {
    out.push_back(1000.0 * d);
  }
  out.push_back(1000.0 * o.max_distance_m);
  return out;
}

std::vector<Candidate> MakeCandidates(const CameraUnit& nominal,
                                      const Board& board,
                                      const PlannerOptions& o) {
  const ShellConfig& shell = nominal.shell();
  const double pitch = DegToRad(shell.pitch_deg);
  const double max_polar = shell.rings * pitch + DegToRad(shell.half_fov_deg);
  const double t = o.tilt_fraction * o.max_tilt_deg;
  const double tilts[5][2] = {{0, 0}, {t, 0}, {-t, 0}, {0, t}, {0, -t}};
  std::vector<Candidate> candidates;
  for (double distance : CandidateDistancesMm(o)) {
    const double board_angle = std::atan(
        0.5 * std::min(board.width_mm(), board.height_mm()) / distance);
    const double step = std::max(0.5 * pitch, board_angle);
    const int extent = static_cast<int>(std::ceil(max_polar / step));
    for (const Eigen::Vector3d& aim : AimLattice(step, extent)) {
      if (std::acos(std::clamp(aim.z(), -1.0, 1.0)) > max_polar + 1e-9) {
        continue;
      }
      for (int k = 0; k < (t > 0 ? 5 : 1); ++k) {
        Candidate c;
        c.set.distance_mm = distance;
        c.set.tilt_x_deg = tilts[k][0];
        c.set.tilt_y_deg = tilts[k][1];
        c.tilt_index = k;
        c.aim = aim;
        c.pose = BoardPoseForAim(board, aim, c.set);
        candidates.push_back(std::move(c));
      }
    }
  }
  ParallelFor(candidates.size(), o.threads, [&](size_t i) {
    Candidate& c = candidates[i];
    c.information = ComputeExposureInformation(
        nominal, board, c.pose, o.noise_px, DegToRad(o.max_obliquity_deg));
    c.seen = c.information.EyesWith(1);
    c.view_eyes = c.information.EyesWith(o.min_corners_per_view);
  });
  candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                  [&](const Candidate& c) {
                                    return c.information.MaxCornersPerEye() <
                                           o.min_corners_for_pose;
                                  }),
                   candidates.end());
  return candidates;
}

Eigen::MatrixXd PriorInformation(const UnitDesign& design,
                                 const CameraUnit& nominal,
                                 const ParameterLayout& layout) {
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(layout.Size(), layout.Size());
  AddShellPriorInformation(nominal, design.tolerances, layout, info);
  return info;
}

// The prior's and the exposures' information at the nominal unit.
Eigen::MatrixXd PoseSetInformation(const UnitDesign& design,
                                   const CameraUnit& nominal,
                                   const Board& board,
                                   const std::vector<Pose>& rig_from_board,
                                   const PlannerOptions& options) {
  const ParameterLayout layout(nominal);
  Eigen::MatrixXd info = PriorInformation(design, nominal, layout);
  std::vector<ExposureInformation> exposures(rig_from_board.size());
  ParallelFor(exposures.size(), options.threads, [&](size_t e) {
    exposures[e] = ComputeExposureInformation(
        nominal, board, rig_from_board[e], options.noise_px,
        DegToRad(options.max_obliquity_deg));
  });
  for (const ExposureInformation& e : exposures) {
    AddExposureInformation(e, layout, info);
  }
  return info;
}

// The fraction of the smaller eye set shared with the other.
double Overlap(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.empty() || b.empty()) return 0.0;
  std::vector<int> common;
  std::set_intersection(a.begin(), a.end(), b.begin(), b.end(),
                        std::back_inserter(common));
  return static_cast<double>(common.size()) /
         static_cast<double>(std::min(a.size(), b.size()));
}

double Mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) /
         static_cast<double>(v.size());
}

// The median of the finite values; NaN when there is none.
double MedianOfFinite(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(),
                         [](double x) { return !std::isfinite(x); }),
          v.end());
  return v.empty() ? std::nan("") : Median(std::move(v));
}

// For the message of a singular information: of the eye whose own block,
// scaled to a unit diagonal, has the smallest eigenvalue, the parameters
// its eigenvector moves (components of at least 0.3), e.g.
// "eye 3's k1 k4 (opencv8)".
std::string LeastDeterminedParameters(const Eigen::MatrixXd& info,
                                      const ParameterLayout& layout) {
  constexpr double kComponent = 0.3;
  double smallest = std::numeric_limits<double>::infinity();
  int worst = 0;
  Eigen::VectorXd direction;
  for (int id = 1; id <= layout.eyes(); ++id) {
    const int c = layout.EyeColumn(id);
    const int d = layout.EyeDimension(id);
    const Eigen::MatrixXd block = info.block(c, c, d, d);
    const Eigen::ArrayXd diagonal = block.diagonal().array();
    if ((diagonal <= 0).any()) {
      Eigen::Index k = 0;
      diagonal.minCoeff(&k);
      return "eye " + std::to_string(id) + "'s " +
             layout.ParameterName(id, static_cast<int>(k)) + " (" +
             layout.EyeModel(id).name() + ")";
    }
    const Eigen::VectorXd scale = diagonal.rsqrt().matrix();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(
        scale.asDiagonal() * block * scale.asDiagonal());
    if (eigen.eigenvalues()[0] < smallest) {
      smallest = eigen.eigenvalues()[0];
      worst = id;
      direction = eigen.eigenvectors().col(0);
    }
  }
  if (worst == 0) return "no eye";
  std::string names;
  for (int k = 0; k < direction.size(); ++k) {
    if (std::abs(direction[k]) < kComponent) continue;
    names += (names.empty() ? "" : " ") + layout.ParameterName(worst, k);
  }
  return "eye " + std::to_string(worst) + "'s " + names + " (" +
         layout.EyeModel(worst).name() + ")";
}

// info's Cholesky factor; throws, naming `what` and the least determined
// parameters, when info is singular.
Eigen::LLT<Eigen::MatrixXd> Factor(const Eigen::MatrixXd& info,
                                   const ParameterLayout& layout,
                                   const std::string& what) {
  Eigen::LLT<Eigen::MatrixXd> llt(info);
  if (llt.info() != Eigen::Success) {
    throw std::runtime_error(
        "plan: the information of " + what +
        " is singular (an eye or a parameter is not determined by its "
        "exposures; the least determined: " +
        LeastDeterminedParameters(info, layout) + ")");
  }
  return llt;
}

// The predicted range of an information matrix.
PredictedRange RangeOf(
    const Eigen::MatrixXd& info, const ParameterLayout& layout,
    const std::vector<std::vector<RangeSensitivity>>& sensitivities,
    const std::vector<double>& distances_m, const std::vector<int>& eyes,
    const std::string& label, int exposures) {
  const Eigen::LLT<Eigen::MatrixXd> llt =
      Factor(info, layout, "\"" + label + "\"");
  // g^T info^-1 g = |L^-1 g|^2 for every sensitivity at once.
  std::vector<const RangeSensitivity*> measurable;
  for (const auto& at_distance : sensitivities) {
    for (const RangeSensitivity& s : at_distance) {
      if (s.measurable) measurable.push_back(&s);
    }
  }
  Eigen::MatrixXd g(info.rows(), static_cast<int>(measurable.size()));
  for (size_t k = 0; k < measurable.size(); ++k) {
    g.col(k) = measurable[k]->Dense(layout);
  }
  const Eigen::MatrixXd x = llt.matrixL().solve(g);
  std::map<const RangeSensitivity*, double> variance;
  for (size_t k = 0; k < measurable.size(); ++k) {
    variance[measurable[k]] =
        x.col(k).squaredNorm() + measurable[k]->pixel_variance_mm2;
  }
  PredictedRange out;
  out.label = label;
  out.exposures = exposures;
  out.distances_m = distances_m;
  out.eyes = eyes;
  for (size_t d = 0; d < distances_m.size(); ++d) {
    std::vector<double> errors;
    double sum = 0.0;
    int count = 0;
    for (const RangeSensitivity& s : sensitivities[d]) {
      const double e = s.measurable
                           ? 100.0 * std::sqrt(variance[&s]) / s.distance_mm
                           : std::nan("");
      errors.push_back(e);
      if (std::isfinite(e)) {
        sum += e * e;
        ++count;
      }
    }
    out.rms_pct.push_back(count ? std::sqrt(sum / count) : std::nan(""));
    out.median_pct.push_back(MedianOfFinite(errors));
    out.eye_error_pct.push_back(std::move(errors));
  }
  out.rms_at_1pct_m = Crossing(distances_m, out.rms_pct, 1.0);
  out.rms_at_5pct_m = Crossing(distances_m, out.rms_pct, 5.0);
  return out;
}

std::vector<double> CurveDistancesMm(const PlannerOptions& o) {
  std::vector<double> mm;
  for (double d : o.curve_distances_m) mm.push_back(1000.0 * d);
  return mm;
}

// The columns the greedy rounds score exposures against, in groups (a
// spot: one column; a pair at one distance: its factor's columns), with
// each group's variance that no exposure changes (a spot's pixel noise).
struct TargetColumns {
  Eigen::MatrixXd g;                   // layout.Size() x columns
  std::vector<int> group_begin = {0};  // each group's first column, then end
  std::vector<double> fixed_variance;  // per group
  int Groups() const { return static_cast<int>(fixed_variance.size()); }
  // Each group's variance under info = L L^T, given x = L^-1 g.
  std::vector<double> Variances(const Eigen::MatrixXd& x) const {
    std::vector<double> v(fixed_variance);
    for (int k = 0; k < Groups(); ++k) {
      v[k] += x.middleCols(group_begin[k], group_begin[k + 1] - group_begin[k])
                  .squaredNorm();
    }
    return v;
  }
};

// Groups side by side: each a layout.Size()-row block and its variance.
TargetColumns Stack(const std::vector<Eigen::MatrixXd>& groups,
                    const std::vector<double>& fixed_variance, int rows) {
  TargetColumns out;
  out.fixed_variance = fixed_variance;
  for (const Eigen::MatrixXd& group : groups) {
    out.group_begin.push_back(out.group_begin.back() +
                              static_cast<int>(group.cols()));
  }
  out.g.resize(rows, out.group_begin.back());
  for (size_t k = 0; k < groups.size(); ++k) {
    out.g.middleCols(out.group_begin[k], groups[k].cols()) = groups[k];
  }
  return out;
}

TargetColumns SpotColumns(const std::vector<RangeSensitivity>& spots,
                          const ParameterLayout& layout) {
  std::vector<Eigen::MatrixXd> groups;
  std::vector<double> fixed;
  for (const RangeSensitivity& s : spots) {
    if (!s.measurable) continue;
    groups.push_back(s.Dense(layout));
    fixed.push_back(s.pixel_variance_mm2);
  }
  return Stack(groups, fixed, layout.Size());
}

// The pairs' groups at each set of sensitivities in turn.
TargetColumns PairColumns(
    const std::vector<const std::vector<PairSensitivity>*>& distances,
    const ParameterLayout& layout) {
  std::vector<Eigen::MatrixXd> groups;
  for (const std::vector<PairSensitivity>* pairs : distances) {
    for (const PairSensitivity& p : *pairs) groups.push_back(p.Dense(layout));
  }
  return Stack(groups, std::vector<double>(groups.size(), 0.0), layout.Size());
}

// L^-1 g, or L^-T g (upper), for info = L L^T: the columns of g solved in
// blocks side by side on `threads` threads (each column is independent).
Eigen::MatrixXd TriangularSolve(const Eigen::LLT<Eigen::MatrixXd>& llt,
                                const Eigen::MatrixXd& g, bool upper,
                                int threads) {
  constexpr int kBlockColumns = 256;
  Eigen::MatrixXd x = g;
  const int columns = static_cast<int>(g.cols());
  const int blocks = (columns + kBlockColumns - 1) / kBlockColumns;
  ParallelFor(blocks, threads, [&](size_t b) {
    const int first = static_cast<int>(b) * kBlockColumns;
    auto block = x.middleCols(first, std::min(kBlockColumns, columns - first));
    if (upper) {
      llt.matrixU().solveInPlace(block);
    } else {
      llt.matrixL().solveInPlace(block);
    }
  });
  return x;
}

PredictedDisparity DisparityOf(const std::vector<double>& variances,
                               const std::vector<PairSensitivity>& pairs,
                               double distance_m) {
  PredictedDisparity out;
  out.distance_m = distance_m;
  double sum = 0.0;
  for (size_t k = 0; k < pairs.size(); ++k) {
    out.pairs.emplace_back(pairs[k].first, pairs[k].second);
    out.sigma_px.push_back(std::sqrt(variances[k]));
    sum += variances[k];
  }
  if (pairs.empty()) return out;
  out.rms_px = std::sqrt(sum / static_cast<double>(pairs.size()));
  out.median_px = Median(out.sigma_px);
  out.p90_px = Percentile(out.sigma_px, 0.9);
  out.max_px = *std::max_element(out.sigma_px.begin(), out.sigma_px.end());
  return out;
}

PredictedDisparity DisparityOf(const Eigen::MatrixXd& info,
                               const ParameterLayout& layout,
                               const TargetColumns& columns,
                               const std::vector<PairSensitivity>& pairs,
                               double distance_m, const std::string& what) {
  const Eigen::LLT<Eigen::MatrixXd> llt = Factor(info, layout, what);
  return DisparityOf(columns.Variances(llt.matrixL().solve(columns.g)), pairs,
                     distance_m);
}

}  // namespace

const char* PlanObjectiveName(PlanObjective objective) {
  return objective == PlanObjective::kDisparity ? "disparity" : "distance";
}

PlanObjective ParsePlanObjective(const std::string& name) {
  if (name == "distance") return PlanObjective::kDistance;
  if (name == "disparity") return PlanObjective::kDisparity;
  throw std::invalid_argument("objective \"" + name +
                              "\": expected distance or disparity");
}

nlohmann::json PredictedDisparity::ToJson() const {
  nlohmann::json per_pair = nlohmann::json::array();
  for (size_t k = 0; k < pairs.size(); ++k) {
    per_pair.push_back({{"first", pairs[k].first},
                        {"second", pairs[k].second},
                        {"sigma_px", sigma_px[k]}});
  }
  return {{"distance_m", distance_m}, {"rms_px", rms_px},
          {"median_px", median_px},   {"p90_px", p90_px},
          {"max_px", max_px},         {"pairs", per_pair}};
}

void PlannerOptions::Check() const {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(target_m > 0, "target_m must be > 0");
  require(disparity_power >= 1, "disparity_power must be >= 1");
  require(disparity_grid_px > 0, "disparity_grid_px must be > 0");
  require(disparity_near_m >= 0, "disparity_near_m must be >= 0");
  require(max_exposures >= 1, "max_exposures must be >= 1");
  require(min_distance_m > 0, "min_distance_m must be > 0");
  require(max_distance_m >= min_distance_m,
          "max_distance_m must be >= min_distance_m");
  require(max_tilt_deg >= 0 && max_tilt_deg < 80,
          "max_tilt_deg must be in [0, 80)");
  require(noise_px > 0, "noise_px must be > 0");
  require(max_obliquity_deg > 0 && max_obliquity_deg < 90,
          "max_obliquity_deg must be in (0, 90)");
  require(distance_ratio > 1.01, "distance_ratio must be > 1.01");
  require(tilt_fraction >= 0 && tilt_fraction <= 1,
          "tilt_fraction must be in [0, 1]");
  require(min_corners_for_pose >= 4, "min_corners_for_pose must be >= 4");
  require(min_views_per_eye >= 1, "min_views_per_eye must be >= 1");
  require(min_corners_per_view >= 1, "min_corners_per_view must be >= 1");
  require(round_size >= 1, "round_size must be >= 1");
  require(max_round_overlap >= 0 && max_round_overlap <= 1,
          "max_round_overlap must be in [0, 1]");
  require(spot.offset_deg >= 0, "spot offset_deg must be >= 0");
  require(spot.spot_sigma_px > 0, "spot_sigma_px must be > 0");
  require(!curve_distances_m.empty(), "curve_distances_m must not be empty");
  for (double d : curve_distances_m) {
    require(d > 0, "curve_distances_m must be > 0");
  }
  require(std::is_sorted(curve_distances_m.begin(), curve_distances_m.end()),
          "curve_distances_m must be ascending");
  require(threads >= 1, "threads must be >= 1");
}

nlohmann::json PredictedRange::ToJson() const {
  nlohmann::json per_eye = nlohmann::json::array();
  for (size_t e = 0; e < eyes.size(); ++e) {
    nlohmann::json errors = nlohmann::json::array();
    for (size_t d = 0; d < distances_m.size(); ++d) {
      const double v = eye_error_pct[d][e];
      errors.push_back(std::isfinite(v) ? nlohmann::json(v)
                                        : nlohmann::json(nullptr));
    }
    per_eye.push_back({{"eye", eyes[e]}, {"error_pct", errors}});
  }
  const auto finite = [](const std::vector<double>& v) {
    nlohmann::json out = nlohmann::json::array();
    for (double x : v) {
      out.push_back(std::isfinite(x) ? nlohmann::json(x)
                                     : nlohmann::json(nullptr));
    }
    return out;
  };
  return {{"label", label},
          {"exposures", exposures},
          {"distances_m", distances_m},
          {"rms_pct", finite(rms_pct)},
          {"median_pct", finite(median_pct)},
          {"working_distance_1pct_m", NumberOrNull(rms_at_1pct_m)},
          {"working_distance_5pct_m", NumberOrNull(rms_at_5pct_m)},
          {"eyes", per_eye}};
}

CameraUnit PlanningUnit(const UnitDesign& design, LensModelId lens_model) {
  CameraUnit unit = design.NominalUnit();
  for (int id = 1; id <= unit.EyeCount(); ++id) {
    EyeIntrinsics& intrinsics = unit.mutable_eye(id).intrinsics;
    intrinsics = intrinsics.WithoutDistortion(lens_model);
  }
  return unit;
}

PredictedRange PredictRange(const UnitDesign& design, const Board& board,
                            const std::vector<Pose>& rig_from_board,
                            const PlannerOptions& options,
                            const std::string& label) {
  options.Check();
  const CameraUnit nominal = PlanningUnit(design, options.lens_model);
  const Eigen::MatrixXd info =
      PoseSetInformation(design, nominal, board, rig_from_board, options);
  const std::vector<int> eyes = EyesWithCompleteUnits(nominal);
  const ParameterLayout layout(nominal);
  const auto sensitivities = ComputeRangeSensitivities(
      nominal, layout, eyes, CurveDistancesMm(options), options.spot,
      options.threads);
  return RangeOf(info, layout, sensitivities, options.curve_distances_m, eyes,
                 label, static_cast<int>(rig_from_board.size()));
}

PredictedDisparity PredictDisparity(const UnitDesign& design,
                                    const Board& board,
                                    const std::vector<Pose>& rig_from_board,
                                    const PlannerOptions& options,
                                    const std::string& label) {
  options.Check();
  const CameraUnit nominal = PlanningUnit(design, options.lens_model);
  const Eigen::MatrixXd info =
      PoseSetInformation(design, nominal, board, rig_from_board, options);
  const ParameterLayout layout(nominal);
  const std::vector<PairSensitivity> pairs =
      ComputePairSensitivities(nominal, layout, 1000.0 * options.target_m,
                               options.disparity_grid_px, options.threads);
  return DisparityOf(info, layout, PairColumns({&pairs}, layout), pairs,
                     options.target_m, "\"" + label + "\"");
}

namespace {

// The search of PlanCalibration, step by step: the candidates, the
// objective's columns, the covering, the greedy rounds, the capture order,
// the predictions and the plan's record. Each step fills `result`.
class Planner {
 public:
  Planner(const UnitDesign& design, const Board& board,
          const PlannerOptions& options, const PlannerProgress& progress)
      : design_(design),
        board_(board),
        options_(options),
        progress_(progress),
        nominal_(PlanningUnit(design, options.lens_model)),
        layout_(nominal_),
        eyes_(EyesWithCompleteUnits(nominal_)),
        target_mm_(1000.0 * options.target_m),
        for_disparity_(options.objective == PlanObjective::kDisparity) {}

  PlannerResult Run(const std::vector<PlannedExposure>* compare,
                    const std::string& compare_label) {
    const Clock::time_point start = Clock::now();
    FindCandidates();
    result_.timing["candidates_s"] = SecondsSince(start);
    Timed("sensitivities_s", [&] { ComputeObjectiveColumns(); });
    info_ = PriorInformation(design_, nominal_, layout_);
    Timed("covering_s", [&] { Cover(); });
    Timed("rounds_s", [&] { RunRounds(); });
    WriteCaptureOrder();
    Timed("prediction_s", [&] { Predict(compare, compare_label); });
    result_.seconds = SecondsSince(start);
    RecordDetails();
    return std::move(result_);
  }

 private:
  void Report(const std::string& message) const {
    if (progress_) progress_(message);
  }
  template <typename Step>
  void Timed(const char* key, Step step) {
    const Clock::time_point start = Clock::now();
    step();
    result_.timing[key] = SecondsSince(start);
  }
  void Take(int c, const std::string& why) {
    AddExposureInformation(candidates_[c].information, layout_, info_);
    chosen_.push_back(c);
    stage_.push_back(why);
  }

  void FindCandidates() {
    Report("plan: candidate board poses and their information");
    candidates_ = MakeCandidates(nominal_, board_, options_);
    result_.candidates = static_cast<int>(candidates_.size());
    Report("plan: " + std::to_string(candidates_.size()) + " candidates");
  }

  // The curve's spot sensitivities, the target's spots and pairs, and the
  // objective's pair groups (the target's first, then the near distance's).
  void ComputeObjectiveColumns() {
    std::vector<double> distances_mm = CurveDistancesMm(options_);
    distances_mm.push_back(target_mm_);
    sensitivities_ =
        ComputeRangeSensitivities(nominal_, layout_, eyes_, distances_mm,
                                  options_.spot, options_.threads);
    spots_ = SpotColumns(sensitivities_.back(), layout_);
    sensitivities_.pop_back();
    if (spots_.Groups() == 0) {
      throw std::runtime_error(
          "plan: no eye's spot is measurable at the target distance");
    }
    pair_sensitivities_ =
        ComputePairSensitivities(nominal_, layout_, target_mm_,
                                 options_.disparity_grid_px, options_.threads);
    pairs_ = PairColumns({&pair_sensitivities_}, layout_);
    if (for_disparity_ && pairs_.Groups() == 0) {
      throw std::runtime_error(
          "plan: no adjacent pair shares a point at the target distance");
    }
    std::vector<PairSensitivity> near_sensitivities;
    if (for_disparity_ && options_.disparity_near_m > 0) {
      near_sensitivities = ComputePairSensitivities(
          nominal_, layout_, 1000.0 * options_.disparity_near_m,
          options_.disparity_grid_px, options_.threads);
    }
    if (for_disparity_) {
      scored_ =
          PairColumns({&pair_sensitivities_, &near_sensitivities}, layout_);
    }
    result_.objective_columns =
        static_cast<int>(for_disparity_ ? scored_.g.cols() : spots_.g.cols());
  }

  // 1. Covering: every eye min_views_per_eye views, greedily by the eyes a
  // candidate brings up to that count (ties: more corners).
  void Cover() {
    std::vector<int> views(nominal_.EyeCount(), 0);
    while (static_cast<int>(chosen_.size()) < options_.max_exposures) {
      int best = -1, best_gain = 0, best_corners = 0;
      for (size_t c = 0; c < candidates_.size(); ++c) {
        int gain = 0;
        for (int id : candidates_[c].view_eyes) {
          gain += views[id - 1] < options_.min_views_per_eye;
        }
        const int corners = candidates_[c].information.corners;
        if (gain > best_gain ||
            (gain == best_gain && gain > 0 && corners > best_corners)) {
          best = static_cast<int>(c);
          best_gain = gain;
          best_corners = corners;
        }
      }
      if (best < 0) break;
      for (int id : candidates_[best].view_eyes) ++views[id - 1];
      Take(best, "covering");
    }
    RequireCovered(views);
    result_.covering_exposures = static_cast<int>(chosen_.size());
    Report("plan: covering with " + std::to_string(chosen_.size()) +
           " exposures");
  }

  void RequireCovered(const std::vector<int>& views) const {
    std::vector<int> short_eyes;
    for (int id = 1; id <= nominal_.EyeCount(); ++id) {
      if (views[id - 1] < options_.min_views_per_eye) short_eyes.push_back(id);
    }
    if (short_eyes.empty()) return;
    std::ostringstream list;
    for (size_t i = 0; i < short_eyes.size() && i < 12; ++i) {
      list << (i ? ", " : "") << short_eyes[i];
    }
    if (short_eyes.size() > 12) {
      list << " and " << short_eyes.size() - 12 << " more";
    }
    throw std::runtime_error(
        "plan: within " + std::to_string(options_.max_exposures) +
        " exposures and the lab limits, eyes " + list.str() +
        " get fewer than " + std::to_string(options_.min_views_per_eye) +
        " views of " + std::to_string(options_.min_corners_per_view) +
        " corners");
  }

  // 2. Greedy rounds on the first-order decrease of the objective,
  // sum_k f(v_k) over its groups (the spots, or the pairs at the target
  // and the near distance): with x = L^-1 G and
  // W = L^-T x diag(sqrt(f'(v_k)) per group's columns), the decrease by an
  // exposure of information S is trace(W^T S W) (FirstOrderGain).
  // f(v) = v for the spots (the pooled variance), v^disparity_power for
  // the pairs.
  void RunRounds() {
    std::vector<double> gains(candidates_.size());
    while (true) {
      const Eigen::LLT<Eigen::MatrixXd> llt =
          Factor(info_, layout_, "the plan after the covering");
      const Eigen::MatrixXd x = WeightedObjectiveColumns(llt);
      const int room =
          options_.max_exposures - static_cast<int>(chosen_.size());
      if (room <= 0) break;
      const Eigen::MatrixXd w = TriangularSolve(llt, x, true, options_.threads);
      const FirstOrderGain gain(layout_, w);
      ParallelFor(candidates_.size(), options_.threads, [&](size_t c) {
        gains[c] = gain(candidates_[c].information);
      });
      const std::vector<int> round = ChooseRound(gains, room);
      if (round.empty()) break;
      for (int c : round) Take(c, "information");
    }
  }

  // x = L^-1 G of the objective, each pair group's columns scaled by
  // sqrt(f'(v_k)); records and reports this round's predictions.
  Eigen::MatrixXd WeightedObjectiveColumns(
      const Eigen::LLT<Eigen::MatrixXd>& llt) {
    const Eigen::MatrixXd spot_x = llt.matrixL().solve(spots_.g);
    const std::vector<double> spot_v = spots_.Variances(spot_x);
    result_.target_rms_per_round.push_back(100.0 * std::sqrt(Mean(spot_v)) /
                                           target_mm_);
    char text[200];
    std::snprintf(text, sizeof(text),
                  "plan: %zu exposures, predicted pooled RMS at %.1f m %.3f %%",
                  chosen_.size(), options_.target_m,
                  result_.target_rms_per_round.back());
    if (!for_disparity_) {
      Report(text);
      return spot_x;
    }
    Eigen::MatrixXd x =
        TriangularSolve(llt, scored_.g, false, options_.threads);
    const std::vector<double> v = scored_.Variances(x);
    const std::vector<double> target_v(v.begin(), v.begin() + pairs_.Groups());
    result_.disparity_rms_per_round.push_back(std::sqrt(Mean(target_v)));
    std::snprintf(
        text + std::strlen(text), sizeof(text) - std::strlen(text),
        ", pair disparity RMS %.4f px, worst %.4f px",
        result_.disparity_rms_per_round.back(),
        std::sqrt(*std::max_element(target_v.begin(), target_v.end())));
    for (int k = 0; k < scored_.Groups(); ++k) {
      const int begin = scored_.group_begin[k];
      x.middleCols(begin, scored_.group_begin[k + 1] - begin) *=
          std::sqrt(options_.disparity_power *
                    std::pow(v[k], options_.disparity_power - 1.0));
    }
    Report(text);
    return x;
  }

  // The round: up to min(room, round_size) candidates of positive gain,
  // best first, none overlapping an earlier one by more than
  // max_round_overlap.
  std::vector<int> ChooseRound(const std::vector<double>& gains,
                               int room) const {
    std::vector<int> order(candidates_.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return gains[a] > gains[b] || (gains[a] == gains[b] && a < b);
    });
    std::vector<int> round;
    const int size = std::min(room, options_.round_size);
    for (int c : order) {
      if (static_cast<int>(round.size()) >= size || !(gains[c] > 0)) break;
      const bool overlapping =
          std::any_of(round.begin(), round.end(), [&](int r) {
            return Overlap(candidates_[c].seen, candidates_[r].seen) >
                   options_.max_round_overlap;
          });
      if (!overlapping) round.push_back(c);
    }
    return round;
  }

  // The capture sheet's order: by distance, then tilt, then around the
  // field (polar angle, then azimuth), so the board stand moves least.
  void WriteCaptureOrder() {
    std::vector<int> order(chosen_.size());
    std::iota(order.begin(), order.end(), 0);
    const auto key = [&](int k) {
      const Candidate& c = candidates_[chosen_[k]];
      return std::make_tuple(
          std::lround(c.set.distance_mm), c.tilt_index,
          std::lround(1e4 * std::acos(std::clamp(c.aim.z(), -1.0, 1.0))),
          std::atan2(c.aim.y(), c.aim.x()));
    };
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return key(a) < key(b); });
    CapturePlan& plan = result_.plan;
    plan.design = design_.name;
    plan.board_rows = board_.rows();
    plan.board_cols = board_.cols();
    plan.board_pitch_mm = board_.pitch_mm();
    for (size_t k = 0; k < order.size(); ++k) {
      const Candidate& c = candidates_[chosen_[order[k]]];
      CapturePose p;
      p.order = static_cast<int>(k) + 1;
      p.distance_mm = c.set.distance_mm;
      p.tilt_x_deg = c.set.tilt_x_deg;
      p.tilt_y_deg = c.set.tilt_y_deg;
      p.roll_deg = c.set.roll_deg;
      p.aim = c.aim;
      p.rig_from_board = c.pose;
      p.eyes = c.view_eyes;
      p.stage = stage_[order[k]];
      plan.poses.push_back(p);
    }
  }

  void Predict(const std::vector<PlannedExposure>* compare,
               const std::string& compare_label) {
    result_.planned =
        RangeOf(info_, layout_, sensitivities_, options_.curve_distances_m,
                eyes_, "plan", static_cast<int>(chosen_.size()));
    result_.planned_disparity =
        DisparityOf(info_, layout_, pairs_, pair_sensitivities_,
                    options_.target_m, "the plan");
    if (compare == nullptr) return;
    std::vector<Pose> poses;
    for (const PlannedExposure& e : *compare) poses.push_back(e.rig_from_board);
    const Eigen::MatrixXd compare_info =
        PoseSetInformation(design_, nominal_, board_, poses, options_);
    result_.compared = RangeOf(compare_info, layout_, sensitivities_,
                               options_.curve_distances_m, eyes_, compare_label,
                               static_cast<int>(compare->size()));
    result_.compared_disparity =
        DisparityOf(compare_info, layout_, pairs_, pair_sensitivities_,
                    options_.target_m, "\"" + compare_label + "\"");
  }

  void RecordDetails() {
    nlohmann::json prediction = {{"method", "nview"},
                                 {"spot_offset_deg", options_.spot.offset_deg},
                                 {"spot_sigma_px", options_.spot.spot_sigma_px},
                                 {"corner_noise_px", options_.noise_px},
                                 {"plan", result_.planned.ToJson()}};
    if (result_.compared) prediction["compared"] = result_.compared->ToJson();
    prediction["disparity"] = {{"plan", result_.planned_disparity.ToJson()}};
    if (result_.compared_disparity) {
      prediction["disparity"]["compared"] =
          result_.compared_disparity->ToJson();
    }
    result_.plan.details = {
        {"target_m", options_.target_m},
        {"objective", PlanObjectiveName(options_.objective)},
        {"lens_model", options_.lens_model.name()},
        {"disparity_power", options_.disparity_power},
        {"limits",
         {{"max_exposures", options_.max_exposures},
          {"min_distance_m", options_.min_distance_m},
          {"max_distance_m", options_.max_distance_m},
          {"max_tilt_deg", options_.max_tilt_deg}}},
        {"prediction", prediction},
        {"search",
         {{"candidates", result_.candidates},
          {"covering_exposures", result_.covering_exposures},
          {"objective_columns", result_.objective_columns},
          {"round_size", options_.round_size},
          {"target_rms_pct_per_round", result_.target_rms_per_round},
          {"disparity_rms_px_per_round", result_.disparity_rms_per_round},
          {"seconds", result_.seconds},
          {"timing", result_.timing}}}};
  }

  const UnitDesign& design_;
  const Board& board_;
  const PlannerOptions& options_;
  const PlannerProgress& progress_;
  const CameraUnit nominal_;
  const ParameterLayout layout_;
  const std::vector<int> eyes_;
  const double target_mm_;
  const bool for_disparity_;

  PlannerResult result_;
  std::vector<Candidate> candidates_;
  std::vector<std::vector<RangeSensitivity>> sensitivities_;
  TargetColumns spots_;
  std::vector<PairSensitivity> pair_sensitivities_;
  TargetColumns pairs_;
  TargetColumns scored_;
  Eigen::MatrixXd info_;
  std::vector<int> chosen_;  // candidate indices, in the order chosen
  std::vector<std::string> stage_;
};

}  // namespace

PlannerResult PlanCalibration(const UnitDesign& design, const Board& board,
                              const PlannerOptions& options,
                              const std::vector<PlannedExposure>* compare,
                              const std::string& compare_label,
                              const PlannerProgress& progress) {
  options.Check();
  return Planner(design, board, options, progress).Run(compare, compare_label);
}

}  // namespace omma
