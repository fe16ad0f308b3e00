// A calibration judged against the true unit it came from (docs/validation.md):
// per-eye intrinsic errors, per-pair extrinsic errors, triangle loop closure
// and reprojection RMS per ring, with their summary statistics. Reports
// (JSON and text tables) are in eval/calibration_report.h.
#ifndef OMMA_EVAL_CALIBRATION_ERRORS_H_
#define OMMA_EVAL_CALIBRATION_ERRORS_H_

#include <array>
#include <string>
#include <vector>

#include "model/calibration.h"
#include "model/camera_unit.h"

namespace omma {

// Summary of n values. median: the middle value, the mean of the two middle
// ones for even n. p95: nearest rank, the ceil(0.95 n)-th smallest value
// (1-based), so always one of the values; the max for n < 20. All zero when
// n = 0 (written as null in reports).
struct SummaryStats {
  int count = 0;
  double median = 0.0;
  double p95 = 0.0;
  double max = 0.0;
};
// Non-finite values are left out.
SummaryStats Summarize(std::vector<double> values);

// One eye of the layout. The error fields are meaningful only when
// `calibrated`; relative errors are signed (estimate / truth - 1), principal
// point errors are estimate - truth.
struct EyeError {
  int id = 0;
  int ring = 0;
  bool calibrated = false;
  // RMS over the grid points of the true eye's sub-image disc of
  //   | project_estimate(unproject_truth(p)) - p |,
  // directions in the eye's own frame, no pose involved. NaN when no grid
  // point could be mapped (then left out of the statistics).
  double projection_error_px = 0.0;
  double projection_max_px = 0.0;  // the largest of those displacements
  int grid_points = 0;             // grid points inside the disc
  int grid_points_failed = 0;      // unprojection or projection failed
  double fx_relative_error = 0.0;
  double fy_relative_error = 0.0;
  double cx_error_px = 0.0;
  double cy_error_px = 0.0;
  double principal_point_error_px = 0.0;  // |(cx, cy)_est - (cx, cy)_true|
  // Eye centre (eye_from_rig.InverseTranslation(), mm) estimate - truth,
  // both in their own rig frame with no alignment: for the global method
  // both are the shell frame; for zhang-pairs the rig is chained from the
  // centre eye's nominal pose, so the error includes that choice of frame.
  // NaN when the calibration has no pose for the eye (an eye the
  // zhang-pairs spanning tree did not reach, rig_frame.eyes_without_pose).
  std::array<double, 3> position_delta_mm{};
  double position_error_mm = 0.0;  // |position_delta_mm|
  // From the calibration itself (EyeCalibration).
  double rms_px = 0.0;
  int corners_used = 0;
};

// The depths (mm) at which the pair disparity error is measured: 2, 5 and
// 10 m (report keys disparity_error_2m_px, _5m_px, _10m_px).
constexpr int kDisparityDistanceCount = 3;
constexpr std::array<double, kDisparityDistanceCount> kDisparityDistancesMm = {
    2000.0, 5000.0, 10000.0};
// "2m", "5m", "10m": the distance's part of the report keys; the summaries
// of CalibrationErrors are named for them.
static_assert(kDisparityDistanceCount == 3,
              "CalibrationErrors has one disparity summary per distance");
std::string DisparityDistanceName(int k);

// One adjacent pair of the layout (first < second): rotation angle and
// translation norm of  true_second_from_first^-1 * estimated_second_from_first.
struct PairError {
  int first = 0;
  int second = 0;
  bool calibrated = false;
  double rotation_error_deg = 0.0;
  double translation_error_mm = 0.0;
  // Disparity error at each depth d of kDisparityDistancesMm: over a grid
  // of the true first eye's disc (the projection error's grid), pixel p is
  // unprojected with the true first eye to the point at depth d along its
  // z axis and projected into the true second eye (q), and likewise with
  // the estimate: unprojected with the estimated first eye, at depth d
  // along the estimated eye's z, through the estimated second_from_first
  // (Calibration::PairPose) into the estimated second eye (q'). The value
  // is sqrt(mean |q' - q|^2) over the points whose true q lies in the true
  // second eye's disc; NaN when there is none (or the pair or an eye is
  // not calibrated), and then left out of the statistics. It judges what
  // stereo needs, the predicted correspondence, so a principal point error
  // that a rotation of the eye compensates costs next to nothing.
  std::array<double, kDisparityDistanceCount> disparity_error_px{};
  std::array<int, kDisparityDistanceCount> disparity_points{};  // counted
  // What the estimate's own covariance predicts for that error: the RMS
  // over its first eye's disc (the 38 px grid of measure/pair_disparity.h) of
  // the first-order 1-sigma length of q' - q, sqrt(2) times
  // PredictedDisparitySigma (each eye's joint covariance and their
  // cross-covariance). NaN when the estimate has no covariances (zhang-
  // pairs) or the error is NaN.
  std::array<double, kDisparityDistanceCount> disparity_predicted_px{};
};

// A triangle of mutually adjacent eyes a < b < c whose three pairs are
// calibrated: (c_from_a)^-1 * c_from_b * b_from_a through the pair table.
struct LoopError {
  int a = 0, b = 0, c = 0;
  double rotation_closure_deg = 0.0;
  double translation_closure_mm = 0.0;
};

// Reprojection RMS of the calibrated eyes of one ring, corner-weighted:
//   sqrt(sum rms_i^2 corners_i / sum corners_i)   (the paper's Fig. 6).
struct RingRms {
  int ring = 0;
  int eyes_calibrated = 0;
  long corners = 0;
  double rms_px = 0.0;  // 0 when the ring has no corners (null in reports)
};

struct CalibrationErrors {
  std::string method;
  std::string dataset;
  // Where truth and calibration were read from, when from files (reports
  // only; empty for in-memory evaluations).
  std::string truth_file;
  std::string calibration_file;
  double grid_step_px = 0.0;

  int eyes_total = 0;
  int eyes_calibrated = 0;
  int pairs_total = 0;
  int pairs_calibrated = 0;
  int loops_total = 0;   // triangles of the layout
  int loops_closed = 0;  // triangles with all three pairs calibrated

  std::vector<EyeError> eyes;    // every eye, id order
  std::vector<PairError> pairs;  // every adjacent pair, (first, second) order
  std::vector<LoopError> loops;  // closed triangles only, (a, b, c) order

  // Over calibrated eyes / pairs and closed loops. Relative and principal
  // point errors are summarised by magnitude (|fx_est / fx_true - 1|, ...).
  SummaryStats projection_error_px;
  SummaryStats fx_relative_error;
  SummaryStats fy_relative_error;
  SummaryStats principal_point_error_px;
  SummaryStats position_error_mm;  // over eyes with a pose (finite values)
  SummaryStats pair_rotation_error_deg;
  SummaryStats pair_translation_error_mm;
  // Over the pairs with a finite disparity error at 2, 5 and 10 m.
  SummaryStats pair_disparity_error_2m_px;
  SummaryStats pair_disparity_error_5m_px;
  SummaryStats pair_disparity_error_10m_px;
  // The predicted disparity errors over the pairs that have one, and
  // z_rms = sqrt(mean (error / predicted)^2) over them per distance: 1 when
  // the covariance is honest (NaN without predictions).
  SummaryStats pair_disparity_predicted_2m_px;
  SummaryStats pair_disparity_predicted_5m_px;
  SummaryStats pair_disparity_predicted_10m_px;
  std::array<double, kDisparityDistanceCount> pair_disparity_z_rms{};
  SummaryStats loop_rotation_closure_deg;
  SummaryStats loop_translation_closure_mm;
  std::vector<RingRms> rings;  // ring 0 (centre eye) .. K
  // Over every calibrated eye's corners; equals Calibration::ReprojectionRms.
  double reprojection_rms_px = 0.0;
};

struct EvaluationOptions {
  // Spacing of the square pixel grid, centred on the true sub-image disc
  // centre, on which the intrinsic projection error and the pair disparity
  // error (over the pair's first eye) are sampled.
  double grid_step_px = 5.0;
  void Check() const;  // throws std::invalid_argument
};

// Throws std::invalid_argument when the calibration is not of a unit with
// the truth's layout (eye count, eye table).
// Throws std::invalid_argument "calibration does not match the truth: ..."
// unless `estimate` calibrates a unit of `truth`'s layout (eyes, rings,
// sensor size, one entry per eye in id order).
void CheckSameLayout(const CameraUnit& truth, const Calibration& estimate);

CalibrationErrors EvaluateCalibration(
    const CameraUnit& truth, const Calibration& estimate,
    const EvaluationOptions& options = EvaluationOptions());

// Fills the counts, statistics, per-ring and overall RMS of `errors` from
// its rows (eyes, pairs, loops); loops_total is not derived. Both
// EvaluateCalibration and CalibrationErrorsFromJson end with it, so a report's
// summaries are always those of its rows.
void SummarizeRows(CalibrationErrors* errors);

}  // namespace omma

#endif  // OMMA_EVAL_CALIBRATION_ERRORS_H_
