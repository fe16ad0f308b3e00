#include "inspect/inspection_page.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "image/figure.h"
#include "image/png_codec.h"
#include "model/html.h"

namespace omma {
namespace {

const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrey(150, 150, 150);
const cv::Scalar kLightGrey(215, 215, 215);
const cv::Scalar kRed(40, 40, 220);
const cv::Scalar kBlue(200, 90, 30);
const cv::Scalar kGreen(60, 160, 60);
// Black labels on the figures' white: the chart's and the maps' sizes.
constexpr double kLabelScale = 0.45;
constexpr double kTickScale = 0.4;
constexpr double kTitleScale = 0.55;

// A line chart with optional logarithmic axes.
class Chart {
 public:
  Chart(const std::string& title, const std::string& x_label,
        const std::string& y_label, double x0, double x1, double y0, double y1,
        bool log_x, bool log_y)
      : image_(460, 720, CV_8UC3, kWhite),
        x0_(x0),
        x1_(x1),
        y0_(y0),
        y1_(y1),
        log_x_(log_x),
        log_y_(log_y) {
    DrawLabel(image_, title, {left_, 24}, kTitleScale, kBlack);
    cv::rectangle(image_, {left_, top_}, {right_, bottom_}, kBlack);
    DrawLabel(image_, x_label, {(left_ + right_) / 2 - 60, bottom_ + 40},
              kLabelScale, kBlack);
    DrawLabel(image_, y_label, {8, top_ - 10}, kLabelScale, kBlack);
    for (double x : Ticks(x0, x1, log_x)) {
      const int px = X(x);
      cv::line(image_, {px, bottom_}, {px, bottom_ + 5}, kBlack);
      cv::line(image_, {px, top_}, {px, bottom_}, kLightGrey);
      DrawLabel(image_, FormatDouble("%g", x), {px - 10, bottom_ + 20},
                kTickScale, kBlack);
    }
    for (double y : Ticks(y0, y1, log_y)) {
      const int py = Y(y);
      cv::line(image_, {left_ - 5, py}, {left_, py}, kBlack);
      cv::line(image_, {left_, py}, {right_, py}, kLightGrey);
      DrawLabel(image_, FormatDouble("%g", y), {6, py + 5}, kTickScale, kBlack);
    }
    cv::rectangle(image_, {left_, top_}, {right_, bottom_}, kBlack);
  }

  void Line(const std::vector<double>& xs, const std::vector<double>& ys,
            const cv::Scalar& colour, int thickness = 1) {
    std::vector<cv::Point> run;
    for (size_t i = 0; i <= xs.size(); ++i) {
      const bool ok =
          i < xs.size() && std::isfinite(ys[i]) && (!log_y_ || ys[i] > 0);
      if (ok) run.push_back({X(xs[i]), Y(ys[i])});
      if ((!ok || i == xs.size()) && !run.empty()) {
        cv::polylines(image_, run, false, colour, thickness, cv::LINE_AA);
        run.clear();
      }
    }
  }
  void Point(double x, double y, const cv::Scalar& colour) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    if ((log_x_ && x <= 0) || (log_y_ && y <= 0)) return;
    cv::circle(image_, {X(x), Y(y)}, 2, colour, cv::FILLED, cv::LINE_AA);
  }
  void Legend(int row, const std::string& text, const cv::Scalar& colour) {
    const int y = top_ + 18 + 18 * row;
    cv::line(image_, {right_ - 220, y - 4}, {right_ - 195, y - 4}, colour, 2);
    DrawLabel(image_, text, {right_ - 188, y}, kTickScale, kBlack);
  }
  const cv::Mat& image() const { return image_; }

 private:
  static std::vector<double> Ticks(double a, double b, bool log) {
    std::vector<double> ticks;
    if (log) {
      for (int e = static_cast<int>(std::floor(std::log10(a)));
           e <= static_cast<int>(std::ceil(std::log10(b))); ++e) {
        for (double m : {1.0, 2.0, 5.0}) {
          const double v = m * std::pow(10.0, e);
          if (v >= a * 0.999 && v <= b * 1.001) ticks.push_back(v);
        }
      }
      return ticks;
    }
    const double step = std::pow(10.0, std::floor(std::log10((b - a) / 4)));
    const double nice = (b - a) / step > 8 ? 2 * step : step;
    for (double v = std::ceil(a / nice) * nice; v <= b + 1e-9; v += nice) {
      ticks.push_back(v);
    }
    return ticks;
  }
  double Fraction(double v, double a, double b, bool log) const {
    if (log) return (std::log(v) - std::log(a)) / (std::log(b) - std::log(a));
    return (v - a) / (b - a);
  }
  int X(double x) const {
    return left_ + static_cast<int>(std::lround((right_ - left_) *
                                                Fraction(x, x0_, x1_, log_x_)));
  }
  int Y(double y) const {
    const double f = std::clamp(Fraction(y, y0_, y1_, log_y_), -0.02, 1.02);
    return bottom_ - static_cast<int>(std::lround((bottom_ - top_) * f));
  }

  cv::Mat image_;
  double x0_, x1_, y0_, y1_;
  bool log_x_, log_y_;
  int left_ = 70, right_ = 700, top_ = 45, bottom_ = 400;
};

// The sensor layout with every disc filled by value(eye) (NaN: grey),
// on a colour scale from the smallest to the largest finite value.
cv::Mat LayoutMap(const Calibration& calibration, const std::string& title,
                  const std::string& unit,
                  const std::function<double(int)>& value) {
  const SensorConfig& sensor = calibration.unit.sensor();
  const double scale = 760.0 / std::max(sensor.width_px, sensor.height_px);
  cv::Mat image(static_cast<int>(sensor.height_px * scale) + 70,
                static_cast<int>(sensor.width_px * scale) + 130, CV_8UC3,
                kWhite);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Eye& eye : calibration.unit.eyes()) {
    const double v = value(eye.id);
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (!(hi > lo)) hi = lo + (std::isfinite(lo) ? 1e-9 : 1.0);
  if (!std::isfinite(lo)) lo = 0.0;
  DrawLabel(image, title, {10, 22}, kTitleScale, kBlack);
  for (const Eye& eye : calibration.unit.eyes()) {
    const double v = value(eye.id);
    const cv::Point centre(
        static_cast<int>(eye.sub_image.centre_px.x() * scale),
        static_cast<int>(eye.sub_image.centre_px.y() * scale) + 40);
    const int radius =
        std::max(2, static_cast<int>(eye.sub_image.radius_px * scale));
    cv::circle(image, centre, radius,
               std::isfinite(v)
                   ? MapColour(ColourMap::kViridis, (v - lo) / (hi - lo))
                   : kGrey,
               cv::FILLED, cv::LINE_AA);
    const std::string id = std::to_string(eye.id);
    const double font = radius > 20 ? 0.4 : 0.3;
    DrawLabel(image, id,
              centre + cv::Point(-4 * static_cast<int>(id.size()), 4), font,
              kWhite);
  }
  // The colour bar: the largest value at the top, the smallest at the
  // bottom, the unit above.
  const int x = image.cols - 100, top = 50, bottom = image.rows - 30;
  ColourBarStyle bar;
  bar.bar = cv::Rect(x, top, 21, bottom - top + 1);
  bar.font = kTickScale / 0.8;
  DrawColourBar(
      image, bar, [](double f) { return MapColour(ColourMap::kViridis, f); },
      {{1.0, FormatDouble("%.3g", hi)}, {0.0, FormatDouble("%.3g", lo)}});
  DrawLabel(image, unit, {x - 10, top - 10}, kTickScale, kBlack);
  return image;
}

// One eye's residuals: mean residual vectors per 24 px cell, magnified,
// over the disc; outliers as red crosses.
cv::Mat ResidualPlot(const EyeInspection& eye, const Eye& geometry,
                     double magnify) {
  constexpr int kSize = 300;
  const double s = static_cast<double>(kSize) / geometry.sub_image.window_size;
  cv::Mat image(kSize + 30, kSize, CV_8UC3, kWhite);
  const Eigen::Vector2d c = geometry.sub_image.UprightCentre();
  cv::circle(image, cv::Point(c.x() * s, c.y() * s + 30),
             geometry.sub_image.radius_px * s, kGrey, 1, cv::LINE_AA);
  constexpr double kCell = 24.0;
  std::map<std::pair<int, int>, std::pair<Eigen::Vector2d, int>> cells;
  for (const CornerResidual& r : eye.corners) {
    if (r.outlier) {
      const cv::Point p(r.observed.x() * s, r.observed.y() * s + 30);
      cv::drawMarker(image, p, kRed, cv::MARKER_CROSS, 6);
      continue;
    }
    auto [cell, inserted] =
        cells.try_emplace({static_cast<int>(r.observed.x() / kCell),
                           static_cast<int>(r.observed.y() / kCell)},
                          Eigen::Vector2d::Zero(), 0);
    cell->second.first += r.residual;
    ++cell->second.second;
  }
  for (const auto& [key, cell] : cells) {
    const Eigen::Vector2d from((key.first + 0.5) * kCell,
                               (key.second + 0.5) * kCell);
    const Eigen::Vector2d to = from + magnify * cell.first / cell.second;
    cv::arrowedLine(image, cv::Point(from.x() * s, from.y() * s + 30),
                    cv::Point(to.x() * s, to.y() * s + 30), kBlue, 1,
                    cv::LINE_AA, 0, 0.25);
  }
  char title[96];
  std::snprintf(title, sizeof(title), "eye %d: RMS %.3f px, x%.0f", eye.eye,
                eye.rms_px, magnify);
  DrawLabel(image, title, {6, 18}, kLabelScale, kBlack);
  return image;
}

cv::Mat CoverageImage(const EyeInspection& eye) {
  constexpr int kSize = 160;
  cv::Mat image(kSize + 22, kSize, CV_8UC3, kWhite);
  if (!eye.coverage_map.empty()) {
    cv::Mat small;
    cv::resize(eye.coverage_map, small, {kSize, kSize}, 0, 0,
               cv::INTER_NEAREST);
    for (int y = 0; y < kSize; ++y) {
      for (int x = 0; x < kSize; ++x) {
        const uint8_t v = small.at<uint8_t>(y, x);
        image.at<cv::Vec3b>(y + 22, x) = v == 255   ? cv::Vec3b(110, 190, 110)
                                         : v == 128 ? cv::Vec3b(70, 70, 220)
                                                    : cv::Vec3b(235, 235, 235);
      }
    }
  }
  DrawLabel(image,
            "eye " + std::to_string(eye.eye) + ": " +
                FormatDouble("%.0f %%", 100.0 * eye.coverage),
            {4, 16}, 0.42, kBlack);
  return image;
}

cv::Mat ResidualAgainstRadius(const Inspection& inspection,
                              const Calibration& calibration) {
  constexpr int kBins = 10;
  std::vector<double> sum(kBins, 0.0);
  std::vector<int> count(kBins, 0);
  for (const EyeInspection& eye : inspection.eyes) {
    const SubImage& s = calibration.unit.eye(eye.eye).sub_image;
    for (const CornerResidual& r : eye.corners) {
      if (r.outlier) continue;
      const double f = (r.observed - s.UprightCentre()).norm() / s.radius_px;
      const int bin = std::clamp(static_cast<int>(f * kBins), 0, kBins - 1);
      sum[bin] += r.residual.squaredNorm();
      ++count[bin];
    }
  }
  std::vector<double> xs, ys;
  double top = 0.0;
  for (int b = 0; b < kBins; ++b) {
    xs.push_back((b + 0.5) / kBins);
    ys.push_back(count[b] > 0 ? std::sqrt(sum[b] / (2.0 * count[b]))
                              : std::nan(""));
    if (std::isfinite(ys.back())) top = std::max(top, ys.back());
  }
  Chart chart("Residual RMS against radius in the disc, all eyes pooled",
              "radius / disc radius", "RMS (px)", 0.0, 1.0, 0.0,
              std::max(1.3 * top, 1e-3), false, false);
  chart.Line(xs, ys, kBlue, 2);
  for (size_t i = 0; i < xs.size(); ++i) chart.Point(xs[i], ys[i], kBlue);
  chart.Line({0.0, 1.0},
             {inspection.robust_sigma_px, inspection.robust_sigma_px}, kGrey);
  chart.Legend(0, "per-component RMS", kBlue);
  chart.Legend(1, "unit robust sigma", kGrey);
  return chart.image();
}

cv::Mat ErrorChart(const Inspection& inspection, const std::string& method) {
  const std::vector<double>& d = inspection.error_distances_m;
  double lo = 1e9, hi = 0.0;
  for (const EyeInspection& eye : inspection.eyes) {
    for (const ErrorCurve& c : eye.error_curves) {
      if (c.method != method) continue;
      for (double v : c.error_pct) {
        if (std::isfinite(v) && v > 0) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      }
    }
  }
  if (!(hi > 0)) {
    lo = 0.01;
    hi = 10.0;
  }
  lo = std::min(lo, 0.5);
  hi = std::max(hi, 6.0);
  Chart chart("Predicted 1-sigma distance error, " + method, "distance (m)",
              "error (%)", d.front(), d.back(), lo, hi, true, true);
  for (const EyeInspection& eye : inspection.eyes) {
    for (const ErrorCurve& c : eye.error_curves) {
      if (c.method == method) chart.Line(d, c.error_pct, kLightGrey);
    }
  }
  for (const PooledErrorCurve& p : inspection.pooled_error) {
    if (p.method == method) chart.Line(d, p.median_error_pct, kBlue, 2);
  }
  chart.Line({d.front(), d.back()}, {1.0, 1.0}, kGreen);
  chart.Line({d.front(), d.back()}, {5.0, 5.0}, kRed);
  chart.Legend(0, "each eye", kLightGrey);
  chart.Legend(1, "median over eyes", kBlue);
  chart.Legend(2, "1 % and 5 %", kRed);
  return chart.image();
}

cv::Mat CrossValidationChart(const CrossValidation& cv) {
  double lo = 1e9, hi = 0.0;
  for (const CrossValidationPair& p : cv.pairs) {
    for (double v : {p.difference.rms_px, p.difference.predicted_px}) {
      if (v > 0) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  if (!(hi > lo)) {
    lo = 1e-3;
    hi = 1.0;
  }
  Chart chart("Cross-validation: half-to-half disparity difference per pair",
              "predicted sigma (px)", "measured (px)", lo * 0.8, hi * 1.25,
              lo * 0.8, hi * 1.25, true, true);
  chart.Line({lo * 0.8, hi * 1.25}, {lo * 0.8, hi * 1.25}, kGrey);
  const cv::Scalar colours[] = {kBlue, kRed, kGreen};
  for (const CrossValidationPair& p : cv.pairs) {
    for (size_t k = 0; k < cv.distances_mm.size(); ++k) {
      if (p.difference.distance_mm == cv.distances_mm[k]) {
        chart.Point(p.difference.predicted_px, p.difference.rms_px,
                    colours[k % 3]);
      }
    }
  }
  for (size_t k = 0; k < cv.distances_mm.size(); ++k) {
    chart.Legend(static_cast<int>(k),
                 FormatDouble("at %.0f m", cv.distances_mm[k] / 1000.0),
                 colours[k % 3]);
  }
  return chart.image();
}

const ErrorCurve* CurveOf(const EyeInspection& eye, const std::string& m) {
  for (const ErrorCurve& c : eye.error_curves) {
    if (c.method == m) return &c;
  }
  return nullptr;
}

// Index of the error distance nearest `target`, or -1.
int NearestDistance(const std::vector<double>& d, double target) {
  int best = -1;
  for (size_t i = 0; i < d.size(); ++i) {
    if (best < 0 || std::abs(d[i] - target) < std::abs(d[best] - target)) {
      best = static_cast<int>(i);
    }
  }
  return best;
}

// The sensor layout maps: RMS, coverage, the n-view error at 3 m and the
// projection uncertainty at each distance.
void WriteLayoutMaps(const std::function<std::string(const std::string&)>& at,
                     const Inspection& inspection,
                     const Calibration& calibration,
                     const InspectionOptions& options) {
  const auto eye_value =
      [&](const std::function<double(const EyeInspection&)>& f) {
        return [&inspection, f](int id) {
          const EyeInspection& e = inspection.eyes[id - 1];
          return e.calibrated ? f(e) : std::nan("");
        };
      };
  WritePngFile(
      at("layout_rms.png"),
      LayoutMap(calibration, "Residual RMS per eye", "px",
                eye_value([](const EyeInspection& e) { return e.rms_px; })));
  WritePngFile(
      at("layout_coverage.png"),
      LayoutMap(calibration, "Coverage of each disc", "fraction",
                eye_value([](const EyeInspection& e) { return e.coverage; })));
  const int at_3m = NearestDistance(inspection.error_distances_m, 3.0);
  WritePngFile(at("layout_error_3m.png"),
               LayoutMap(calibration,
                         FormatDouble("Predicted n-view distance error at "
                                      "%.1f m",
                                      inspection.error_distances_m[at_3m]),
                         "%", eye_value([at_3m](const EyeInspection& e) {
                           const ErrorCurve* c = CurveOf(e, "nview");
                           return c ? c->error_pct[at_3m] : std::nan("");
                         })));
  for (size_t k = 0; k < options.projection_distances_mm.size(); ++k) {
    const double d = options.projection_distances_mm[k];
    const std::string label =
        std::isinf(d) ? "infinity" : FormatDouble("%.0f m", d / 1000.0);
    WritePngFile(
        at("projection_" + std::to_string(k) + ".png"),
        LayoutMap(calibration,
                  "Projection uncertainty (median over the disc) at " + label,
                  "px", eye_value([k](const EyeInspection& e) {
                    return k < e.projection_sigma_median_px.size()
                               ? e.projection_sigma_median_px[k]
                               : std::nan("");
                  })));
  }
}

// Every figure of the page into figures/ (named as the page shows them).
void WriteFigures(AtomicDirectory& out, const Inspection& inspection,
                  const Calibration& calibration,
                  const InspectionOptions& options) {
  std::filesystem::create_directories(out.FilePath("figures"));
  const auto at = [&](const std::string& name) {
    return out.FilePath("figures/" + name);
  };
  WriteLayoutMaps(at, inspection, calibration, options);
  WritePngFile(at("residual_radius.png"),
               ResidualAgainstRadius(inspection, calibration));
  WritePngFile(at("error_nview.png"), ErrorChart(inspection, "nview"));
  WritePngFile(at("error_avg-binocular.png"),
               ErrorChart(inspection, "avg-binocular"));
  if (inspection.cross_validation.run) {
    WritePngFile(at("cross_validation.png"),
                 CrossValidationChart(inspection.cross_validation));
  }
  // Per eye: residual vectors (magnified so that the unit's sigma is about
  // 10 px on a 24 px cell) and the coverage map.
  const double magnify = std::max(
      10.0, std::round(10.0 / std::max(inspection.robust_sigma_px, 1e-3)));
  for (const EyeInspection& e : inspection.eyes) {
    const Eye& geometry = calibration.unit.eye(e.eye);
    WritePngFile(at("eye_" + std::to_string(e.eye) + "_residuals.png"),
                 ResidualPlot(e, geometry, magnify));
    WritePngFile(at("eye_" + std::to_string(e.eye) + "_coverage.png"),
                 CoverageImage(e));
  }
}

// --- The page ---------------------------------------------------------------

// The page's own style, after HtmlPage's.
constexpr char kPageStyle[] =
    "body{margin:1.5em;max-width:1400px}table{font-size:0.85em}"
    ".bad{background:#fdd}.ok{background:#dfd}"
    "img{margin:4px;vertical-align:top}"
    ".gallery div{display:inline-block;margin:2px}";

// Marks the body once every image has loaded (the browser test reads it).
constexpr char kImageCheckScript[] =
    "window.addEventListener('load', function() {\n"
    "  var broken = [];\n"
    "  for (var i = 0; i < document.images.length; ++i) {\n"
    "    var im = document.images[i];\n"
    "    if (!im.complete || im.naturalWidth === 0) "
    "broken.push(im.getAttribute('src'));\n"
    "  }\n"
    "  document.body.setAttribute('data-images', document.images.length);\n"
    "  document.body.setAttribute('data-broken-images', "
    "broken.join(' ') || 'none');\n"
    "});\n";

std::string Figure(const std::string& file, const std::string& alt) {
  return HtmlImage("figures/" + file, alt);
}

std::string EyeFigure(int eye, const std::string& what) {
  const std::string id = std::to_string(eye);
  return Figure("eye_" + id + "_" + what + ".png", what + " of eye " + id);
}

// A working distance in m, or "> range" when the curve does not reach it.
std::string WorkingDistance(const std::optional<double>& m) {
  return m ? FormatDouble("%.1f", *m) : "&gt; range";
}

std::string SummarySection(const Inspection& inspection,
                           const Calibration& calibration,
                           const std::string& calibration_file) {
  std::ostringstream html;
  html << "<h1>omma inspect</h1>\n<p>Calibration <code>"
       << HtmlEscape(calibration_file) << "</code> ("
       << HtmlEscape(calibration.method) << ") of dataset <code>"
       << HtmlEscape(inspection.dataset) << "</code>. No truth was read. <b>"
       << inspection.OkCount() << " of " << inspection.eyes.size()
       << " eyes ok.</b> Unit robust residual sigma "
       << HtmlNumber(inspection.robust_sigma_px) << " px, median eye RMS "
       << HtmlNumber(inspection.median_eye_rms_px) << " px, boards at a median "
       << HtmlNumber(inspection.median_board_distance_mm / 1000.0, "%.2f")
       << " m. The method is described in docs/inspect.md; the verdicts' "
          "thresholds are in inspect.json.</p>\n";
  html << "<h2>Verdicts and capture advice</h2>\n";
  if (inspection.advice.empty()) {
    html << "<p>Every eye is ok: nothing to shoot again.</p>\n";
  } else {
    html << "<ul>\n";
    for (const std::string& a : inspection.advice) {
      html << "<li>" << HtmlEscape(a) << "</li>\n";
    }
    html << "</ul>\n";
  }
  html << "<h2>The unit at a glance</h2>\n"
       << Figure("layout_rms.png", "residual RMS per eye")
       << Figure("layout_coverage.png", "coverage per eye")
       << Figure("layout_error_3m.png", "predicted error at 3 m") << "\n";
  return html.str();
}

std::string ShellPriorSection(const Inspection& inspection,
                              const Calibration& calibration) {
  const ShellPriorCheck& s = inspection.shell_prior;
  if (!s.available) {
    return "<h2>Shell prior against the data</h2>\n<p>The calibration has "
           "no shell-prior estimate (method " +
           HtmlEscape(calibration.method) + ").</p>\n";
  }
  HtmlTable table({"", "stated", "estimated from the prior's residuals"});
  table.AddRow({HtmlCell("eye position spread (mm, per axis)", "l"),
                HtmlNumber(s.stated_position_sigma_mm),
                HtmlNumber(s.estimated_position_sigma_mm)});
  table.AddRow({HtmlCell("eye axis spread (deg, per tilt)", "l"),
                HtmlNumber(s.stated_axis_sigma_deg),
                HtmlNumber(s.estimated_axis_sigma_deg)});
  return "<h2>Shell prior against the data</h2>\n" + table.Markup();
}

std::string ResidualSection(const Inspection& inspection) {
  std::string html =
      "<h2>Residual patterns</h2>\n<p>Mean residual vectors per 24 px cell "
      "of the six eyes with the largest RMS (a systematic pattern means "
      "unmodelled distortion or a bad board; red crosses are outliers), and "
      "the residual against the radius in the disc for all eyes "
      "pooled.</p>\n";
  std::vector<const EyeInspection*> worst;
  for (const EyeInspection& e : inspection.eyes) {
    if (e.calibrated) worst.push_back(&e);
  }
  std::sort(worst.begin(), worst.end(),
            [](const EyeInspection* a, const EyeInspection* b) {
              return a->rms_px > b->rms_px;
            });
  for (size_t i = 0; i < std::min<size_t>(6, worst.size()); ++i) {
    html += EyeFigure(worst[i]->eye, "residuals");
  }
  return html + Figure("residual_radius.png", "residual against radius") + "\n";
}

std::string ProjectionSection(const InspectionOptions& options) {
  std::string html =
      "<h2>Projection uncertainty</h2>\n<p>Per eye, the median over its "
      "disc of the 1-sigma (per coordinate) with which the calibration's "
      "covariance projects a point seen at that distance (mrcal's "
      "projection uncertainty, in the rig frame; the shell prior's gauge "
      "makes this the eyes' absolute uncertainty, larger than the relative "
      "one that 3D measurement needs).</p>\n";
  for (size_t k = 0; k < options.projection_distances_mm.size(); ++k) {
    html += Figure("projection_" + std::to_string(k) + ".png",
                   "projection uncertainty");
  }
  return html + "\n";
}

std::string ErrorSection(const Inspection& inspection,
                         const Calibration& calibration,
                         const InspectionOptions& options) {
  std::ostringstream html;
  html << "<h2>Predicted 3D error against distance</h2>\n<p>1-sigma "
          "relative distance error of a spot "
       << HtmlNumber(options.spot_offset_deg, "%.1f")
       << " deg off each eye's axis, centroid sigma "
       << HtmlNumber(options.spot_sigma_px, "%.3f")
       << " px, from the calibration's covariances (cross-covariances "
          "included). Median over the eyes: ";
  if (inspection.pooled_error.empty()) {
    html << "none: the calibration gives no covariances (method "
         << HtmlEscape(calibration.method)
         << "), and the centroid noise alone says nothing of its error. ";
  }
  for (const PooledErrorCurve& p : inspection.pooled_error) {
    html << "<b>" << HtmlEscape(p.method) << "</b> reaches 1 % at "
         << WorkingDistance(p.distance_at_1pct_m) << " m and 5 % at "
         << WorkingDistance(p.distance_at_5pct_m) << " m; ";
  }
  html << "</p>\n"
       << Figure("error_nview.png", "predicted error, n-view")
       << Figure("error_avg-binocular.png",
                 "predicted error, averaged binocular")
       << "\n";
  return html.str();
}

std::string CrossValidationSection(const CrossValidation& cv) {
  std::ostringstream html;
  html << "<h2>Cross-validation</h2>\n<p>" << HtmlEscape(cv.note);
  if (!cv.run) {
    html << "</p>\n";
    return html.str();
  }
  html << ": every adjacent pair's disparity difference between the two "
          "half calibrations against its predicted sigma. ";
  for (size_t k = 0; k < cv.distances_mm.size(); ++k) {
    html << "At " << HtmlNumber(cv.distances_mm[k] / 1000.0, "%.0f")
         << " m: RMS of measured / predicted "
         << HtmlNumber(cv.z_rms[k], "%.2f")
         << " (1 when the covariances are honest), median difference "
         << HtmlNumber(cv.median_difference_px[k], "%.4f") << " px. ";
  }
  html << "</p>\n"
       << Figure("cross_validation.png", "cross-validation") << "\n";
  return html.str();
}

// One row of the table of every eye.
std::vector<HtmlCell> EyeRow(const EyeInspection& e) {
  std::string verdict = e.verdict;
  for (size_t i = 1; i < e.reasons.size(); ++i) verdict += ", " + e.reasons[i];
  std::vector<HtmlCell> row = {
      std::to_string(e.eye),
      HtmlCell(HtmlEscape(verdict), e.verdict == "ok" ? "ok l" : "bad l"),
      std::to_string(e.exposures_used),
      std::to_string(e.corners_used),
      HtmlNumber(e.rms_px),
      HtmlNumber(e.view_bias_z, "%.2f"),
      std::to_string(e.outliers()),
      HtmlNumber(100.0 * e.coverage, "%.0f %%")};
  const double nan = std::nan("");
  const bool u = e.has_uncertainty;
  row.push_back(HtmlNumber(u ? e.sigma_fx_px : nan, "%.2f"));
  row.push_back(
      HtmlNumber(u ? std::hypot(e.sigma_cx_px, e.sigma_cy_px) : nan, "%.2f"));
  row.push_back(HtmlNumber(u ? e.sigma_rotation_deg : nan, "%.3f"));
  row.push_back(HtmlNumber(u ? e.sigma_position_mm : nan, "%.3f"));
  if (const ErrorCurve* nview = CurveOf(e, "nview")) {
    row.push_back(WorkingDistance(nview->distance_at_1pct_m));
    row.push_back(WorkingDistance(nview->distance_at_5pct_m));
  } else {
    row.insert(row.end(), 2, HtmlCell("&ndash;"));
  }
  row.push_back(HtmlNumber(e.cross_validation_ratio, "%.2f"));
  return row;
}

std::string EyeTable(const Inspection& inspection) {
  HtmlTable table({"eye", "verdict", "exposures", "corners", "RMS px",
                   "view bias z", "outliers", "coverage", "&sigma; fx px",
                   "&sigma; pp px", "&sigma; rot deg", "&sigma; pos mm",
                   "n-view 1 % at m", "n-view 5 % at m", "CV ratio"});
  for (const EyeInspection& e : inspection.eyes) {
    table.AddRow(EyeRow(e), "eye-" + std::to_string(e.eye));
  }
  return "<h2>Every eye</h2>\n" + table.Markup();
}

std::string Galleries(const Inspection& inspection,
                      const InspectionOptions& options) {
  std::string html =
      "<h2>Coverage and residuals of every eye</h2>\n<p>Green: within " +
      HtmlNumber(options.coverage_radius_fraction * 100.0, "%.0f") +
      " % of the disc radius of a used corner; red: not covered.</p>\n";
  for (const char* what : {"coverage", "residuals"}) {
    html += "<div class=\"gallery\">\n";
    for (const EyeInspection& e : inspection.eyes) {
      html += "<div>" + EyeFigure(e.eye, what) + "</div>";
    }
    html += "\n</div>\n";
  }
  return html;
}

}  // namespace

void WriteInspectionReport(AtomicDirectory& out, const Inspection& inspection,
                           const Calibration& calibration,
                           const InspectionOptions& options,
                           const std::string& calibration_file) {
  WriteFigures(out, inspection, calibration, options);
  WriteJsonFile(out.FilePath("inspect.json"),
                InspectionToJson(inspection, options));
  const std::string body =
      SummarySection(inspection, calibration, calibration_file) +
      ShellPriorSection(inspection, calibration) + ResidualSection(inspection) +
      ProjectionSection(options) +
      ErrorSection(inspection, calibration, options) +
      CrossValidationSection(inspection.cross_validation) +
      EyeTable(inspection) + Galleries(inspection, options);
  WriteFileAtomically(
      out.FilePath("index.html"),
      HtmlPage("omma inspect", kPageStyle, body, kImageCheckScript));
}

}  // namespace omma
