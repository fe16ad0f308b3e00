#include "datasets-synthetic/corner_simulator.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "datasets-synthetic/visibility.h"

namespace omma {

namespace {

// One simulated corner of a view before it is written.
struct ViewCorner {
  int corner = 0;
  Eigen::Vector2d pixel;
  bool outlier = false;
  bool wrong_id = false;
};

// Gives corners of one view the id of a grid neighbour (see the header).
void SwapIds(const Board& board, double fraction, std::mt19937_64& rng,
             std::vector<ViewCorner>& corners) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::uniform_int_distribution<int> direction(0, 3);
  const int row_step[4] = {1, -1, 0, 0};
  const int col_step[4] = {0, 0, 1, -1};
  for (size_t i = 0; i < corners.size(); ++i) {
    if (uniform(rng) >= fraction || corners[i].wrong_id) continue;
    const int d = direction(rng);
    const int row = board.CornerRow(corners[i].corner) + row_step[d];
    const int col = board.CornerCol(corners[i].corner) + col_step[d];
    if (row < 0 || col < 0 || row > board.rows() || col > board.cols()) {
      continue;
    }
    const int neighbour = board.CornerId(row, col);
    ViewCorner* other = nullptr;
    for (ViewCorner& c : corners) {
      if (c.corner == neighbour) other = &c;
    }
    if (other != nullptr && other->wrong_id) continue;
    if (other != nullptr) {
      other->corner = corners[i].corner;
      other->wrong_id = true;
    }
    corners[i].corner = neighbour;
    corners[i].wrong_id = true;
  }
  std::sort(corners.begin(), corners.end(),
            [](const ViewCorner& a, const ViewCorner& b) {
              return a.corner < b.corner;
            });
}

}  // namespace

SimulatedObservations SimulateCorners(
    const CameraUnit& unit, const std::vector<Eigen::Vector2d>& detection_bias,
    const Board& board, const BoardWarp& warp,
    const std::vector<PlannedExposure>& exposures,
    const ObservationConfig& config, uint64_t seed) {
  std::mt19937_64 rng(StreamSeed(seed, RandomStream::kObservations));
  std::mt19937_64 wrong_id_rng(StreamSeed(seed, RandomStream::kWrongIds));
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double max_obliquity = DegToRad(config.max_obliquity_deg);

  SimulatedObservations out;
  out.observed_exposures_per_eye.assign(unit.EyeCount(), 0);
  std::vector<ViewCorner> corners;
  for (size_t e = 0; e < exposures.size(); ++e) {
    const PlacedBoard placed(board, warp, exposures[e].rig_from_board);
    for (const Eye& eye : unit.eyes()) {
      const EyeView view = ViewFromEye(eye, placed, max_obliquity);
      if (view.whole_marker_count == 0) continue;
      corners.clear();
      for (int corner = 0; corner < board.CornerCount(); ++corner) {
        if (!view.visible[corner] || !view.Detectable(board, corner)) continue;
        Eigen::Vector2d pixel =
            view.pixel[corner] + detection_bias[eye.id - 1] +
            config.noise_px * Eigen::Vector2d(normal(rng), normal(rng));
        const double dropout_draw = uniform(rng);
        const double outlier_draw = uniform(rng);
        if (dropout_draw < config.dropout_fraction) continue;
        const bool outlier = outlier_draw < config.outlier_fraction;
        if (outlier) {
          const double magnitude =
              config.outlier_min_px +
              (config.outlier_max_px - config.outlier_min_px) * uniform(rng);
          const double angle = 2.0 * M_PI * uniform(rng);
          pixel +=
              magnitude * Eigen::Vector2d(std::cos(angle), std::sin(angle));
        }
        corners.push_back({corner, pixel, outlier, false});
      }
      if (config.wrong_id_fraction > 0) {
        SwapIds(board, config.wrong_id_fraction, wrong_id_rng, corners);
      }
      for (const ViewCorner& c : corners) {
        if (c.outlier) out.outlier_rows.push_back(out.observations.size());
        if (c.wrong_id) out.wrong_id_rows.push_back(out.observations.size());
        Observation o;
        o.exposure = static_cast<int>(e);
        o.eye = eye.id;
        o.grid_row = board.CornerRow(c.corner);
        o.grid_col = board.CornerCol(c.corner);
        o.pixel = c.pixel;
        out.observations.push_back(o);
      }
      if (!corners.empty()) ++out.observed_exposures_per_eye[eye.id - 1];
    }
  }
  return out;
}

}  // namespace omma
