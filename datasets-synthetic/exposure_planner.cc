#include "datasets-synthetic/exposure_planner.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "datasets-synthetic/visibility.h"
#include "model/parallel.h"
#include "model/statistics.h"

namespace omma {
namespace {

struct Candidate {
  int pose_set;
  Eigen::Vector3d aim;
  std::vector<int> qualifying_eyes;
};

std::vector<Eigen::Vector3d> CandidateAims(const ShellConfig& shell,
                                           int subdivision) {
  return AimLattice(DegToRad(shell.pitch_deg) / subdivision,
                    (shell.rings + 1) * subdivision);
}

std::vector<Candidate> EvaluateCandidates(const CameraUnit& unit,
                                          const Board& board,
                                          const BoardWarp& warp,
                                          const ExposurePlanConfig& config,
                                          double max_obliquity_rad) {
  const std::vector<Eigen::Vector3d> aims =
      CandidateAims(unit.shell(), config.aim_subdivision);
  std::vector<Candidate> candidates;
  for (size_t s = 0; s < config.pose_sets.size(); ++s) {
    for (const Eigen::Vector3d& aim : aims) {
      candidates.push_back({static_cast<int>(s), aim, {}});
    }
  }
  ParallelFor(candidates.size(), HardwareThreads(), [&](size_t c) {
    Candidate& candidate = candidates[c];
    const Pose pose = BoardPoseForAim(board, candidate.aim,
                                      config.pose_sets[candidate.pose_set]);
    candidate.qualifying_eyes =
        QualifyingEyes(unit, board, warp, pose, config.min_markers_per_view,
                       max_obliquity_rad);
  });
  return candidates;
}

// Index of the candidate with the largest total gain(candidate, eye) over
// its qualifying eyes (ties: more qualifying eyes, then the lowest index);
// -1 when no candidate has a positive gain.
template <typename Gain>
int BestCandidate(const std::vector<Candidate>& candidates, const Gain& gain) {
  int best = -1;
  double best_gain = 0.0;
  size_t best_size = 0;
  for (size_t c = 0; c < candidates.size(); ++c) {
    double g = 0.0;
    for (int eye : candidates[c].qualifying_eyes) g += gain(candidates[c], eye);
    const size_t size = candidates[c].qualifying_eyes.size();
    if (g > best_gain + 1e-12 ||
        (best >= 0 && std::abs(g - best_gain) <= 1e-12 && size > best_size)) {
      best = static_cast<int>(c);
      best_gain = g;
      best_size = size;
    }
  }
  return best_gain > 0.0 ? best : -1;
}

std::string EyeList(const std::vector<int>& eyes, const CameraUnit& unit,
                    const std::vector<int>& counts) {
  std::ostringstream out;
  for (size_t i = 0; i < eyes.size() && i < 12; ++i) {
    const int id = eyes[i];
    out << (i ? ", " : "") << id << " (ring " << unit.eye(id).ring << ", "
        << counts[id - 1] << ")";
  }
  if (eyes.size() > 12) out << " and " << eyes.size() - 12 << " more";
  return out.str();
}

}  // namespace

std::vector<Eigen::Vector3d> AimLattice(double step_rad, int extent) {
  std::vector<Eigen::Vector3d> aims;
  for (int j = -extent; j <= extent; ++j) {
    for (int i = -extent; i <= extent; ++i) {
      if (std::abs(i + j) > extent) continue;  // hexagonal patch
      const double x = i + 0.5 * j;
      const double y = std::sqrt(3.0) / 2.0 * j;
      const double polar = std::hypot(x, y) * step_rad;
      const double azimuth = std::atan2(y, x);
      aims.emplace_back(std::sin(polar) * std::cos(azimuth),
                        std::sin(polar) * std::sin(azimuth), std::cos(polar));
    }
  }
  return aims;
}

std::vector<int> QualifyingEyes(const CameraUnit& unit, const Board& board,
                                const BoardWarp& warp, const Pose& pose,
                                int min_markers, double max_obliquity_rad) {
  const PlacedBoard placed(board, warp, pose);
  std::vector<int> eyes;
  for (const Eye& eye : unit.eyes()) {
    // A view with its axis off the board shows at most about half its
    // field on the board; the margin keeps this a necessary condition.
    if (!AxisHitsBoard(eye, placed, 2.0 * board.pitch_mm())) continue;
    if (ViewFromEye(eye, placed, max_obliquity_rad).whole_marker_count >=
        min_markers) {
      eyes.push_back(eye.id);
    }
  }
  return eyes;
}

ExposurePlan PlanAtPoses(const CameraUnit& unit, const Board& board,
                         const BoardWarp& warp,
                         std::vector<PlannedExposure> exposures,
                         int min_markers, double max_obliquity_rad) {
  ParallelFor(exposures.size(), HardwareThreads(), [&](size_t e) {
    exposures[e].qualifying_eyes =
        QualifyingEyes(unit, board, warp, exposures[e].rig_from_board,
                       min_markers, max_obliquity_rad);
  });
  ExposurePlan plan;
  plan.qualifying_per_eye.assign(unit.EyeCount(), 0);
  for (const PlannedExposure& e : exposures) {
    for (int eye : e.qualifying_eyes) ++plan.qualifying_per_eye[eye - 1];
  }
  plan.exposures = std::move(exposures);
  return plan;
}

int ExposurePlan::MinQualifying() const {
  return qualifying_per_eye.empty()
             ? 0
             : *std::min_element(qualifying_per_eye.begin(),
                                 qualifying_per_eye.end());
}

double ExposurePlan::MedianQualifying() const {
  return Median(std::vector<double>(qualifying_per_eye.begin(),
                                    qualifying_per_eye.end()));
}

Pose BoardPoseForAim(const Board& board, const Eigen::Vector3d& aim,
                     const PoseSet& set) {
  // Untilted board: z (out of the print) towards the rig, x along the rig x
  // projected onto the board plane, y = z cross x (up in the upright image).
  const Eigen::Vector3d z = -aim.normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - z * z.x();
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY() - z * z.y();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d facing;
  facing << x, y, z;
  const Eigen::Quaterniond rotation =
      Eigen::Quaterniond(facing) *
      Eigen::AngleAxisd(DegToRad(set.tilt_x_deg), Eigen::Vector3d::UnitX()) *
      Eigen::AngleAxisd(DegToRad(set.tilt_y_deg), Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(DegToRad(set.roll_deg), Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d centre_in_board(0.5 * board.width_mm(),
                                        0.5 * board.height_mm(), 0.0);
  return Pose(rotation, set.distance_mm * aim.normalized() -
                            (rotation * centre_in_board));
}

namespace {

// The greedy selection of exposures from the candidates (the steps of
// PlanExposures below), with the qualifying views per eye it has so far.
class ExposureSelection {
 public:
  ExposureSelection(const CameraUnit& unit, const Board& board,
                    const ExposurePlanConfig& config,
                    const std::vector<Candidate>& candidates)
      : unit_(unit), board_(board), config_(config), candidates_(candidates) {
    plan_.qualifying_per_eye.assign(unit.EyeCount(), 0);
  }

  // Eyes that no candidate can qualify are reported at once.
  void CheckReachable() const {
    std::vector<int> reachable(unit_.EyeCount(), 0);
    for (const Candidate& c : candidates_) {
      for (int eye : c.qualifying_eyes) reachable[eye - 1] = 1;
    }
    std::vector<int> unreachable;
    for (int id = 1; id <= unit_.EyeCount(); ++id) {
      if (!reachable[id - 1]) unreachable.push_back(id);
    }
    if (!unreachable.empty()) {
      throw PlanError("exposure plan: no board pose of any pose set shows " +
                      std::to_string(config_.min_markers_per_view) +
                      " whole markers to eye(s) " +
                      EyeList(unreachable, unit_, Counts()) +
                      "; move the pose sets closer or use a larger board");
    }
  }

  // Pose set by pose set, each raising every eye towards its share of the
  // needed views; then any pose set up to all of them.
  void FillPoseSets(const ProgressCallback& progress) {
    const int needed = config_.min_qualifying_per_eye;
    const int sets = static_cast<int>(config_.pose_sets.size());
    for (int s = 0; s < sets && !Full(); ++s) {
      const int target = (needed * (s + 1) + sets - 1) / sets;
      while (!Full()) {
        const int c =
            BestCandidate(candidates_, [&](const Candidate& k, int eye) {
              return k.pose_set == s && Counts()[eye - 1] < target ? 1.0 : 0.0;
            });
        if (c < 0) break;
        Take(c);
      }
      if (progress) {
        progress("planning exposures: pose set " + std::to_string(s + 1) + "/" +
                 std::to_string(sets) + ", " +
                 std::to_string(plan_.exposures.size()) + " exposures");
      }
    }
    while (!Full()) {  // top-up from any pose set
      const int c = BestCandidate(candidates_, [&](const Candidate&, int eye) {
        return Counts()[eye - 1] < needed ? 1.0 : 0.0;
      });
      if (c < 0) break;
      Take(c);
    }
  }

  // Reverse delete: drop exposures, fewest qualifying eyes first, whose
  // every qualifying eye has views to spare.
  void DropSpareExposures() {
    std::vector<PlannedExposure>& exposures = plan_.exposures;
    std::vector<int>& counts = plan_.qualifying_per_eye;
    std::vector<size_t> order(exposures.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return exposures[a].qualifying_eyes.size() <
             exposures[b].qualifying_eyes.size();
    });
    std::vector<char> dropped(exposures.size(), 0);
    for (size_t i : order) {
      bool spare = true;
      for (int eye : exposures[i].qualifying_eyes) {
        spare &= counts[eye - 1] > config_.min_qualifying_per_eye;
      }
      if (!spare) continue;
      for (int eye : exposures[i].qualifying_eyes) --counts[eye - 1];
      dropped[i] = 1;
    }
    std::vector<PlannedExposure> kept;
    for (size_t i = 0; i < exposures.size(); ++i) {
      if (!dropped[i]) kept.push_back(std::move(exposures[i]));
    }
    exposures = std::move(kept);
  }

  // Up to the target count, favouring the eyes with the fewest views.
  void FillToTarget() {
    while (static_cast<int>(plan_.exposures.size()) <
               config_.target_exposures &&
           !Full()) {
      const int c = BestCandidate(candidates_, [&](const Candidate&, int eye) {
        return 1.0 / (1.0 + Counts()[eye - 1]);
      });
      if (c < 0) break;
      Take(c);
    }
  }

  // The sequence pose set by pose set, as the paper's; every eye with its
  // needed views, or an error naming those without.
  ExposurePlan Finish() {
    std::stable_sort(plan_.exposures.begin(), plan_.exposures.end(),
                     [](const PlannedExposure& a, const PlannedExposure& b) {
                       return a.pose_set < b.pose_set;
                     });
    std::vector<int> short_eyes;
    for (int id = 1; id <= unit_.EyeCount(); ++id) {
      if (Counts()[id - 1] < config_.min_qualifying_per_eye) {
        short_eyes.push_back(id);
      }
    }
    if (!short_eyes.empty()) {
      throw PlanError(
          "exposure plan: within " + std::to_string(config_.max_exposures) +
          " exposures, eye(s) " + EyeList(short_eyes, unit_, Counts()) +
          " get fewer than " + std::to_string(config_.min_qualifying_per_eye) +
          " qualifying exposures (id (ring, count))");
    }
    return std::move(plan_);
  }

 private:
  const std::vector<int>& Counts() const { return plan_.qualifying_per_eye; }
  bool Full() const {
    return static_cast<int>(plan_.exposures.size()) >= config_.max_exposures;
  }
  void Take(int c) {
    const Candidate& candidate = candidates_[c];
    PlannedExposure exposure;
    exposure.pose_set = candidate.pose_set;
    exposure.aim = candidate.aim;
    exposure.rig_from_board = BoardPoseForAim(
        board_, candidate.aim, config_.pose_sets[candidate.pose_set]);
    exposure.qualifying_eyes = candidate.qualifying_eyes;
    for (int eye : candidate.qualifying_eyes) {
      ++plan_.qualifying_per_eye[eye - 1];
    }
    plan_.exposures.push_back(std::move(exposure));
  }

  const CameraUnit& unit_;
  const Board& board_;
  const ExposurePlanConfig& config_;
  const std::vector<Candidate>& candidates_;
  ExposurePlan plan_;
};

}  // namespace

ExposurePlan PlanExposures(const CameraUnit& unit, const Board& board,
                           const BoardWarp& warp,
                           const ExposurePlanConfig& config,
                           double max_obliquity_rad,
                           const ProgressCallback& progress) {
  if (progress) progress("planning exposures: evaluating candidate aims");
  const std::vector<Candidate> candidates =
      EvaluateCandidates(unit, board, warp, config, max_obliquity_rad);
  ExposureSelection selection(unit, board, config, candidates);
  selection.CheckReachable();
  selection.FillPoseSets(progress);
  selection.DropSpareExposures();
  selection.FillToTarget();
  return selection.Finish();
}

}  // namespace omma
