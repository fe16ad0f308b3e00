#include "eval/calibration_report.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <functional>
#include <limits>
#include <stdexcept>

namespace omma {
namespace {

constexpr char kReportFormat[] = "omma.calibration_report";
constexpr int kReportVersion = 1;

double NumberOrNaN(const JsonNode& node, const std::string& key) {
  const JsonNode child = node[key];
  if (child.Raw().is_null()) return std::numeric_limits<double>::quiet_NaN();
  return child.Number();
}

nlohmann::json StatsToJson(const SummaryStats& s) {
  if (s.count == 0) {
    return {
        {"count", 0}, {"median", nullptr}, {"p95", nullptr}, {"max", nullptr}};
  }
  return {{"count", s.count},
          {"median", FiniteOrNull(s.median)},
          {"p95", FiniteOrNull(s.p95)},
          {"max", FiniteOrNull(s.max)}};
}

nlohmann::json EyeRowToJson(const EyeError& e) {
  nlohmann::json row = {{"id", e.id},
                        {"ring", e.ring},
                        {"calibrated", e.calibrated},
                        {"rms_px", e.rms_px},
                        {"corners_used", e.corners_used}};
  const auto value = [&](double x) {
    return e.calibrated ? FiniteOrNull(x) : nlohmann::json(nullptr);
  };
  row["projection_error_px"] = value(e.projection_error_px);
  row["projection_max_px"] = value(e.projection_max_px);
  row["grid_points"] = e.grid_points;
  row["grid_points_failed"] = e.grid_points_failed;
  row["fx_relative_error"] = value(e.fx_relative_error);
  row["fy_relative_error"] = value(e.fy_relative_error);
  row["cx_error_px"] = value(e.cx_error_px);
  row["cy_error_px"] = value(e.cy_error_px);
  row["principal_point_error_px"] = value(e.principal_point_error_px);
  row["position_error_mm"] = value(e.position_error_mm);
  if (e.calibrated && std::isfinite(e.position_error_mm)) {
    row["position_delta_mm"] = {FiniteOrNull(e.position_delta_mm[0]),
                                FiniteOrNull(e.position_delta_mm[1]),
                                FiniteOrNull(e.position_delta_mm[2])};
  } else {
    row["position_delta_mm"] = nullptr;
  }
  return row;
}

EyeError EyeRowFromJson(const JsonNode& node) {
  EyeError e;
  e.id = node.IntAtLeast("id", 1);
  e.ring = node.IntAtLeast("ring", 0);
  e.calibrated = node["calibrated"].Bool();
  e.rms_px = node.NumberAtLeast("rms_px", 0.0);
  e.corners_used = node.IntAtLeast("corners_used", 0);
  e.grid_points = node.IntAtLeast("grid_points", 0);
  e.grid_points_failed = node.IntAtLeast("grid_points_failed", 0);
  if (!e.calibrated) return e;
  e.projection_error_px = NumberOrNaN(node, "projection_error_px");
  e.projection_max_px = node.NumberAtLeast("projection_max_px", 0.0);
  e.fx_relative_error = node.Number("fx_relative_error");
  e.fy_relative_error = node.Number("fy_relative_error");
  e.cx_error_px = node.Number("cx_error_px");
  e.cy_error_px = node.Number("cy_error_px");
  e.principal_point_error_px =
      node.NumberAtLeast("principal_point_error_px", 0.0);
  // The position error came after the first reports: absent reads as
  // unknown (NaN), like null.
  e.position_delta_mm.fill(std::numeric_limits<double>::quiet_NaN());
  e.position_error_mm = std::numeric_limits<double>::quiet_NaN();
  if (node.Has("position_error_mm")) {
    e.position_error_mm = NumberOrNaN(node, "position_error_mm");
    if (e.position_error_mm < 0.0) {
      node["position_error_mm"].Fail("expected a number >= 0 or null");
    }
  }
  if (node.Has("position_delta_mm") &&
      !node["position_delta_mm"].Raw().is_null()) {
    const std::vector<double> delta = node["position_delta_mm"].Numbers(3);
    for (int i = 0; i < 3; ++i) e.position_delta_mm[i] = delta[i];
  }
  return e;
}

// "disparity_error_5m_px" for k = 1.
std::string DisparityKey(int k) {
  return "disparity_error_" + DisparityDistanceName(k) + "_px";
}

// "disparity_predicted_5m_px" for k = 1.
std::string PredictedDisparityKey(int k) {
  return "disparity_predicted_" + DisparityDistanceName(k) + "_px";
}

nlohmann::json PairRowToJson(const PairError& p) {
  nlohmann::json row = {
      {"first", p.first}, {"second", p.second}, {"calibrated", p.calibrated}};
  row["rotation_error_deg"] =
      p.calibrated ? FiniteOrNull(p.rotation_error_deg) : nullptr;
  row["translation_error_mm"] =
      p.calibrated ? FiniteOrNull(p.translation_error_mm) : nullptr;
  for (int k = 0; k < kDisparityDistanceCount; ++k) {
    row[DisparityKey(k)] =
        p.calibrated ? FiniteOrNull(p.disparity_error_px[k]) : nullptr;
    row[PredictedDisparityKey(k)] =
        p.calibrated ? FiniteOrNull(p.disparity_predicted_px[k]) : nullptr;
  }
  row["disparity_points"] = p.disparity_points;
  return row;
}

PairError PairRowFromJson(const JsonNode& node) {
  PairError p;
  p.first = node.IntAtLeast("first", 1);
  p.second = node.IntAtLeast("second", 1);
  if (p.first >= p.second) node["second"].Fail("expected first < second");
  p.calibrated = node["calibrated"].Bool();
  p.disparity_error_px.fill(std::numeric_limits<double>::quiet_NaN());
  p.disparity_predicted_px.fill(std::numeric_limits<double>::quiet_NaN());
  // The disparity errors and their predictions came after the first
  // reports: absent reads as unknown (NaN), like null.
  if (node.Has("disparity_points")) {
    const JsonNode points = node["disparity_points"];
    if (points.Size() != kDisparityDistanceCount) {
      points.Fail("expected " + std::to_string(kDisparityDistanceCount) +
                  " counts, one per distance");
    }
    for (int k = 0; k < kDisparityDistanceCount; ++k) {
      p.disparity_points[k] = points[k].Int();
      if (p.disparity_points[k] < 0) points[k].Fail("expected a count >= 0");
    }
  }
  if (!p.calibrated) return p;
  p.rotation_error_deg = NumberOrNaN(node, "rotation_error_deg");
  p.translation_error_mm = NumberOrNaN(node, "translation_error_mm");
  for (int k = 0; k < kDisparityDistanceCount; ++k) {
    if (!node.Has(DisparityKey(k))) continue;
    p.disparity_error_px[k] = NumberOrNaN(node, DisparityKey(k));
    if (p.disparity_error_px[k] < 0.0) {
      node[DisparityKey(k)].Fail("expected a number >= 0 or null");
    }
  }
  for (int k = 0; k < kDisparityDistanceCount; ++k) {
    if (!node.Has(PredictedDisparityKey(k))) continue;
    p.disparity_predicted_px[k] = NumberOrNaN(node, PredictedDisparityKey(k));
    if (!(p.disparity_predicted_px[k] > 0.0) &&
        !std::isnan(p.disparity_predicted_px[k])) {
      node[PredictedDisparityKey(k)].Fail("expected a number > 0 or null");
    }
  }
  return p;
}

nlohmann::json LoopRowToJson(const LoopError& l) {
  return {{"eyes", {l.a, l.b, l.c}},
          {"rotation_closure_deg", FiniteOrNull(l.rotation_closure_deg)},
          {"translation_closure_mm", FiniteOrNull(l.translation_closure_mm)}};
}

LoopError LoopRowFromJson(const JsonNode& node) {
  LoopError l;
  const JsonNode eyes = node["eyes"];
  if (eyes.Size() != 3) eyes.Fail("expected three eye ids [a, b, c]");
  l.a = eyes[0].Int();
  l.b = eyes[1].Int();
  l.c = eyes[2].Int();
  if (!(1 <= l.a && l.a < l.b && l.b < l.c)) {
    eyes.Fail("expected ascending eye ids a < b < c");
  }
  l.rotation_closure_deg = NumberOrNaN(node, "rotation_closure_deg");
  l.translation_closure_mm = NumberOrNaN(node, "translation_closure_mm");
  return l;
}

// Tables.

enum class Style { kFixed, kScientific };

struct Metric {
  const char* name;
  SummaryStats CalibrationErrors::*stats;
  Style style;
};

// The statistics every table shows, in order.
const Metric kMetrics[] = {
    {"eye projection error (px)", &CalibrationErrors::projection_error_px,
     Style::kFixed},
    {"eye |fx / fx_true - 1|", &CalibrationErrors::fx_relative_error,
     Style::kScientific},
    {"eye |fy / fy_true - 1|", &CalibrationErrors::fy_relative_error,
     Style::kScientific},
    {"eye principal point error (px)",
     &CalibrationErrors::principal_point_error_px, Style::kFixed},
    {"eye position error (mm) [1]", &CalibrationErrors::position_error_mm,
     Style::kFixed},
    {"pair rotation error (deg)", &CalibrationErrors::pair_rotation_error_deg,
     Style::kFixed},
    {"pair translation error (mm)",
     &CalibrationErrors::pair_translation_error_mm, Style::kFixed},
    {"pair disparity at 2 m (px) [2]",
     &CalibrationErrors::pair_disparity_error_2m_px, Style::kFixed},
    {"pair disparity at 5 m (px) [2]",
     &CalibrationErrors::pair_disparity_error_5m_px, Style::kFixed},
    {"pair disparity at 10 m (px) [2]",
     &CalibrationErrors::pair_disparity_error_10m_px, Style::kFixed},
    {"  predicted at 2 m (px) [3]",
     &CalibrationErrors::pair_disparity_predicted_2m_px, Style::kFixed},
    {"  predicted at 5 m (px) [3]",
     &CalibrationErrors::pair_disparity_predicted_5m_px, Style::kFixed},
    {"  predicted at 10 m (px) [3]",
     &CalibrationErrors::pair_disparity_predicted_10m_px, Style::kFixed},
    {"loop rotation closure (deg)",
     &CalibrationErrors::loop_rotation_closure_deg, Style::kFixed},
    {"loop translation closure (mm)",
     &CalibrationErrors::loop_translation_closure_mm, Style::kFixed},
};

std::string Printf(const char* format, ...)
    __attribute__((format(printf, 1, 2)));
std::string Printf(const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list copy;
  va_copy(copy, args);
  const int size = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::string out(size > 0 ? size : 0, '\0');
  std::vsnprintf(out.data(), out.size() + 1, format, args);
  va_end(args);
  return out;
}

std::string FormatValue(double x, Style style) {
  if (!std::isfinite(x)) return "-";
  return style == Style::kFixed ? Printf("%.4f", x) : Printf("%.2e", x);
}

// The footnotes of every table: the position error, the disparity error.
constexpr char kNotes[] =
    "  [1] |centre_est - centre_true| of eye_from_rig.InverseTranslation(), "
    "each in the\n"
    "      calibration's own rig frame, no alignment (global: the shell "
    "frame;\n"
    "      zhang-pairs: chained from the centre eye's nominal pose).\n"
    "  [2] per pair, RMS over the first eye's disc of |q_est - q_true| in "
    "the second eye,\n"
    "      q the projection of the first eye's pixel at that depth along "
    "its axis.\n"
    "  [3] per pair, the same error's 1-sigma RMS by the calibration's own "
    "covariance\n"
    "      (none without covariances); z_rms = RMS of error / predicted over "
    "the pairs.\n";

std::string Count(int part, int whole) {
  return std::to_string(part) + " of " + std::to_string(whole);
}

// "-" where a ring has no corners.
std::string RingValue(const CalibrationErrors& r, int ring) {
  if (ring >= static_cast<int>(r.rings.size()) || r.rings[ring].corners == 0) {
    return "-";
  }
  return FormatValue(r.rings[ring].rms_px, Style::kFixed);
}

// The overall RMS exists when some calibrated eye has corners.
bool HasOverallRms(const CalibrationErrors& r) {
  long corners = 0;
  for (const RingRms& ring : r.rings) corners += ring.corners;
  return corners > 0;
}

std::string OverallRms(const CalibrationErrors& r) {
  return HasOverallRms(r) ? FormatValue(r.reprojection_rms_px, Style::kFixed)
                          : "-";
}

// "1.01/1.04/1.04" at 2, 5 and 10 m; "-" without predictions.
std::string DisparityZRms(const CalibrationErrors& r) {
  if (!std::isfinite(r.pair_disparity_z_rms[0])) return "-";
  std::string out;
  for (int k = 0; k < kDisparityDistanceCount; ++k) {
    out += (k > 0 ? "/" : "") + Printf("%.2f", r.pair_disparity_z_rms[k]);
  }
  return out;
}

}  // namespace

nlohmann::json ReportToJson(const CalibrationErrors& r) {
  nlohmann::json eye_rows = nlohmann::json::array();
  for (const EyeError& e : r.eyes) eye_rows.push_back(EyeRowToJson(e));
  nlohmann::json pair_rows = nlohmann::json::array();
  for (const PairError& p : r.pairs) pair_rows.push_back(PairRowToJson(p));
  nlohmann::json loop_rows = nlohmann::json::array();
  for (const LoopError& l : r.loops) loop_rows.push_back(LoopRowToJson(l));
  nlohmann::json per_ring = nlohmann::json::array();
  nlohmann::json rings = nlohmann::json::array();
  for (const RingRms& ring : r.rings) {
    const nlohmann::json rms =
        ring.corners > 0 ? FiniteOrNull(ring.rms_px) : nullptr;
    per_ring.push_back(rms);
    rings.push_back({{"ring", ring.ring},
                     {"eyes_calibrated", ring.eyes_calibrated},
                     {"corners", ring.corners},
                     {"rms_px", rms}});
  }
  return {
      {"format", kReportFormat},
      {"version", kReportVersion},
      {"method", r.method},
      {"dataset", r.dataset},
      {"truth_file", r.truth_file},
      {"calibration_file", r.calibration_file},
      {"grid_step_px", r.grid_step_px},
      {"eyes_total", r.eyes_total},
      {"eyes_calibrated", r.eyes_calibrated},
      {"pairs_total", r.pairs_total},
      {"pairs_calibrated", r.pairs_calibrated},
      {"loops_total", r.loops_total},
      {"loops_closed", r.loops_closed},
      {"reprojection_rms_px",
       HasOverallRms(r) ? FiniteOrNull(r.reprojection_rms_px) : nullptr},
      {"reprojection_rms_px_per_ring", per_ring},
      {"eyes",
       {{"projection_error_px", StatsToJson(r.projection_error_px)},
        {"fx_relative_error", StatsToJson(r.fx_relative_error)},
        {"fy_relative_error", StatsToJson(r.fy_relative_error)},
        {"principal_point_error_px", StatsToJson(r.principal_point_error_px)},
        {"position_error_mm", StatsToJson(r.position_error_mm)}}},
      {"pairs",
       {{"rotation_error_deg", StatsToJson(r.pair_rotation_error_deg)},
        {"translation_error_mm", StatsToJson(r.pair_translation_error_mm)},
        {DisparityKey(0), StatsToJson(r.pair_disparity_error_2m_px)},
        {DisparityKey(1), StatsToJson(r.pair_disparity_error_5m_px)},
        {DisparityKey(2), StatsToJson(r.pair_disparity_error_10m_px)},
        {PredictedDisparityKey(0),
         StatsToJson(r.pair_disparity_predicted_2m_px)},
        {PredictedDisparityKey(1),
         StatsToJson(r.pair_disparity_predicted_5m_px)},
        {PredictedDisparityKey(2),
         StatsToJson(r.pair_disparity_predicted_10m_px)},
        {"disparity_z_rms",
         {FiniteOrNull(r.pair_disparity_z_rms[0]),
          FiniteOrNull(r.pair_disparity_z_rms[1]),
          FiniteOrNull(r.pair_disparity_z_rms[2])}}}},
      {"loops",
       {{"rotation_closure_deg", StatsToJson(r.loop_rotation_closure_deg)},
        {"translation_closure_mm",
         StatsToJson(r.loop_translation_closure_mm)}}},
      {"rings", rings},
      {"eye_rows", eye_rows},
      {"pair_rows", pair_rows},
      {"loop_rows", loop_rows},
  };
}

CalibrationErrors CalibrationErrorsFromJson(const JsonNode& node) {
  node.CheckFormat(kReportFormat, kReportVersion);
  CalibrationErrors r;
  r.method = node.String("method");
  r.dataset = node.String("dataset");
  r.truth_file = node.String("truth_file");
  r.calibration_file = node.String("calibration_file");
  r.grid_step_px = node.NumberAbove("grid_step_px", 0.0);
  r.loops_total = node.IntAtLeast("loops_total", 0);
  const JsonNode eyes = node["eye_rows"];
  for (size_t i = 0; i < eyes.Size(); ++i) {
    r.eyes.push_back(EyeRowFromJson(eyes[i]));
    if (r.eyes.back().id != static_cast<int>(i) + 1) {
      eyes[i]["id"].Fail("expected eye id " + std::to_string(i + 1));
    }
  }
  const int eye_count = static_cast<int>(r.eyes.size());
  const JsonNode pairs = node["pair_rows"];
  for (size_t i = 0; i < pairs.Size(); ++i) {
    r.pairs.push_back(PairRowFromJson(pairs[i]));
    if (r.pairs.back().second > eye_count) {
      pairs[i]["second"].Fail("expected an eye id <= " +
                              std::to_string(eye_count));
    }
  }
  const JsonNode loops = node["loop_rows"];
  for (size_t i = 0; i < loops.Size(); ++i) {
    r.loops.push_back(LoopRowFromJson(loops[i]));
    if (r.loops.back().c > eye_count) {
      loops[i]["eyes"].Fail("expected eye ids <= " + std::to_string(eye_count));
    }
  }
  SummarizeRows(&r);
  return r;
}

CalibrationErrors ReadReport(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  return CalibrationErrorsFromJson(JsonNode::Root(json, path));
}

void WriteReport(const std::string& path, const CalibrationErrors& errors) {
  WriteJsonFile(path, ReportToJson(errors));
}

std::string FormatReportTable(const CalibrationErrors& r) {
  std::string out = "calibration \"" + r.method + "\" of dataset \"" +
                    r.dataset + "\" against the truth\n";
  if (!r.truth_file.empty()) out += "  truth        " + r.truth_file + "\n";
  if (!r.calibration_file.empty()) {
    out += "  calibration  " + r.calibration_file + "\n";
  }
  out += Printf("  eyes calibrated    %s\n",
                Count(r.eyes_calibrated, r.eyes_total).c_str());
  out += Printf("  pairs calibrated   %s\n",
                Count(r.pairs_calibrated, r.pairs_total).c_str());
  out += Printf("  loops closed       %s triangles\n\n",
                Count(r.loops_closed, r.loops_total).c_str());
  out += Printf("  %-32s %6s %10s %10s %10s\n", "", "count", "median", "p95",
                "max");
  for (const Metric& m : kMetrics) {
    const SummaryStats& s = r.*m.stats;
    const auto cell = [&](double x) {
      return s.count > 0 ? FormatValue(x, m.style) : std::string("-");
    };
    out += Printf("  %-32s %6d %10s %10s %10s\n", m.name, s.count,
                  cell(s.median).c_str(), cell(s.p95).c_str(),
                  cell(s.max).c_str());
  }
  out += Printf("  %-32s %s\n", "pair disparity z_rms [3]",
                DisparityZRms(r).c_str());
  out += Printf("\n  %-22s %9s", "reprojection RMS (px)", "all");
  for (size_t k = 0; k < r.rings.size(); ++k) {
    out += Printf(" %9s", ("ring " + std::to_string(k)).c_str());
  }
  out += Printf("\n  %-22s %9s", "", OverallRms(r).c_str());
  for (size_t k = 0; k < r.rings.size(); ++k) {
    out += Printf(" %9s", RingValue(r, static_cast<int>(k)).c_str());
  }
  out += "\n\n";
  out += kNotes;
  return out;
}

std::string FormatComparisonTable(const std::vector<CalibrationErrors>& reports,
                                  const std::vector<std::string>& labels) {
  if (!labels.empty() && labels.size() != reports.size()) {
    throw std::invalid_argument(
        "FormatComparisonTable: " + std::to_string(labels.size()) +
        " labels for " + std::to_string(reports.size()) + " reports");
  }
  std::vector<std::string> headers = labels;
  if (headers.empty()) {
    for (const CalibrationErrors& r : reports) headers.push_back(r.method);
  }
  size_t width = 10;
  for (const std::string& h : headers) width = std::max(width, h.size());
  const int w = static_cast<int>(width);
  size_t rings = 0;
  for (const CalibrationErrors& r : reports) {
    rings = std::max(rings, r.rings.size());
  }

  // A line: a metric name (or blank), a statistic name, then one cell per
  // report, right-aligned.
  using Cell = std::function<std::string(const CalibrationErrors&)>;
  std::string out;
  const auto line = [&](const std::string& metric, const std::string& stat,
                        const Cell& cell) {
    out += Printf("  %-32s %-7s", metric.c_str(), stat.c_str());
    for (const CalibrationErrors& r : reports) {
      out += Printf("  %*s", w, cell(r).c_str());
    }
    out += "\n";
  };
  out += Printf("  %-32s %-7s", "", "");
  for (const std::string& h : headers) out += Printf("  %*s", w, h.c_str());
  out += "\n";
  line("eyes calibrated", "", [](const CalibrationErrors& r) {
    return std::to_string(r.eyes_calibrated) + "/" +
           std::to_string(r.eyes_total);
  });
  line("pairs calibrated", "", [](const CalibrationErrors& r) {
    return std::to_string(r.pairs_calibrated) + "/" +
           std::to_string(r.pairs_total);
  });
  line("loops closed", "", [](const CalibrationErrors& r) {
    return std::to_string(r.loops_closed) + "/" + std::to_string(r.loops_total);
  });
  for (const Metric& m : kMetrics) {
    const auto stat_line = [&](const char* metric, const char* stat,
                               double SummaryStats::*field) {
      line(metric, stat, [&](const CalibrationErrors& r) {
        const SummaryStats& s = r.*m.stats;
        return s.count > 0 ? FormatValue(s.*field, m.style) : std::string("-");
      });
    };
    stat_line(m.name, "median", &SummaryStats::median);
    stat_line("", "p95", &SummaryStats::p95);
    stat_line("", "max", &SummaryStats::max);
  }
  line("pair disparity z_rms [3]", "2/5/10m", DisparityZRms);
  line("reprojection RMS (px)", "all", OverallRms);
  for (size_t k = 0; k < rings; ++k) {
    line("", "ring " + std::to_string(k), [k](const CalibrationErrors& r) {
      return RingValue(r, static_cast<int>(k));
    });
  }
  out += "\n";
  out += kNotes;
  return out;
}

}  // namespace omma
