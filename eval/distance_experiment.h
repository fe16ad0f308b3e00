// The paper's laser experiment (section 3.2) on a unit with known truth: a
// spot near an eye's optical axis at distances 0.8 .. 4.0 m, rendered through
// the true unit, found by the spot detector (no shortcut from the truth),
// addressed to its measurement unit and triangulated by every method with
// every calibration, and with the true calibration (the floor).
//
// Per (eye, distance, method, calibration), over the repeats (new noise
// each):
//   p = | d_measured / d_true - 1 | * 100 %   (paper eq. 7; d_measured =
//       |P| in n2's frame, d_true the spot's distance from the eye's
//       optical centre, l0 - l1 in the paper)
//   mean_error_pct   the mean of p over the repeats;
//   limit_error_pct  3 sigma of the signed relative error over the repeats
//                    (the paper's "limit error");
//   predicted_error_pct  100 sigma_d / d from the covariance propagated
//                    from the centroid sigmas and, where the calibration
//                    has them, its covariances (each eye's joint
//                    covariance and the cross-covariances between the
//                    eyes of the unit), first repeat;
//   predicted_pixel_error_pct  the same from the centroid sigmas alone.
// A calibration without covariances (zhang-pairs: OpenCV's stereo
// calibration gives none) predicts only the pixel part, so its systematic
// error is not predicted.
#ifndef OMMA_EVAL_DISTANCE_EXPERIMENT_H_
#define OMMA_EVAL_DISTANCE_EXPERIMENT_H_

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "datasets-synthetic/spot_renderer.h"
#include "measure/spot_centroid.h"
#include "measure/spot_points.h"
#include "measure/triangulation.h"
#include "model/calibration.h"

namespace omma {

// Where the spot is: offset_deg off the eye's optical axis towards the
// neighbour n3 that gives the eye a complete measurement unit (lowest id
// among those). With a 14 degree field and a 7 degree pitch, a spot exactly
// on the axis would sit on the edges of the neighbours' sub-image discs
// (cut, biased, or missed); 2.5 degrees puts it 4.5 degrees from n3's axis
// and about 6.1 degrees from n1's and n4's, inside all four discs.
struct DistanceExperimentConfig {
  // Bounds of the work (docs/reliability.md): the experiment renders and
  // measures eyes x distances x repeats spot images, a few tens of
  // milliseconds each.
  static constexpr double kMaxDistanceM = 10000.0;
  static constexpr int kMaxDistances = 1000;
  static constexpr int kMaxRepeats = 10000;
  static constexpr int kMaxSpotImages = 100000;

  std::vector<int> eyes = {127, 25, 71};  // centre, middle, marginal
  double offset_deg = 2.5;
  double first_m = 0.8;
  double last_m = 4.0;
  double step_m = 0.4;
  int repeats = 5;
  uint64_t seed = 1;
  // Workers over the (eye, distance) items; the rows do not depend on it.
  int threads = 1;
  SpotRenderConfig render;
  SpotDetectionOptions detection;
  // Throws std::invalid_argument naming the field or the limit.
  void Check() const;
  // first_m, first_m + step_m, ... up to last_m.
  double DistanceCount() const;
};

struct NamedCalibration {
  std::string label;  // e.g. "zhang-pairs", "global", "truth"
  Calibration calibration;
};

struct DistanceRow {
  int eye = 0;
  double distance_m = 0.0;
  std::string method;
  std::string calibration;
  int repeats = 0;  // repeats that gave a point
  double mean_error_pct = 0.0;
  double limit_error_pct = 0.0;
  double predicted_error_pct = 0.0;
  double predicted_pixel_error_pct = 0.0;
  double mean_signed_error_pct = 0.0;
  std::vector<double> errors_pct;         // p of every repeat
  std::vector<double> signed_errors_pct;  // d_measured / d_true - 1, %
  std::string failure;                    // when no repeat gave a point
};

using DistanceProgress = std::function<void(const std::string&)>;

// `truth` renders the spots; `calibrations` measure them.
std::vector<DistanceRow> RunDistanceExperiment(
    const CameraUnit& truth, const std::vector<NamedCalibration>& calibrations,
    const DistanceExperimentConfig& config,
    const DistanceProgress& progress = nullptr);

// The paper's eyes on its 6-ring unit (centre 127, middle 25, marginal 71);
// on another unit the centre eye and the first eyes with a complete
// measurement unit in its middle ring and in its last ring but one.
std::vector<int> DefaultExperimentEyes(const CameraUnit& unit);

// Is the predicted error honest? Per (distance, method, calibration), over
// every eye and repeat, z = signed error / predicted sigma; if the
// propagated covariance is right, z has unit variance and
//   z_rms = sqrt(mean z^2)
// is 1 (within about 1/sqrt(2 n) for n independent measurements; the
// repeats of one eye share its calibration error, so count eyes, not
// measurements, as independent). One eye's error is one draw: its ratio
// to the prediction is often far from 1 even when the prediction is right,
// which is why the check pools the eyes.
struct ConsistencyRow {
  double distance_m = 0.0;
  std::string method;
  std::string calibration;
  int eyes = 0;
  int measurements = 0;
  double z_rms = 0.0;
  bool Agrees(double factor) const {
    return z_rms <= factor && z_rms >= 1.0 / factor;
  }
};
std::vector<ConsistencyRow> PredictionConsistency(
    const std::vector<DistanceRow>& rows);

nlohmann::json DistanceRowsToJson(const std::vector<DistanceRow>& rows,
                                  const DistanceExperimentConfig& config);
std::string DistanceRowsToCsv(const std::vector<DistanceRow>& rows);

}  // namespace omma

#endif  // OMMA_EVAL_DISTANCE_EXPERIMENT_H_
