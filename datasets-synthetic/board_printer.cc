#include "datasets-synthetic/board_printer.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <utility>
#include <vector>

#include "image/png_codec.h"
#include "model/file_io.h"
#include "model/parallel.h"

namespace omma {
namespace {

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

// cairo_write_func_t into a std::string.
cairo_status_t AppendToString(void* closure, const unsigned char* data,
                              unsigned int length) {
  try {
    static_cast<std::string*>(closure)->append(
        reinterpret_cast<const char*>(data), length);
  } catch (const std::bad_alloc&) {
    return CAIRO_STATUS_NO_MEMORY;
  }
  return CAIRO_STATUS_SUCCESS;
}

// The bottom margin's text and scale bar, drawn only when the margin holds
// letters of at least kMinLabelMm.
constexpr double kMinLabelMm = 2.0;
constexpr double kLabelHeightFraction = 0.3;  // of the margin
// Scale bar lengths tried, longest first; ticks every tenth.
constexpr double kScaleBarsMm[] = {200.0, 100.0, 50.0, 20.0, 10.0};

// The label and the scale bar in the bottom margin, right of the corner
// square that holds the orientation dot. Page points, y down.
void DrawMarginText(cairo_t* cr, const PrintedSheet& sheet) {
  const double margin = sheet.margin_mm();
  const double letter_mm = kLabelHeightFraction * margin;
  if (letter_mm < kMinLabelMm) return;
  const double k = kPointsPerMm;
  const double left = margin * k;  // past the corner square
  const double right = (sheet.width_mm() - margin) * k;
  const double baseline = (sheet.height_mm() - 0.35 * margin) * k;
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, letter_mm * k / 0.72);  // cap height ~0.72 em
  const std::string label = SheetLabel(sheet);
  cairo_text_extents_t text;
  cairo_text_extents(cr, label.c_str(), &text);
  if (left + text.x_advance > right) return;
  cairo_move_to(cr, left, baseline);
  cairo_show_text(cr, label.c_str());
  // The longest bar that fits beside the label with one letter of gap.
  const double gap = 2.0 * letter_mm * k;
  for (double length_mm : kScaleBarsMm) {
    const std::string caption = FormatNumber(length_mm) + " mm";
    cairo_text_extents_t caption_extents;
    cairo_text_extents(cr, caption.c_str(), &caption_extents);
    const double bar = length_mm * k;
    const double start = right - bar;
    if (start - gap - caption_extents.x_advance < left + text.x_advance + gap) {
      continue;
    }
    const double thickness = 0.08 * margin * k;
    const double tick = 0.5 * letter_mm * k;
    cairo_rectangle(cr, start, baseline - thickness, bar, thickness);
    for (int i = 0; i <= 10; ++i) {
      const double x = start + i * bar / 10.0;
      const double height = (i % 5 == 0 ? 2.0 : 1.0) * tick;
      cairo_rectangle(cr, std::min(x, right - thickness), baseline - height,
                      thickness, height);
    }
    cairo_fill(cr);
    cairo_move_to(cr, start - gap / 2 - caption_extents.x_advance, baseline);
    cairo_show_text(cr, caption.c_str());
    return;
  }
}

// The sheet on a cairo surface of sheet.width_mm() x sheet.height_mm()
// at kPointsPerMm: black cells as merged rectangles, the orientation dot,
// and the margin's label and scale bar. Page y points down, board y up.
void DrawSheet(cairo_t* cr, const PrintedSheet& sheet) {
  const double cell = sheet.CellMm();
  const double k = kPointsPerMm;
  const auto x_pt = [&](double x_mm) { return (x_mm - sheet.min_x_mm()) * k; };
  const auto y_pt = [&](double y_mm) { return (sheet.max_y_mm() - y_mm) * k; };
  cairo_set_source_rgb(cr, 0.0, 0.0, 0.0);
  for (const CellRectangle& r : BlackRectangles(sheet)) {
    cairo_rectangle(cr, x_pt(r.i0 * cell), y_pt(r.j1 * cell),
                    (r.i1 - r.i0) * cell * k, (r.j1 - r.j0) * cell * k);
  }
  cairo_fill(cr);
  if (sheet.HasMark()) {
    cairo_arc(cr, x_pt(sheet.MarkCentre().x()), y_pt(sheet.MarkCentre().y()),
              sheet.MarkRadiusMm() * k, 0.0, 2.0 * M_PI);
    cairo_fill(cr);
  }
  DrawMarginText(cr, sheet);
}

enum class VectorFormat { kPdf, kSvg };

std::string VectorSheet(const PrintedSheet& sheet, VectorFormat format) {
  std::string out;
  const double width = sheet.width_mm() * kPointsPerMm;
  const double height = sheet.height_mm() * kPointsPerMm;
  cairo_surface_t* surface = format == VectorFormat::kPdf
                                 ? cairo_pdf_surface_create_for_stream(
                                       AppendToString, &out, width, height)
                                 : cairo_svg_surface_create_for_stream(
                                       AppendToString, &out, width, height);
  if (format == VectorFormat::kPdf) {
    cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_TITLE,
                                   SheetLabel(sheet).c_str());
    cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_CREATOR,
                                   "omma board");
  } else {
    cairo_svg_surface_set_document_unit(surface, CAIRO_SVG_UNIT_PT);
  }
  cairo_t* cr = cairo_create(surface);
  DrawSheet(cr, sheet);
  cairo_show_page(cr);
  const cairo_status_t drawn = cairo_status(cr);
  cairo_destroy(cr);
  cairo_surface_finish(surface);
  const cairo_status_t finished = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  const cairo_status_t status =
      drawn != CAIRO_STATUS_SUCCESS ? drawn : finished;
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(std::string("drawing the board failed: ") +
                             cairo_status_to_string(status));
  }
  return out;
}

}  // namespace

std::string SheetLabel(const PrintedSheet& sheet) {
  const Board& board = sheet.board();
  char label[256];
  std::snprintf(label, sizeof(label),
                "CALTag %d x %d markers of %.3f mm, codes %d to %d - print at "
                "100 %%, no scaling",
                board.rows(), board.cols(), board.pitch_mm(),
                board.first_code(),
                board.first_code() + board.MarkerCount() - 1);
  return label;
}

std::string SheetPdf(const PrintedSheet& sheet) {
  return VectorSheet(sheet, VectorFormat::kPdf);
}

std::string SheetSvg(const PrintedSheet& sheet) {
  return VectorSheet(sheet, VectorFormat::kSvg);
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
  CheckOutputExtension(path, kSheetExtensions);
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& ch : extension) ch = static_cast<char>(std::tolower(ch));
  if (extension == ".pdf") {
    WriteFileAtomically(path, SheetPdf(sheet));
  } else if (extension == ".svg") {
    WriteFileAtomically(path, SheetSvg(sheet));
  } else {
    WritePngFile(path, RasterizeSheet(sheet, dots_per_inch), dots_per_inch);
  }
}

}  // namespace omma
