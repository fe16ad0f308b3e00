#include "datasets-synthetic/corner_simulator.h"

#include <cmath>
#include <random>

#include "datasets-synthetic/visibility.h"

namespace omma {

SimulatedObservations SimulateCorners(
    const CameraUnit& unit, const std::vector<Eigen::Vector2d>& detection_bias,
    const Board& board, const BoardWarp& warp,
    const std::vector<PlannedExposure>& exposures,
    const ObservationConfig& config, uint64_t seed) {
  std::mt19937_64 rng(StreamSeed(seed, RandomStream::kObservations));
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double max_obliquity = DegToRad(config.max_obliquity_deg);

  SimulatedObservations out;
  out.observed_exposures_per_eye.assign(unit.EyeCount(), 0);
  for (size_t e = 0; e < exposures.size(); ++e) {
    const PlacedBoard placed(board, warp, exposures[e].rig_from_board);
    for (const Eye& eye : unit.eyes()) {
      const EyeView view = ViewFromEye(eye, placed, max_obliquity);
      if (view.whole_marker_count == 0) continue;
      bool any = false;
      for (int corner = 0; corner < board.CornerCount(); ++corner) {
        if (!view.visible[corner] || !view.Detectable(board, corner)) continue;
        Eigen::Vector2d pixel =
            view.pixel[corner] + detection_bias[eye.id - 1] +
            config.noise_px * Eigen::Vector2d(normal(rng), normal(rng));
        const double dropout_draw = uniform(rng);
        const double outlier_draw = uniform(rng);
        if (dropout_draw < config.dropout_fraction) continue;
        if (outlier_draw < config.outlier_fraction) {
          const double magnitude =
              config.outlier_min_px +
              (config.outlier_max_px - config.outlier_min_px) * uniform(rng);
          const double angle = 2.0 * M_PI * uniform(rng);
          pixel +=
              magnitude * Eigen::Vector2d(std::cos(angle), std::sin(angle));
          out.outlier_rows.push_back(out.observations.size());
        }
        Observation o;
        o.exposure = static_cast<int>(e);
        o.eye = eye.id;
        o.grid_row = board.CornerRow(corner);
        o.grid_col = board.CornerCol(corner);
        o.pixel = pixel;
        out.observations.push_back(o);
        any = true;
      }
      if (any) ++out.observed_exposures_per_eye[eye.id - 1];
    }
  }
  return out;
}

}  // namespace omma
