#include "measure/predicted_error.h"

#include <algorithm>
#include <cmath>

#include "measure/pair_disparity.h"

namespace omma {

std::vector<SubImageSpot> SimulatedSpots(const CameraUnit& unit,
                                         const Eigen::Vector3d& point,
                                         double sigma_px) {
  std::vector<SubImageSpot> spots;
  for (const Eye& eye : unit.eyes()) {
    SubImageSpot spot;
    spot.eye = eye.id;
    const std::optional<Eigen::Vector2d> pixel =
        ProjectInDisc(eye, eye.eye_from_rig * point);
    if (pixel) {
      spot.status = SpotStatus::kFound;
      spot.upright_px = *pixel;
      spot.raw_px = eye.sub_image.UprightToRaw(*pixel);
      spot.sigma_px = Eigen::Vector2d::Constant(sigma_px);
      spot.edge_distance_px = eye.sub_image.radius_px -
                              (*pixel - eye.sub_image.UprightCentre()).norm();
      spot.at_disc_edge = spot.edge_distance_px < kSpotEdgeMarginPx;
    }
    spots.push_back(spot);
  }
  return spots;
}

std::optional<double> Crossing(const std::vector<double>& distances,
                               const std::vector<double>& values,
                               double level) {
  int best = -1;
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i]) && (best < 0 || values[i] < values[best])) {
      best = static_cast<int>(i);
    }
  }
  if (best < 0) return std::nullopt;
  if (values[best] >= level) return 0.0;
  int previous = best;
  for (size_t i = best + 1; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) continue;
    if (values[i] >= level) {
      const double x0 = std::log(distances[previous]);
      const double x1 = std::log(distances[i]);
      const double y0 = std::log(std::max(values[previous], 1e-12));
      const double y1 = std::log(values[i]);
      const double t = (std::log(level) - y0) / (y1 - y0);
      return std::exp(x0 + t * (x1 - x0));
    }
    previous = static_cast<int>(i);
  }
  return std::nullopt;
}

}  // namespace omma
