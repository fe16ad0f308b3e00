// Print-ready files of a CALTag sheet (printed_sheet.h) at true scale:
// a vector PDF or SVG and an antialiased PNG raster (`omma board`).
#ifndef OMMA_DATASETS_SYNTHETIC_BOARD_PRINTER_H_
#define OMMA_DATASETS_SYNTHETIC_BOARD_PRINTER_H_

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "datasets-synthetic/printed_sheet.h"

namespace omma {

// PDF points per millimetre: 1 pt = 1/72 inch.
constexpr double kPointsPerMm = 72.0 / 25.4;

// The sheet's one-line label: "CALTag R x C markers of P mm, codes F to
// L - print at 100 %, no scaling".
std::string SheetLabel(const PrintedSheet& sheet);

// A one-page vector PDF (cairo) of the sheet: the page is the sheet,
// width_mm x height_mm at kPointsPerMm. Black: the pattern's cells
// (pitch / 8) merged into horizontal runs, runs of equal extent on
// consecutive rows merged into one rectangle, and the orientation dot; the
// paper stays unpainted (white). When the margin holds letters of at least
// 2 mm, its bottom strip right of the dot carries SheetLabel() and a scale
// bar (the longest of 200, 100, 50, 20 or 10 mm that fits, ticks every
// tenth) to check the print's scale with a ruler. Title metadata: the label.
std::string SheetPdf(const PrintedSheet& sheet);
// The same page as SVG (units: pt).
std::string SheetSvg(const PrintedSheet& sheet);

// An 8-bit grey raster of the sheet at `dots_per_inch`: ceil(size / pixel)
// pixels of 25.4 / dots_per_inch mm, row 0 at the sheet's top edge, column
// 0 at its left edge (pixels past the sheet's right or top edge are
// paper). Pixel value = 255 x the white fraction of the pixel: one sample
// where the pixel is one shade, else the mean of supersampling^2 samples
// on a regular grid. Throws std::invalid_argument for dots_per_inch <= 0
// or supersampling < 1.
cv::Mat RasterizeSheet(const PrintedSheet& sheet, double dots_per_inch,
                       int supersampling = 4);

// Writes the sheet to `path` by its extension: ".pdf" (SheetPdf), ".svg"
// (SheetSvg) or ".png" (RasterizeSheet at dots_per_inch, the scale in a
// pHYs chunk; the sheet as the simulator photographs it, without the
// margin's label and scale bar); atomically.
// Throws FormatError naming the path for another extension
// (CheckOutputExtension with kSheetExtensions) or when it cannot be
// written.
inline const std::vector<std::string> kSheetExtensions = {".pdf", ".svg",
                                                          ".png"};
void WriteSheet(const std::string& path, const PrintedSheet& sheet,
                double dots_per_inch);

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_BOARD_PRINTER_H_
