#include "datasets-synthetic/board_printer.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

#include "datasets-synthetic/png_file.h"
#include "model/file_io.h"
#include "model/parallel.h"

namespace omma {
namespace {

// Control-point distance of a quarter circle drawn as one cubic Bezier,
// in radii: 4/3 (sqrt 2 - 1).
constexpr double kBezierCircle = 0.5522847498307936;
constexpr int kBorderCells = PrintedSheet::kBorderCells;
constexpr int kCellsPerMarker = PrintedSheet::kCellsPerMarker;

// Cells [i0, i1) x [j0, j1) of pitch / 8, counted from the board origin.
struct CellRectangle {
  int i0, i1, j0, j1;
};

// The black runs [i0, i1) of cell row j.
std::vector<std::pair<int, int>> BlackRuns(const PrintedSheet& sheet, int j) {
  const Board& board = sheet.board();
  const double cell = sheet.CellMm();
  const int last = board.cols() * kCellsPerMarker + kBorderCells;
  std::vector<std::pair<int, int>> runs;
  int start = 0;
  bool in_run = false;
  for (int i = -kBorderCells; i <= last; ++i) {
    const bool black =
        i < last && !board.IsWhiteAt((i + 0.5) * cell, (j + 0.5) * cell);
    if (black && !in_run) start = i;
    if (!black && in_run) runs.emplace_back(start, i);
    in_run = black;
  }
  return runs;
}

// The printed pattern as few rectangles: horizontal runs of black cells,
// each merged with the runs of equal extent directly above it.
std::vector<CellRectangle> BlackRectangles(const PrintedSheet& sheet) {
  const int last = sheet.board().rows() * kCellsPerMarker + kBorderCells;
  std::map<std::pair<int, int>, int> open;  // run -> first row
  std::vector<CellRectangle> rectangles;
  for (int j = -kBorderCells; j <= last; ++j) {
    std::map<std::pair<int, int>, int> continued;
    if (j < last) {
      for (const auto& run : BlackRuns(sheet, j)) {
        const auto found = open.find(run);
        continued[run] = found == open.end() ? j : found->second;
        if (found != open.end()) open.erase(found);
      }
    }
    for (const auto& [run, first_row] : open) {
      rectangles.push_back({run.first, run.second, first_row, j});
    }
    open = std::move(continued);
  }
  return rectangles;
}

// "a b c ..." with 4 decimals (1e-4 pt = 35 nm).
std::string Numbers(std::initializer_list<double> values) {
  std::string out;
  for (double v : values) {
    char number[32];
    std::snprintf(number, sizeof(number), "%.4f", v);
    if (!out.empty()) out += ' ';
    out += number;
  }
  return out;
}

// The content stream: page coordinates in points, origin at the sheet's
// bottom-left corner.
std::string ContentStream(const PrintedSheet& sheet) {
  const double cell = sheet.CellMm();
  const auto x_pt = [&](double x_mm) {
    return (x_mm - sheet.min_x_mm()) * kPointsPerMm;
  };
  const auto y_pt = [&](double y_mm) {
    return (y_mm - sheet.min_y_mm()) * kPointsPerMm;
  };
  std::string content = "0 g\n";
  for (const CellRectangle& r : BlackRectangles(sheet)) {
    content += Numbers({x_pt(r.i0 * cell), y_pt(r.j0 * cell),
                        (r.i1 - r.i0) * cell * kPointsPerMm,
                        (r.j1 - r.j0) * cell * kPointsPerMm}) +
               " re\n";
  }
  content += "f\n";
  if (sheet.HasMark()) {
    const double cx = x_pt(sheet.MarkCentre().x());
    const double cy = y_pt(sheet.MarkCentre().y());
    const double r = sheet.MarkRadiusMm() * kPointsPerMm;
    const double k = kBezierCircle * r;
    // Four quarter arcs, counter-clockwise from (cx + r, cy).
    content += Numbers({cx + r, cy}) + " m\n";
    content += Numbers({cx + r, cy + k, cx + k, cy + r, cx, cy + r}) + " c\n";
    content += Numbers({cx - k, cy + r, cx - r, cy + k, cx - r, cy}) + " c\n";
    content += Numbers({cx - r, cy - k, cx - k, cy - r, cx, cy - r}) + " c\n";
    content += Numbers({cx + k, cy - r, cx + r, cy - k, cx + r, cy}) + " c\n";
    content += "h f\n";
  }
  return content;
}

std::string PdfString(const std::string& text) {
  std::string out = "(";
  for (char ch : text) {
    if (ch == '(' || ch == ')' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + ")";
}

}  // namespace

std::string SheetPdf(const PrintedSheet& sheet) {
  const Board& board = sheet.board();
  const std::string content = ContentStream(sheet);
  char title[200];
  std::snprintf(title, sizeof(title),
                "CALTag board %d x %d markers of %.3f mm, first code %d, "
                "margin %.3f mm; print at 100 %%",
                board.rows(), board.cols(), board.pitch_mm(),
                board.first_code(), sheet.margin_mm());
  const std::vector<std::string> objects = {
      "<< /Type /Catalog /Pages 2 0 R >>",
      "<< /Type /Pages /Kids [3 0 R] /Count 1 >>",
      "<< /Type /Page /Parent 2 0 R /MediaBox [" +
          Numbers({0.0, 0.0, sheet.width_mm() * kPointsPerMm,
                   sheet.height_mm() * kPointsPerMm}) +
          "] /Contents 4 0 R /Resources << >> >>",
      "<< /Length " + std::to_string(content.size()) + " >>\nstream\n" +
          content + "endstream",
      "<< /Title " + PdfString(title) + " /Creator (omma board) >>"};

  // PDF 1.4 file structure (ISO 32000-1, 7.5): header, objects, a
  // cross-reference table of 20-byte entries giving each object's byte
  // offset, the trailer and the offset of the table.
  std::string pdf = "%PDF-1.4\n%\xe2\xe3\xcf\xd3\n";
  std::vector<size_t> offsets;
  for (size_t i = 0; i < objects.size(); ++i) {
    offsets.push_back(pdf.size());
    pdf += std::to_string(i + 1) + " 0 obj\n" + objects[i] + "\nendobj\n";
  }
  const size_t xref = pdf.size();
  pdf += "xref\n0 " + std::to_string(objects.size() + 1) + "\n";
  pdf += "0000000000 65535 f \n";
  for (size_t offset : offsets) {
    char entry[24];
    std::snprintf(entry, sizeof(entry), "%010zu 00000 n \n", offset);
    pdf += entry;
  }
  pdf += "trailer\n<< /Size " + std::to_string(objects.size() + 1) +
         " /Root 1 0 R /Info 5 0 R >>\nstartxref\n" + std::to_string(xref) +
         "\n%%EOF\n";
  return pdf;
}

cv::Mat RasterizeSheet(const PrintedSheet& sheet, double dots_per_inch,
                       int supersampling) {
  if (!(dots_per_inch > 0.0) || !std::isfinite(dots_per_inch)) {
    throw std::invalid_argument("board raster: dpi: expected a number > 0");
  }
  if (supersampling < 1) {
    throw std::invalid_argument("board raster: supersampling: expected >= 1");
  }
  const double pixel_mm = 25.4 / dots_per_inch;
  const double columns = std::ceil(sheet.width_mm() / pixel_mm - 1e-9);
  const double lines = std::ceil(sheet.height_mm() / pixel_mm - 1e-9);
  // One byte per pixel: a raster beyond 2^30 pixels (A0 at about 1000 dpi)
  // is more than a printer needs and than many machines can hold.
  constexpr double kMaxPixels = 1073741824.0;
  if (columns * lines > kMaxPixels) {
    throw std::invalid_argument(
        "board raster: " + FormatNumber(columns) + " x " + FormatNumber(lines) +
        " px at " + FormatNumber(dots_per_inch) +
        " dpi exceeds the limit of 2^30 pixels; lower the dpi or print "
        "the PDF");
  }
  const int width = static_cast<int>(columns);
  const int height = static_cast<int>(lines);
  cv::Mat image(height, width, CV_8UC1);
  const double step = pixel_mm / supersampling;
  const int samples = supersampling * supersampling;
  ParallelFor(static_cast<size_t>(height), HardwareThreads(), [&](size_t r) {
    uint8_t* out = image.ptr<uint8_t>(static_cast<int>(r));
    const double y1 = sheet.max_y_mm() - r * pixel_mm;
    const double y0 = y1 - pixel_mm;
    for (int c = 0; c < width; ++c) {
      const double x0 = sheet.min_x_mm() + c * pixel_mm;
      const std::optional<Shade> uniform =
          sheet.UniformShadeIn(x0, y0, x0 + pixel_mm, y1);
      if (uniform) {
        out[c] = *uniform == Shade::kBlack ? 0 : 255;
        continue;
      }
      int white = 0;
      for (int sy = 0; sy < supersampling; ++sy) {
        for (int sx = 0; sx < supersampling; ++sx) {
          white += sheet.ShadeAt(x0 + (sx + 0.5) * step,
                                 y0 + (sy + 0.5) * step) != Shade::kBlack;
        }
      }
      out[c] = static_cast<uint8_t>((255 * white + samples / 2) / samples);
    }
  });
  return image;
}

void WriteSheet(const std::string& path, const PrintedSheet& sheet,
                double dots_per_inch) {
  const auto has_extension = [&](const std::string& extension) {
    if (path.size() <= extension.size()) return false;
    std::string tail = path.substr(path.size() - extension.size());
    for (char& ch : tail) ch = static_cast<char>(std::tolower(ch));
    return tail == extension;
  };
  if (has_extension(".pdf")) {
    WriteFileAtomically(path, SheetPdf(sheet));
  } else if (has_extension(".png")) {
    WritePngFile(path, RasterizeSheet(sheet, dots_per_inch), dots_per_inch);
  } else {
    throw std::invalid_argument(path +
                                ": unknown extension (expected .pdf or .png)");
  }
}

}  // namespace omma
