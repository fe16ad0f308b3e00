#include "plan/capture_sheet.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "model/html.h"

namespace omma {
namespace {

// The board's outline in the rig frame (flat board).
std::vector<Eigen::Vector3d> Outline(const Board& board, const Pose& pose) {
  const double w = board.width_mm(), h = board.height_mm();
  return {pose * Eigen::Vector3d(0, 0, 0), pose * Eigen::Vector3d(w, 0, 0),
          pose * Eigen::Vector3d(w, h, 0), pose * Eigen::Vector3d(0, h, 0)};
}

// View from the rig: directions in the azimuthal-equidistant map of the
// shell (polar angle as radius, the rig's x to the right, y up), the
// circle the outer ring's field.
std::string FrontView(const Board& board, const Pose& pose,
                      double max_polar_deg) {
  constexpr double kSize = 120.0;
  const double scale = 0.45 * kSize / (max_polar_deg * 1.6);
  std::ostringstream svg;
  svg << "<svg width='" << kSize << "' height='" << kSize << "' viewBox='0 0 "
      << kSize << " " << kSize << "'>"
      << "<circle cx='60' cy='60' r='" << scale * max_polar_deg
      << "' fill='#eef' stroke='#88a'/>"
      << "<line x1='56' y1='60' x2='64' y2='60' stroke='#88a'/>"
      << "<line x1='60' y1='56' x2='60' y2='64' stroke='#88a'/>"
      << "<polygon fill='#333' fill-opacity='0.6' stroke='#000' points='";
  for (const Eigen::Vector3d& p : Outline(board, pose)) {
    const Eigen::Vector3d d = p.normalized();
    const double polar = std::acos(std::clamp(d.z(), -1.0, 1.0)) * 180 / M_PI;
    const double azimuth = std::atan2(d.y(), d.x());
    svg << 60 + scale * polar * std::cos(azimuth) << ","
        << 60 - scale * polar * std::sin(azimuth) << " ";
  }
  svg << "'/></svg>";
  return svg.str();
}

// View from above: the rig at the left, +z to the right, x up, out to the
// largest distance.
std::string TopView(const Board& board, const Pose& pose, double max_mm) {
  constexpr double kWidth = 160.0, kHeight = 120.0;
  const double scale = (kWidth - 20) / (1.1 * max_mm);
  std::ostringstream svg;
  svg << "<svg width='" << kWidth << "' height='" << kHeight << "'>"
      << "<circle cx='10' cy='60' r='4' fill='#55a'/>"
      << "<line x1='10' y1='60' x2='" << kWidth << "' y2='60' "
      << "stroke='#ccd' stroke-dasharray='3,3'/>";
  const std::vector<Eigen::Vector3d> o = Outline(board, pose);
  svg << "<polygon fill='#333' fill-opacity='0.6' stroke='#000' points='";
  for (const Eigen::Vector3d& p : o) {
    svg << 10 + scale * p.z() << "," << 60 - scale * p.x() << " ";
  }
  svg << "'/></svg>";
  return svg.str();
}

// Predicted pooled RMS error against distance, log-log.
std::string CurveChart(const PlannerResult& r) {
  constexpr double kW = 560, kH = 300, kLeft = 50, kBottom = 30;
  const std::vector<double>& d = r.planned.distances_m;
  double lo = 1e9, hi = 0;
  const auto scan = [&](const std::vector<double>& v) {
    for (double x : v) {
      if (std::isfinite(x) && x > 0) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
    }
  };
  scan(r.planned.rms_pct);
  if (r.compared) scan(r.compared->rms_pct);
  lo = std::min(lo, 0.1);
  hi = std::max(hi, 5.0);
  const double x0 = std::log(d.front()), x1 = std::log(d.back());
  const double y0 = std::log(lo), y1 = std::log(hi);
  const auto px = [&](double x) {
    return kLeft + (kW - kLeft - 10) * (std::log(x) - x0) / (x1 - x0);
  };
  const auto py = [&](double y) {
    return kH - kBottom - (kH - kBottom - 10) * (std::log(y) - y0) / (y1 - y0);
  };
  std::ostringstream svg;
  svg << "<svg width='" << kW << "' height='" << kH << "'>"
      << "<rect x='" << kLeft << "' y='10' width='" << kW - kLeft - 10
      << "' height='" << kH - kBottom - 10
      << "' fill='#fafafa' stroke='#999'/>";
  for (double level : {0.1, 0.5, 1.0, 5.0, 10.0, 50.0}) {
    if (level < lo || level > hi) continue;
    svg << "<line x1='" << kLeft << "' x2='" << kW - 10 << "' y1='" << py(level)
        << "' y2='" << py(level) << "' stroke='#ddd'/>"
        << "<text x='4' y='" << py(level) + 4 << "' font-size='11'>"
        << FormatDouble("%g %%", level) << "</text>";
  }
  for (double x : {0.5, 1.0, 2.0, 3.2, 5.0, 10.0, 20.0}) {
    if (x < d.front() || x > d.back()) continue;
    svg << "<line y1='10' y2='" << kH - kBottom << "' x1='" << px(x) << "' x2='"
        << px(x) << "' stroke='#ddd'/>"
        << "<text y='" << kH - 12 << "' x='" << px(x) - 8 << "' font-size='11'>"
        << FormatDouble("%g m", x) << "</text>";
  }
  const auto line = [&](const PredictedRange& range, const char* colour) {
    svg << "<polyline fill='none' stroke-width='2' stroke='" << colour
        << "' points='";
    for (size_t k = 0; k < d.size(); ++k) {
      if (std::isfinite(range.rms_pct[k])) {
        svg << px(d[k]) << "," << py(range.rms_pct[k]) << " ";
      }
    }
    svg << "'/>";
  };
  if (r.compared) line(*r.compared, "#c33");
  line(r.planned, "#33c");
  svg << "</svg>";
  return svg.str();
}

// A working distance, or that the curve does not reach it.
std::string Distance(const std::optional<double>& m) {
  return m ? FormatDouble("%.2f m", *m) : "beyond the last distance";
}

std::string Introduction(const PlannerResult& result, const UnitDesign& design,
                         const Board& board, const PlannerOptions& options) {
  std::ostringstream html;
  html << "<h1>Capture plan for " << HtmlEscape(design.name) << ": best at "
       << FormatDouble("%g", options.target_m) << " m</h1>\n<p>"
       << result.plan.poses.size() << " exposures of the " << board.rows()
       << " x " << board.cols() << " board ("
       << FormatDouble("%g", board.pitch_mm()) << " mm markers), boards from "
       << FormatDouble("%g", options.min_distance_m) << " to "
       << FormatDouble("%g", options.max_distance_m) << " m, tilts up to "
       << FormatDouble("%g", options.max_tilt_deg)
       << " deg. Distance: rig origin (the shell's centre) to the board "
          "centre. Aim: the direction of the board centre from the rig, as "
          "the angle from the centre eye's axis (polar) and its azimuth "
          "(from the rig's x axis towards y). The board faces the rig, its "
          "x edge along the rig's x, then is tilted about its own x and y "
          "edges. Pictures: the board as the rig sees it (the circle is the "
          "field of the outer ring) and from above (the rig at the left, "
          "the dashed line the centre eye's axis).</p>\n";
  return html.str();
}

// The predicted error against distance: the chart, its table and the
// working distances.
std::string RangeSection(const PlannerResult& result) {
  const std::string compared =
      result.compared ? HtmlEscape(result.compared->label) : "";
  std::ostringstream html;
  html << "<h2>Predicted n-view error against distance</h2>\n"
       << "<p>Blue: this plan";
  if (result.compared) html << "; red: " << compared;
  html << ". RMS over " << result.planned.eyes.size()
       << " eyes of the relative distance error of the laser experiment's "
          "spot (predicted from the information at the nominal unit).</p>\n"
       << CurveChart(result) << "\n";
  std::vector<std::string> header = {"distance (m)", "plan RMS %"};
  if (result.compared) header.push_back(compared + " RMS %");
  HtmlTable table(header);
  for (size_t k = 0; k < result.planned.distances_m.size(); ++k) {
    std::vector<HtmlCell> row = {
        FormatDouble("%g", result.planned.distances_m[k]),
        HtmlNumber(result.planned.rms_pct[k])};
    if (result.compared) row.push_back(HtmlNumber(result.compared->rms_pct[k]));
    table.AddRow(row);
  }
  html << table.Markup() << "<p>Working distance (RMS 1 % / 5 %): plan "
       << Distance(result.planned.rms_at_1pct_m) << " / "
       << Distance(result.planned.rms_at_5pct_m);
  if (result.compared) {
    html << "; " << compared << " " << Distance(result.compared->rms_at_1pct_m)
         << " / " << Distance(result.compared->rms_at_5pct_m);
  }
  html << ".</p>\n";
  return html.str();
}

std::string DisparityParagraph(const PlannerResult& result,
                               const PlannerOptions& options) {
  const auto disparity = [](const PredictedDisparity& d) {
    return FormatDouble("%.4f", d.median_px) + " / " +
           FormatDouble("%.4f", d.p90_px) + " / " +
           FormatDouble("%.4f", d.max_px) + " px";
  };
  std::ostringstream html;
  html << "<p>Predicted pair disparity at "
       << FormatDouble("%g", result.planned_disparity.distance_m)
       << " m (per coordinate, 1 sigma, over the "
       << result.planned_disparity.pairs.size()
       << " adjacent pairs: median / p90 / worst; what a depth map's "
          "matching relies on): plan "
       << disparity(result.planned_disparity);
  if (result.compared_disparity) {
    html << "; " << HtmlEscape(result.compared->label) << " "
         << disparity(*result.compared_disparity);
  }
  html << ". Minimised: "
       << (options.objective == PlanObjective::kDisparity
               ? "the pairs' disparity error"
               : "the laser experiment's n-view error")
       << ".</p>\n";
  return html.str();
}

std::string PoseTable(const PlannerResult& result, const UnitDesign& design,
                      const Board& board) {
  const double max_polar_deg =
      design.shell.rings * design.shell.pitch_deg + design.shell.half_fov_deg;
  double max_mm = 0;
  for (const CapturePose& p : result.plan.poses) {
    max_mm = std::max(max_mm, p.distance_mm);
  }
  HtmlTable table({"#", "distance (m)", "tilt x (deg)", "tilt y (deg)",
                   "roll (deg)", "aim polar (deg)", "aim azimuth (deg)", "eyes",
                   "from the rig", "from above"});
  for (const CapturePose& p : result.plan.poses) {
    const double polar =
        std::acos(std::clamp(p.aim.z(), -1.0, 1.0)) * 180.0 / M_PI;
    const double azimuth = std::atan2(p.aim.y(), p.aim.x()) * 180.0 / M_PI;
    table.AddRow(
        {std::to_string(p.order), FormatDouble("%.2f", p.distance_mm / 1000.0),
         FormatDouble("%.0f", p.tilt_x_deg), FormatDouble("%.0f", p.tilt_y_deg),
         FormatDouble("%.0f", p.roll_deg), FormatDouble("%.1f", polar),
         FormatDouble("%.0f", polar < 0.05 ? 0.0 : azimuth),
         std::to_string(p.eyes.size()),
         FrontView(board, p.rig_from_board, max_polar_deg),
         TopView(board, p.rig_from_board, max_mm)});
  }
  return "<h2>Poses, in the order to shoot them</h2>\n" + table.Markup();
}

}  // namespace

std::string CaptureSheetHtml(const PlannerResult& result,
                             const UnitDesign& design, const Board& board,
                             const PlannerOptions& options) {
  return HtmlPage("omma capture plan", "body{margin:2em}",
                  Introduction(result, design, board, options) +
                      RangeSection(result) +
                      DisparityParagraph(result, options) +
                      PoseTable(result, design, board));
}

}  // namespace omma
