// What a calibration cannot determine, predicted from the views before any
// solve: the same counting rules the solvers apply (zhang_pairs.h,
// global_ba.h), so that an under-determined dataset fails in a second, by
// eye and pair, instead of after the whole solve. The solvers still report
// anything that fails later (a fit that does not converge).
#ifndef OMMA_CALIB_COVERAGE_H_
#define OMMA_CALIB_COVERAGE_H_

#include <string>
#include <vector>

#include "calib/global_ba.h"
#include "calib/zhang_pairs.h"
#include "model/dataset.h"

namespace omma {

struct CoverageGap {
  int first = 0;   // the eye, or the pair's first eye
  int second = 0;  // the pair's second eye; 0 for an eye
  std::string reason;
  // "eye 5" or "pair 5-6".
  std::string Name() const;
};

struct CalibrationCoverage {
  std::vector<CoverageGap> eyes;   // ascending id
  std::vector<CoverageGap> pairs;  // in the layout's pair order
  // Non-empty when nothing can be solved at all (no eye determined, or the
  // gauge's eye undetermined): the run fails whatever --allow_missing says.
  std::string fatal;
  int GapCount() const { return static_cast<int>(eyes.size() + pairs.size()); }
};

// zhang-pairs: an eye needs min_views_per_eye views with at least
// min_markers_per_view whole markers; a pair needs both eyes and
// min_views_per_pair views with min_common_corners common corners.
CalibrationCoverage ZhangPairsCoverage(const Dataset& dataset,
                                       const ZhangPairsOptions& options);

// global: an exposure has a board pose when one eye sees
// min_corners_per_exposure corners in it; an eye needs min_corners_per_eye
// corners and min_views_per_eye views of min_corners_per_exposure corners
// in such exposures (GlobalConfig::SupportProblem; with fixed intrinsics,
// also Zhang's views);
// a pair needs both eyes. With the shell prior an eye must share an
// exposure with another (GlobalConfig::UnlinkedEyes: the prior holds no
// roll). Without it the centre eye fixes the gauge, so it must be
// determined, and the determined eyes must connect through shared views
// (SeparateGroupsProblem; otherwise fatal, the groups listed).
CalibrationCoverage GlobalCoverage(const Dataset& dataset,
                                   const GlobalConfig& config);

}  // namespace omma

#endif  // OMMA_CALIB_COVERAGE_H_
