#include "eval/distance_experiment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <stdexcept>
#include <tuple>

#include "measure/measurement_unit.h"
#include "measure/spot_points.h"
#include "measure/spot_views.h"
#include "model/parallel.h"

namespace omma {
namespace {

const TriangulationMethod kMethods[] = {TriangulationMethod::kBinocular,
                                        TriangulationMethod::kAveragedBinocular,
                                        TriangulationMethod::kNView};

double Mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return v.empty() ? 0.0 : sum / v.size();
}

double StandardDeviation(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = Mean(v);
  double sum = 0.0;
  for (double x : v) sum += (x - m) * (x - m);
  return std::sqrt(sum / (v.size() - 1));
}

}  // namespace

void DistanceExperimentConfig::Check() const {
  if (eyes.empty()) throw std::invalid_argument("eyes: expected at least one");
  if (!(first_m > 0) || !(last_m >= first_m) || !(step_m > 0) ||
      !(last_m <= kMaxDistanceM)) {
    throw std::invalid_argument(
        "distances: expected 0 < first <= last <= " +
        std::to_string(static_cast<int>(kMaxDistanceM)) + " m, step > 0");
  }
  if (!(DistanceCount() <= kMaxDistances)) {
    throw std::invalid_argument(
        "distances: " + FormatNumber(first_m) + " to " + FormatNumber(last_m) +
        " m in steps of " + FormatNumber(step_m) + " m are " +
        FormatNumber(DistanceCount()) + " distances; the limit is " +
        std::to_string(kMaxDistances) + " (a larger step)");
  }
  if (repeats < 1 || repeats > kMaxRepeats) {
    throw std::invalid_argument("repeats: expected 1 to " +
                                std::to_string(kMaxRepeats));
  }
  if (!(offset_deg >= 0 && offset_deg <= 7)) {
    throw std::invalid_argument("offset_deg: expected 0 to 7 degrees");
  }
  if (threads < 1) throw std::invalid_argument("threads: expected >= 1");
  const double images = static_cast<double>(eyes.size()) * DistanceCount() *
                        static_cast<double>(repeats);
  if (images > kMaxSpotImages) {
    throw std::invalid_argument(
        "the experiment would render " + FormatNumber(images) +
        " spot images (eyes x distances x repeats); the limit is " +
        std::to_string(kMaxSpotImages) + ": fewer eyes, distances or repeats");
  }
}

double DistanceExperimentConfig::DistanceCount() const {
  return std::floor((last_m - first_m) / step_m + 1e-9) + 1;
}

namespace {

// One measurement of a repeat into `row`: the spot addressed to its
// measurement unit in the calibration's unit, triangulated; the first
// repeat also predicts the error (sigma of d = |P - c| along the line of
// sight, from the calibration's and the pixels' covariance).
void MeasureRepeat(const NamedCalibration& calibration,
                   const Triangulator& triangulator,
                   const std::vector<SubImageSpot>& spots,
                   const SubImageSpot& reference, int eye, int method,
                   double distance_mm, bool first_repeat, DistanceRow& row) {
  const AddressedUnit address = AddressMeasurementUnitInEye(
      calibration.calibration.unit, eye, reference.raw_px);
  const std::vector<PointView> views =
      ViewsForMethod(spots, address, kMethods[method]);
  const Point3D p = first_repeat
                        ? triangulator.Triangulate(kMethods[method], views)
                        : triangulator.Estimate(kMethods[method], views);
  const double relative = p.distance_mm / distance_mm - 1.0;
  row.signed_errors_pct.push_back(100.0 * relative);
  row.errors_pct.push_back(100.0 * std::abs(relative));
  if (!first_repeat) return;
  const Eigen::Vector3d centre =
      calibration.calibration.unit.eye(eye).eye_from_rig.InverseTranslation();
  const Eigen::Vector3d u = (p.in_rig - centre).normalized();
  row.predicted_error_pct =
      100.0 * std::sqrt(u.dot(p.covariance * u)) / distance_mm;
  row.predicted_pixel_error_pct =
      100.0 * std::sqrt(u.dot(p.covariance_pixels * u)) / distance_mm;
}

// The spot of a repeat found in every sub-image; `reference` is eye's own
// (null with the failure said when the image does not give it).
std::string FindRepeatSpots(const CameraUnit& truth,
                            const DistanceExperimentConfig& config,
                            const Eigen::Vector3d& point, int eye,
                            uint64_t seed, std::vector<SubImageSpot>& spots,
                            const SubImageSpot*& reference) {
  const RenderedSpot spot = RenderSpots(truth, {point}, config.render, seed);
  spots = FindSpots(spot.raw, truth, config.detection);
  const SpotImageSummary summary = SummariseSpots(spots);
  reference = nullptr;
  for (const SubImageSpot& s : spots) {
    if (s.eye == eye && s.status == SpotStatus::kFound) reference = &s;
  }
  return !summary.ok ? summary.message
         : reference == nullptr
             ? "the spot is not found in eye " + std::to_string(eye)
             : "";
}

// The rows of one eye at one distance: config.repeats spot images, each
// measured by every method with every calibration.
std::vector<DistanceRow> MeasureAtDistance(
    const CameraUnit& truth, const std::vector<NamedCalibration>& calibrations,
    const std::vector<Triangulator>& triangulators,
    const DistanceExperimentConfig& config, int eye, int step) {
  const double distance_m = config.first_m + step * config.step_m;
  const double distance_mm = 1000.0 * distance_m;
  const Eigen::Vector3d point =
      ExperimentSpotPoint(truth, eye, distance_mm, config.offset_deg);
  // here[calibration][method]
  std::vector<std::vector<DistanceRow>> here(calibrations.size(),
                                             std::vector<DistanceRow>(3));
  for (size_t c = 0; c < calibrations.size(); ++c) {
    for (int m = 0; m < 3; ++m) {
      DistanceRow& row = here[c][m];
      row.eye = eye;
      row.distance_m = distance_m;
      row.method = MethodName(kMethods[m]);
      row.calibration = calibrations[c].label;
    }
  }
  for (int repeat = 0; repeat < config.repeats; ++repeat) {
    const uint64_t seed = config.seed + 1000003ull * eye + 1009ull * step +
                          static_cast<uint64_t>(repeat);
    std::vector<SubImageSpot> spots;
    const SubImageSpot* reference = nullptr;
    const std::string failure =
        FindRepeatSpots(truth, config, point, eye, seed, spots, reference);
    for (size_t c = 0; c < calibrations.size(); ++c) {
      for (int m = 0; m < 3; ++m) {
        DistanceRow& row = here[c][m];
        if (!failure.empty()) {
          row.failure = failure;
          continue;
        }
        try {
          MeasureRepeat(calibrations[c], triangulators[c], spots, *reference,
                        eye, m, distance_mm, repeat == 0, row);
        } catch (const std::exception& e) {
          row.failure = e.what();
        }
      }
    }
  }
  std::vector<DistanceRow> rows;
  for (size_t c = 0; c < calibrations.size(); ++c) {
    for (int m = 0; m < 3; ++m) {
      DistanceRow& row = here[c][m];
      row.repeats = static_cast<int>(row.errors_pct.size());
      row.mean_error_pct = Mean(row.errors_pct);
      row.mean_signed_error_pct = Mean(row.signed_errors_pct);
      row.limit_error_pct = 3.0 * StandardDeviation(row.signed_errors_pct);
      if (row.repeats > 0) row.failure.clear();
      rows.push_back(row);
    }
  }
  return rows;
}

}  // namespace

std::vector<DistanceRow> RunDistanceExperiment(
    const CameraUnit& truth, const std::vector<NamedCalibration>& calibrations,
    const DistanceExperimentConfig& config, const DistanceProgress& progress) {
  config.Check();
  for (int eye : config.eyes) truth.eye(eye);  // throws for an unknown eye
  std::vector<Triangulator> triangulators;
  for (const NamedCalibration& c : calibrations) {
    triangulators.emplace_back(c.calibration);
  }
  const int steps = static_cast<int>(config.DistanceCount());
  // One work item per (eye, distance): its spot images are seeded by the
  // item alone, so the rows do not depend on the thread count.
  const size_t items = config.eyes.size() * static_cast<size_t>(steps);
  std::vector<std::vector<DistanceRow>> item_rows(items);
  std::mutex progress_mutex;
  ParallelFor(items, config.threads, [&](size_t item) {
    const int eye = config.eyes[item / steps];
    const int step = static_cast<int>(item % steps);
    item_rows[item] = MeasureAtDistance(truth, calibrations, triangulators,
                                        config, eye, step);
    if (progress) {
      char text[96];
      std::snprintf(text, sizeof(text), "distance: eye %d at %.1f m done", eye,
                    config.first_m + step * config.step_m);
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(text);
    }
  });
  std::vector<DistanceRow> rows;
  for (std::vector<DistanceRow>& r : item_rows) {
    rows.insert(rows.end(), r.begin(), r.end());
  }
  return rows;
}

std::vector<int> DefaultExperimentEyes(const CameraUnit& unit) {
  const ShellLayout& layout = unit.Layout();
  if (layout.shell().rings == 6) return {127, 25, 71};
  std::vector<int> eyes = {layout.CentreEyeId()};
  const std::vector<int> complete = EyesWithCompleteUnits(unit);
  const int rings = layout.shell().rings;
  for (int ring : {(rings + 1) / 2, rings - 1}) {
    for (int id : complete) {
      if (unit.eye(id).ring != ring) continue;
      if (std::find(eyes.begin(), eyes.end(), id) == eyes.end()) {
        eyes.push_back(id);
      }
      break;
    }
  }
  return eyes;
}

std::vector<ConsistencyRow> PredictionConsistency(
    const std::vector<DistanceRow>& rows) {
  std::map<std::tuple<double, std::string, std::string>, ConsistencyRow> groups;
  std::map<std::tuple<double, std::string, std::string>, double> z_squares;
  for (const DistanceRow& r : rows) {
    if (r.signed_errors_pct.empty() || !(r.predicted_error_pct > 0) ||
        !std::isfinite(r.predicted_error_pct)) {
      continue;
    }
    const auto key = std::make_tuple(r.distance_m, r.method, r.calibration);
    ConsistencyRow& g = groups[key];
    g.distance_m = r.distance_m;
    g.method = r.method;
    g.calibration = r.calibration;
    ++g.eyes;
    for (double e : r.signed_errors_pct) {
      z_squares[key] += std::pow(e / r.predicted_error_pct, 2);
      ++g.measurements;
    }
  }
  std::vector<ConsistencyRow> out;
  for (auto& [key, g] : groups) {
    g.z_rms = std::sqrt(z_squares[key] / g.measurements);
    out.push_back(g);
  }
  return out;
}

nlohmann::json DistanceRowsToJson(const std::vector<DistanceRow>& rows,
                                  const DistanceExperimentConfig& config) {
  nlohmann::json list = nlohmann::json::array();
  for (const DistanceRow& r : rows) {
    nlohmann::json row = {
        {"eye", r.eye},
        {"distance_m", r.distance_m},
        {"method", r.method},
        {"calibration", r.calibration},
        {"repeats", r.repeats},
        {"mean_error_pct", r.mean_error_pct},
        {"limit_error_pct", r.limit_error_pct},
        {"predicted_error_pct", r.predicted_error_pct},
        {"predicted_pixel_error_pct", r.predicted_pixel_error_pct},
        {"mean_signed_error_pct", r.mean_signed_error_pct},
        {"errors_pct", r.errors_pct},
        {"signed_errors_pct", r.signed_errors_pct}};
    if (!r.failure.empty()) row["failure"] = r.failure;
    list.push_back(row);
  }
  nlohmann::json consistency = nlohmann::json::array();
  for (const ConsistencyRow& c : PredictionConsistency(rows)) {
    consistency.push_back({{"distance_m", c.distance_m},
                           {"method", c.method},
                           {"calibration", c.calibration},
                           {"eyes", c.eyes},
                           {"measurements", c.measurements},
                           {"z_rms", c.z_rms}});
  }
  return {
      {"format", "omma.distance_experiment"},
      {"version", 1},
      {"eyes", config.eyes},
      {"distances_m", {config.first_m, config.last_m, config.step_m}},
      {"repeats", config.repeats},
      {"offset_deg", config.offset_deg},
      {"seed", config.seed},
      {"limit_error", "3 sigma of the signed relative error over the repeats"},
      {"predicted_error",
       "100 sigma_d / d, first-order from centroid and calibration sigmas"},
      {"render", SpotRenderConfigToJson(config.render)},
      {"rows", list},
      {"consistency", consistency},
      {"consistency_note",
       "z_rms = sqrt(mean over eyes and repeats of (signed error / "
       "predicted sigma)^2); 1 when the propagated covariance is honest"}};
}

std::string DistanceRowsToCsv(const std::vector<DistanceRow>& rows) {
  std::string csv =
      "eye,distance_m,method,calibration,repeats,mean_error_pct,"
      "limit_error_pct,predicted_error_pct,predicted_pixel_error_pct,"
      "mean_signed_error_pct\n";
  char line[256];
  for (const DistanceRow& r : rows) {
    std::snprintf(
        line, sizeof(line), "%d,%.2f,%s,%s,%d,%.6f,%.6f,%.6f,%.6f,%.6f\n",
        r.eye, r.distance_m, r.method.c_str(), r.calibration.c_str(), r.repeats,
        r.mean_error_pct, r.limit_error_pct, r.predicted_error_pct,
        r.predicted_pixel_error_pct, r.mean_signed_error_pct);
    csv += line;
  }
  return csv;
}

}  // namespace omma
