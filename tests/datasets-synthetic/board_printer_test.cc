#include "datasets-synthetic/board_printer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

#include "datasets-synthetic/printed_sheet.h"
#include "image/png_codec.h"
#include "model/file_io.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

// cairo writes page sizes with 6 decimals.
constexpr double kPagePrecisionPt = 1e-5;

// A board small enough to check cell by cell, with an odd pitch.
Board SmallBoard() { return Board(3, 5, 30.0, 7); }

// What a reader needs first of a PDF: the header, the end-of-file marker
// and a cross-reference offset.
void ExpectPdfFrame(const std::string& pdf) {
  EXPECT_EQ(pdf.rfind("%PDF-", 0), 0u);
  EXPECT_NE(pdf.find("startxref"), std::string::npos);
  EXPECT_NE(pdf.rfind("%%EOF"), std::string::npos);
}

// The strip of the bottom margin right of the orientation dot's corner
// square, where the label and the scale bar go, in raster pixels.
cv::Rect LabelStrip(const PrintedSheet& sheet, double dpi, cv::Size size) {
  const double pixel_mm = 25.4 / dpi;
  const int top = static_cast<int>(
      std::floor((sheet.height_mm() - sheet.margin_mm()) / pixel_mm));
  const int left = static_cast<int>(std::floor(sheet.margin_mm() / pixel_mm));
  return cv::Rect(left, top, size.width - left, size.height - top);
}

TEST(BoardPrinterTest, PdfIsWellFormedAndThePageIsTheSheetInPoints) {
  const PrintedSheet sheet(Board::PaperA0());
  const std::string pdf = SheetPdf(sheet);
  ExpectPdfFrame(pdf);
  std::smatch match;
  ASSERT_TRUE(std::regex_search(
      pdf, match, std::regex("/MediaBox \\[ ?0 0 ([0-9.]+) ([0-9.]+) ?\\]")));
  // 1168.4 mm of board and border plus 2 x 10 mm of margin, at 72 / 25.4.
  EXPECT_NEAR(std::stod(match[1]), (1168.4 + 20.0) * 72.0 / 25.4,
              kPagePrecisionPt);
  EXPECT_NEAR(std::stod(match[2]), (812.8 + 20.0) * 72.0 / 25.4,
              kPagePrecisionPt);
  // Merged runs keep the A0 board small.
  EXPECT_LT(pdf.size(), 200000u);
  EXPECT_EQ(SheetLabel(sheet),
            "CALTag 15 x 22 markers of 50.800 mm, codes 0 to 329 - print at "
            "100 %, no scaling");
}

TEST(BoardPrinterTest, SvgPageIsTheSheetInPoints) {
  const PrintedSheet sheet(SmallBoard());
  const std::string svg = SheetSvg(sheet);
  std::smatch match;
  ASSERT_TRUE(std::regex_search(
      svg, match,
      std::regex("<svg[^>]* width=\"([0-9.]+)pt\" height=\"([0-9.]+)pt\"")));
  EXPECT_NEAR(std::stod(match[1]), sheet.width_mm() * kPointsPerMm,
              kPagePrecisionPt);
  EXPECT_NEAR(std::stod(match[2]), sheet.height_mm() * kPointsPerMm,
              kPagePrecisionPt);
  EXPECT_NE(svg.rfind("</svg>"), std::string::npos);
}

// A real PDF reader draws the same sheet as the raster: poppler's
// pdftoppm (poppler-utils, installed by scripts/setup; skipped without).
TEST(BoardPrinterTest, PopplerRendersThePdfAsTheRaster) {
  if (std::system("command -v pdftoppm >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "pdftoppm (poppler-utils) is not installed";
  }
  constexpr double kDpi = 50.0;
  // Pixels an edge crosses may round either way.
  constexpr double kMaxDifferentFraction = 0.002;
  ScopedTestDir dir;
  const PrintedSheet sheet(SmallBoard());
  WriteSheet(dir.File("board.pdf"), sheet, kDpi);
  const std::string command =
      "pdftoppm -r 50 -gray " + dir.File("board.pdf") + " " + dir.File("page");
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const cv::Mat page = cv::imread(dir.File("page-1.pgm"), cv::IMREAD_GRAYSCALE);
  const cv::Mat raster = RasterizeSheet(sheet, kDpi);
  ASSERT_FALSE(page.empty());
  ASSERT_LE(std::abs(page.cols - raster.cols), 1);
  ASSERT_LE(std::abs(page.rows - raster.rows), 1);
  const cv::Rect common(0, 0, std::min(page.cols, raster.cols),
                        std::min(page.rows, raster.rows));
  // The label and the scale bar are on the page only: printed, there.
  const cv::Rect strip = LabelStrip(sheet, kDpi, common.size());
  EXPECT_GT(cv::countNonZero(page(strip) < 128), 0) << "no label printed";
  cv::Mat page_without_label = page(common).clone();
  raster(strip).copyTo(page_without_label(strip));
  cv::Mat difference;
  cv::absdiff(page_without_label, raster(common), difference);
  EXPECT_LT(cv::countNonZero(difference > 128),
            kMaxDifferentFraction * common.area());
}

// Every cell of the printed area, the border included, has its shade on
// the page a PDF reader draws (at a resolution where a cell is 8 px).
TEST(BoardPrinterTest, PdfCellsArePreciselyTheBlackCells) {
  if (std::system("command -v pdftoppm >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "pdftoppm (poppler-utils) is not installed";
  }
  const PrintedSheet sheet(SmallBoard());
  const double dpi = 8.0 * 25.4 / sheet.CellMm();
  ScopedTestDir dir;
  WriteSheet(dir.File("board.pdf"), sheet, dpi);
  const std::string command = "pdftoppm -r " + std::to_string(dpi) + " -gray " +
                              dir.File("board.pdf") + " " + dir.File("page");
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const cv::Mat page = cv::imread(dir.File("page-1.pgm"), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(page.empty());
  const double pixel_mm = 25.4 / dpi;
  const double cell = sheet.CellMm();
  const Board& board = sheet.board();
  for (int j = -4; j < board.rows() * 8 + 4; ++j) {
    for (int i = -4; i < board.cols() * 8 + 4; ++i) {
      const double x = (i + 0.5) * cell, y = (j + 0.5) * cell;
      const int column =
          static_cast<int>(std::floor((x - sheet.min_x_mm()) / pixel_mm));
      const int row =
          static_cast<int>(std::floor((sheet.max_y_mm() - y) / pixel_mm));
      ASSERT_TRUE(row >= 0 && row < page.rows && column >= 0 &&
                  column < page.cols);
      EXPECT_EQ(page.at<uint8_t>(row, column) > 128, board.IsWhiteAt(x, y))
          << "cell (" << i << ", " << j << ")";
    }
  }
}

TEST(BoardPrinterTest, PngPixelsAtCellCentresHaveTheCellsShadeAtTheDpi) {
  const PrintedSheet sheet(SmallBoard());
  constexpr double kDpi = 150.0;
  const cv::Mat raster = RasterizeSheet(sheet, kDpi);
  const double pixel_mm = 25.4 / kDpi;
  EXPECT_EQ(raster.cols,
            static_cast<int>(std::ceil(sheet.width_mm() / pixel_mm)));
  EXPECT_EQ(raster.rows,
            static_cast<int>(std::ceil(sheet.height_mm() / pixel_mm)));
  const Board& board = sheet.board();
  const double cell = sheet.CellMm();
  int black = 0;
  for (int j = -4; j < board.rows() * 8 + 4; ++j) {
    for (int i = -4; i < board.cols() * 8 + 4; ++i) {
      const double x = (i + 0.5) * cell, y = (j + 0.5) * cell;
      const int column =
          static_cast<int>(std::floor((x - sheet.min_x_mm()) / pixel_mm));
      const int row =
          static_cast<int>(std::floor((sheet.max_y_mm() - y) / pixel_mm));
      const bool white = board.IsWhiteAt(x, y);
      EXPECT_EQ(raster.at<uint8_t>(row, column), white ? 255 : 0)
          << "cell (" << i << ", " << j << ")";
      black += !white;
    }
  }
  EXPECT_GT(black, 0);
  // The orientation dot, and paper beside it.
  const Eigen::Vector2d mark = sheet.MarkCentre();
  const auto at = [&](double x, double y) {
    return raster.at<uint8_t>(
        static_cast<int>((sheet.max_y_mm() - y) / pixel_mm),
        static_cast<int>((x - sheet.min_x_mm()) / pixel_mm));
  };
  EXPECT_EQ(at(mark.x(), mark.y()), 0);
  EXPECT_EQ(at(mark.x() + 2 * sheet.MarkRadiusMm(), mark.y()), 255);
}

TEST(BoardPrinterTest, WrittenPngCarriesItsScaleAndPdfItsPage) {
  ScopedTestDir dir;
  const PrintedSheet sheet(SmallBoard());
  WriteSheet(dir.File("board.png"), sheet, 200.0);
  WriteSheet(dir.File("board.PDF"), sheet, 200.0);
  const std::string png = ReadFileToString(dir.File("board.png"));
  EXPECT_DOUBLE_EQ(PngPixelsPerMetre(png), std::round(200.0 / 0.0254));
  const cv::Mat back = cv::imread(dir.File("board.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(back != RasterizeSheet(sheet, 200.0)), 0);
  ExpectPdfFrame(ReadFileToString(dir.File("board.PDF")));
  EXPECT_EQ(dir.Entries(),
            std::vector<std::string>({"board.PDF", "board.png"}));
}

TEST(BoardPrinterTest, UnknownExtensionAndBadDpiAreErrors) {
  ScopedTestDir dir;
  const PrintedSheet sheet(SmallBoard());
  EXPECT_THROW(WriteSheet(dir.File("board.eps"), sheet, 300.0), FormatError);
  EXPECT_THROW(RasterizeSheet(sheet, 0.0), std::invalid_argument);
  EXPECT_THROW(PrintedSheet(SmallBoard(), -1.0), std::invalid_argument);
  EXPECT_TRUE(dir.Entries().empty());
}

// UniformShadeIn never claims one shade for a box that holds another.
TEST(PrintedSheetTest, UniformBoxesHoldOneShade) {
  const PrintedSheet sheet(SmallBoard());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(sheet.min_x_mm() - 5,
                                           sheet.max_x_mm() + 5);
  std::uniform_real_distribution<double> y(sheet.min_y_mm() - 5,
                                           sheet.max_y_mm() + 5);
  std::uniform_real_distribution<double> size(0.01, 8.0);
  int uniform = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const double x0 = x(rng), y0 = y(rng);
    const double x1 = x0 + size(rng), y1 = y0 + size(rng);
    const std::optional<Shade> shade = sheet.UniformShadeIn(x0, y0, x1, y1);
    if (!shade) continue;
    ++uniform;
    for (int k = 0; k <= 8; ++k) {
      for (int l = 0; l <= 8; ++l) {
        const double px = x0 + (x1 - x0) * k / 8.0;
        const double py = y0 + (y1 - y0) * l / 8.0;
        if (px >= sheet.max_x_mm() || py >= sheet.max_y_mm()) continue;
        ASSERT_EQ(sheet.ShadeAt(px, py), *shade) << px << ", " << py;
      }
    }
  }
  EXPECT_GT(uniform, 5000);
}

TEST(PrintedSheetTest, MarkSitsInTheBottomLeftMargin) {
  const PrintedSheet sheet(SmallBoard(), 12.0);
  const Eigen::Vector2d mark = sheet.MarkCentre();
  EXPECT_DOUBLE_EQ(mark.x(), -15.0 - 6.0);
  EXPECT_EQ(sheet.ShadeAt(mark.x(), mark.y()), Shade::kBlack);
  EXPECT_EQ(sheet.ShadeAt(-15.0 - 11.0, -15.0 - 11.0), Shade::kWhite);
  EXPECT_EQ(sheet.ShadeAt(-15.0 - 12.5, 0.0), Shade::kOffSheet);
  const PrintedSheet bare(SmallBoard(), 0.0);
  EXPECT_FALSE(bare.HasMark());
}

}  // namespace
}  // namespace omma
