#include "calib/coverage.h"

#include <algorithm>

#include "calib/views.h"

namespace omma {
namespace {

// Views of `eye` with at least `min_markers` whole markers.
int QualifyingViews(const ViewIndex& index, int eye, int min_markers) {
  int count = 0;
  for (const View& view : index.ViewsOfEye(eye)) {
    count += view.whole_markers >= min_markers;
  }
  return count;
}

// Pairs with an undetermined eye, in the layout's order.
void AddPairsOfMissingEyes(const ShellLayout& layout,
                           CalibrationCoverage& coverage) {
  std::vector<char> missing(layout.EyeCount() + 1, 0);
  for (const CoverageGap& gap : coverage.eyes) missing[gap.first] = 1;
  for (const auto& [a, b] : layout.AdjacentPairs()) {
    if (missing[a] || missing[b]) {
      coverage.pairs.push_back({a, b,
                                "eye " + std::to_string(missing[a] ? a : b) +
                                    " cannot be calibrated"});
    }
  }
}

// The eyes 1..eye_count that `coverage` has no gap for, ascending.
std::vector<int> EyesWithoutGaps(const CalibrationCoverage& coverage,
                                 int eye_count) {
  std::vector<int> eyes;
  for (int eye = 1; eye <= eye_count; ++eye) {
    const bool gap =
        std::any_of(coverage.eyes.begin(), coverage.eyes.end(),
                    [&](const CoverageGap& g) { return g.first == eye; });
    if (!gap) eyes.push_back(eye);
  }
  return eyes;
}

// GlobalConfig::UnlinkedEyes as gaps, kept in ascending eye order.
void AddUnlinkedEyes(const ViewIndex& index, const GlobalConfig& config,
                     int eye_count, CalibrationCoverage& coverage) {
  for (const auto& [eye, reason] :
       config.UnlinkedEyes(index, EyesWithoutGaps(coverage, eye_count))) {
    coverage.eyes.push_back({eye, 0, reason});
  }
  std::sort(coverage.eyes.begin(), coverage.eyes.end(),
            [](const CoverageGap& a, const CoverageGap& b) {
              return a.first < b.first;
            });
}

// The views the index left out, for a message that otherwise counts
// observations no view uses.
std::string DegenerateViewsNote(const ViewIndex& index) {
  if (index.degenerate_views() == 0) return "";
  return "; " + std::to_string(index.degenerate_views()) +
         " views left out because all their corners lie within half a pixel "
         "of each other, which no camera images";
}

}  // namespace

std::string CoverageGap::Name() const {
  return second == 0
             ? "eye " + std::to_string(first)
             : "pair " + std::to_string(first) + "-" + std::to_string(second);
}

CalibrationCoverage ZhangPairsCoverage(const Dataset& dataset,
                                       const ZhangPairsOptions& options) {
  options.Check();
  const DatasetManifest& m = dataset.manifest;
  const ShellLayout layout(m.shell, m.sensor);
  const ViewIndex index(dataset.board, dataset.observations, m.eyes);
  CalibrationCoverage coverage;
  for (int eye = 1; eye <= m.eyes; ++eye) {
    const int views = QualifyingViews(index, eye, options.min_markers_per_view);
    if (views < options.min_views_per_eye) {
      coverage.eyes.push_back(
          {eye, 0,
           "only " + std::to_string(views) + " views with >= " +
               std::to_string(options.min_markers_per_view) +
               " whole markers (needs " +
               std::to_string(options.min_views_per_eye) + ")"});
    }
  }
  if (static_cast<int>(coverage.eyes.size()) == m.eyes) {
    coverage.fatal =
        "no eye can be calibrated: none has " +
        std::to_string(options.min_views_per_eye) +
        " views with >= " + std::to_string(options.min_markers_per_view) +
        " whole markers (" + std::to_string(dataset.observations.size()) +
        " observations" + DegenerateViewsNote(index) + ")";
  }
  AddPairsOfMissingEyes(layout, coverage);
  std::vector<char> missing(m.eyes + 1, 0);
  for (const CoverageGap& gap : coverage.eyes) missing[gap.first] = 1;
  for (const auto& [a, b] : layout.AdjacentPairs()) {
    if (missing[a] || missing[b]) continue;
    int views = 0;
    for (const View& view : index.ViewsOfEye(a)) {
      const View* other = index.Find(b, view.exposure);
      if (other == nullptr) continue;
      views += static_cast<int>(CommonCorners(view, *other).size()) >=
               options.min_common_corners;
    }
    if (views < options.min_views_per_pair) {
      coverage.pairs.push_back(
          {a, b,
           "only " + std::to_string(views) +
               " views with >= " + std::to_string(options.min_common_corners) +
               " common corners (needs " +
               std::to_string(options.min_views_per_pair) + ")"});
    }
  }
  std::sort(
      coverage.pairs.begin(), coverage.pairs.end(),
      [](const CoverageGap& x, const CoverageGap& y) {
        return std::pair{x.first, x.second} < std::pair{y.first, y.second};
      });
  return coverage;
}

CalibrationCoverage GlobalCoverage(const Dataset& dataset,
                                   const GlobalConfig& config) {
  config.Check();
  const DatasetManifest& m = dataset.manifest;
  const ShellLayout layout(m.shell, m.sensor);
  const ViewIndex index(dataset.board, dataset.observations, m.eyes);
  // Exposures with a board pose: some eye sees enough corners for PnP.
  std::vector<char> posed(std::max(m.exposures, 0), 0);
  for (int eye = 1; eye <= m.eyes; ++eye) {
    for (const View& view : index.ViewsOfEye(eye)) {
      if (static_cast<int>(view.corner_ids.size()) >=
          config.min_corners_per_exposure) {
        posed[view.exposure] = 1;
      }
    }
  }
  CalibrationCoverage coverage;
  for (int eye = 1; eye <= m.eyes; ++eye) {
    const std::string problem = config.SupportProblem(
        SupportOfEye(index, eye, posed, config.min_corners_per_exposure));
    if (!problem.empty()) {
      coverage.eyes.push_back({eye, 0, problem});
      continue;
    }
    if (config.fix_intrinsics) {
      ZhangPairsOptions zhang;
      const int views =
          QualifyingViews(index, eye, config.min_markers_per_view);
      if (views < zhang.min_views_per_eye) {
        coverage.eyes.push_back(
            {eye, 0,
             "fixed intrinsics come from Zhang's method, which has only " +
                 std::to_string(views) + " views with >= " +
                 std::to_string(config.min_markers_per_view) +
                 " whole markers (needs " +
                 std::to_string(zhang.min_views_per_eye) + ")"});
      }
    }
  }
  AddUnlinkedEyes(index, config, m.eyes, coverage);
  if (static_cast<int>(coverage.eyes.size()) == m.eyes) {
    coverage.fatal =
        "no eye can be calibrated: none has " +
        std::to_string(config.min_views_per_eye) +
        " views of >= " + std::to_string(config.min_corners_per_exposure) +
        " corners in exposures where one eye sees >= " +
        std::to_string(config.min_corners_per_exposure) + " corners (" +
        std::to_string(dataset.observations.size()) + " observations" +
        DegenerateViewsNote(index) + ")";
  } else if (!config.shell_prior) {
    const int centre = layout.CentreEyeId();
    for (const CoverageGap& gap : coverage.eyes) {
      if (gap.first != centre) continue;
      coverage.fatal =
          "variant no-shell-prior fixes the gauge by the centre "
          "eye " +
          std::to_string(centre) + ", which cannot be calibrated (" +
          gap.reason + ")";
    }
    if (coverage.fatal.empty()) {
      coverage.fatal =
          SeparateGroupsProblem(index, EyesWithoutGaps(coverage, m.eyes),
                                centre, config.min_corners_per_exposure);
    }
  }
  AddPairsOfMissingEyes(layout, coverage);
  return coverage;
}

}  // namespace omma
