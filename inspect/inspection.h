// Judging a calibration without truth (omma inspect, docs/inspect.md): per
// eye, the residuals of every corner it used, the outliers, the coverage
// of its disc, the predicted uncertainties of its parameters, of its
// projections and of the 3D points it measures, a verdict with its reason
// and capture advice; over the unit, the shell prior's spread estimated
// from the data and a cross-validation between two halves of the
// exposures. Reads the dataset and the calibration only, never a truth.
#ifndef OMMA_INSPECT_INSPECTION_H_
#define OMMA_INSPECT_INSPECTION_H_

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "measure/pair_disparity.h"
#include "model/calibration.h"
#include "model/dataset.h"

namespace omma {

struct InspectionOptions {
  // Residuals: corners beyond outlier_sigmas robust sigmas (1.4826 MAD of
  // every residual component of the unit) are the outliers; a view counts
  // as an exposure used with at least min_corners_per_view inliers.
  double outlier_sigmas = 5.0;
  int min_corners_per_view = 20;
  // Coverage: the fraction of the disc's area within
  // coverage_radius_fraction * disc radius of an inlier corner.
  double coverage_radius_fraction = 0.1;
  // Verdicts (docs/inspect.md): few-exposures below min_exposures;
  // poor-coverage below min_coverage; high-residual when the eye's inlier
  // RMS exceeds high_residual_ratio times the unit's median eye RMS, or
  // the calibration's own RMS (outliers it kept included) that many times
  // the unit's robust sigma, or the
  // RMS of its views' mean-residual z-scores exceeds max_view_bias_z (a
  // systematic shift of whole views: a moved lens, a bad board pose);
  // cross-validation when the RMS over its pairs of measured / predicted
  // half-to-half disparity difference exceeds max_cross_validation_ratio.
  int min_exposures = 6;
  double min_coverage = 0.75;
  double high_residual_ratio = 1.5;
  double max_view_bias_z = 3.0;
  double max_cross_validation_ratio = 3.0;
  // Projection uncertainty: distances (mm; infinity allowed).
  std::vector<double> projection_distances_mm = {
      2000.0, 10000.0, std::numeric_limits<double>::infinity()};
  double projection_grid_px = 38.0;
  // Predicted 3D error: a spot offset_deg off each eye's axis towards its
  // measurement unit (measure/spot_points.h's geometry) at every
  // distance, centroid sigma spot_sigma_px, propagated through the
  // calibration's covariances by measure/triangulation.h.
  std::vector<double> error_distances_m = {0.5, 0.8, 1.2,  2.0,  3.0, 3.2,
                                           5.0, 7.0, 10.0, 14.0, 20.0};
  double spot_offset_deg = 2.5;
  double spot_sigma_px = 0.003;
  // Cross-validation: two global (or zhang-pairs) calibrations of the even
  // and the odd exposures, compared at these distances.
  bool cross_validation = true;
  std::vector<double> cross_validation_distances_mm = {3000.0, 10000.0};
  int threads = 2;

  void Check() const;  // throws std::invalid_argument naming the field
};

// One corner an eye used, as the calibration explains it.
struct CornerResidual {
  int exposure = 0;
  int grid_row = 0;
  int grid_col = 0;
  Eigen::Vector2d observed = Eigen::Vector2d::Zero();
  Eigen::Vector2d residual = Eigen::Vector2d::Zero();  // projected - observed
  bool outlier = false;
};

// A predicted-error curve of one triangulation method.
struct ErrorCurve {
  std::string method;             // "nview", "avg-binocular"
  std::vector<double> error_pct;  // 1 sigma of d / d, per distance; NaN
                                  // where the spot is not measurable
  std::optional<double> distance_at_1pct_m;  // first crossing, log-linear
  std::optional<double> distance_at_5pct_m;
};

struct EyeInspection {
  int eye = 0;
  bool calibrated = false;
  std::string verdict;               // "ok" or the first reason
  std::vector<std::string> reasons;  // every reason, ordered as in options
  std::vector<std::string> advice;   // capture advice, one line each
  int exposures_used = 0;
  int corners_used = 0;  // inliers
  double rms_px = 0.0;   // inliers, per component
  // The calibration's own RMS over the corners it used (EyeCalibration):
  // with the outliers a method without rejection kept (zhang-pairs).
  double calibration_rms_px = 0.0;
  double view_bias_z = 0.0;
  std::vector<CornerResidual> corners;  // every corner of a used view
  double coverage = 0.0;
  cv::Mat coverage_map;  // CV_8U window-sized: 255 covered, 128 uncovered
                         // disc, 0 outside the disc
  // Where the uncovered part of the disc lies: its centroid (upright px).
  std::optional<Eigen::Vector2d> uncovered_centroid;
  // Predicted 1-sigma errors (when the calibration has covariances).
  bool has_uncertainty = false;
  double sigma_fx_px = 0.0;
  double sigma_cx_px = 0.0;
  double sigma_cy_px = 0.0;
  double sigma_rotation_deg = 0.0;  // norm of the rotation sigmas
  double sigma_position_mm = 0.0;   // norm of the centre sigmas
  // Projection uncertainty per distance: median and largest over the
  // disc grid of the per-coordinate 1-sigma (sqrt(trace / 2)), and the
  // grid's values (projection_grid, same order).
  std::vector<double> projection_sigma_median_px;
  std::vector<double> projection_sigma_max_px;
  std::vector<std::vector<double>> projection_sigma_map_px;
  std::vector<Eigen::Vector2d> projection_grid;
  std::vector<ErrorCurve> error_curves;
  double cross_validation_ratio = 0.0;  // 0 when not run / no pair
  int outliers() const;
};

struct ShellPriorCheck {
  bool available = false;  // the calibration has a shell prior estimate
  double stated_position_sigma_mm = 0.0;
  double estimated_position_sigma_mm = 0.0;
  double stated_axis_sigma_deg = 0.0;
  double estimated_axis_sigma_deg = 0.0;
};

struct CrossValidationPair {
  PairDisparityDifference difference;
  double z() const {
    return difference.predicted_px > 0
               ? difference.rms_px / difference.predicted_px
               : 0.0;
  }
};

struct CrossValidation {
  bool run = false;
  std::string note;                        // why not, or how
  std::vector<CrossValidationPair> pairs;  // every pair at every distance
  // RMS of measured / predicted over the pairs, per distance (1 when the
  // covariances are honest), and the median measured difference.
  std::vector<double> distances_mm;
  std::vector<double> z_rms;
  std::vector<double> median_difference_px;
  double half_seconds[2] = {0.0, 0.0};
  // How the halves were solved: the strategy and the options record of
  // the calibration inspected, read back whole (calib/strategy.h).
  std::string strategy;
  nlohmann::json half_options;
};

struct PooledErrorCurve {
  std::string method;
  std::vector<double> median_error_pct;  // over eyes, per distance
  std::optional<double> distance_at_1pct_m;
  std::optional<double> distance_at_5pct_m;
};

struct Inspection {
  std::string dataset;
  std::string calibration_method;
  double robust_sigma_px = 0.0;
  double median_eye_rms_px = 0.0;
  double median_calibration_rms_px = 0.0;
  double median_view_bias_z = 0.0;
  double median_board_distance_mm = 0.0;
  std::vector<EyeInspection> eyes;  // index id - 1
  ShellPriorCheck shell_prior;
  std::vector<double> error_distances_m;
  std::vector<PooledErrorCurve> pooled_error;
  CrossValidation cross_validation;
  std::vector<std::string> advice;  // the unit's capture advice
  std::vector<double> projection_distances_mm;
  double seconds = 0.0;
  int OkCount() const;
};

using InspectionProgress = std::function<void(const std::string&)>;

// Throws std::invalid_argument when the calibration is not of the
// dataset's unit (eye count).
Inspection InspectCalibration(const Dataset& dataset,
                              const Calibration& calibration,
                              const InspectionOptions& options,
                              const InspectionProgress& progress = nullptr);

// Format "omma.inspection" v1 (docs/formats.md).
nlohmann::json InspectionToJson(const Inspection& inspection,
                                const InspectionOptions& options);

// The dataset with only the exposures of one parity (0 even, 1 odd): the
// halves of the cross-validation.
Dataset DatasetHalf(const Dataset& dataset, int parity);

}  // namespace omma

#endif  // OMMA_INSPECT_INSPECTION_H_
