// omma board: a print-ready CALTag board at true scale and its board JSON.
#include "model/board.h"

#include <gflags/gflags.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "cli/command.h"
#include "cli/flags.h"
#include "datasets-synthetic/board_printer.h"
#include "model/file_io.h"

DEFINE_int32(rows, 15, "board: markers per column (the paper's A0: 15).");
DEFINE_int32(cols, 22, "board: markers per row (the paper's A0: 22).");
DEFINE_double(pitch_mm, 50.8, "board: marker side, mm (the paper's: 50.8).");
DEFINE_double(dpi, 300.0, "board: PNG resolution, dots per inch.");
DEFINE_double(margin_mm, omma::PrintedSheet::kDefaultMarginMm,
              "board: white paper around the printed border, mm; the "
              "orientation dot sits in its bottom-left corner (0: no dot).");
DEFINE_string(board_json, "",
              "board: where to write the board JSON (default: beside --out, "
              "its extension replaced by .json).");

OMMA_FLAG_RANGE(rows, omma::NumberRange::AtLeast(1));
OMMA_FLAG_RANGE(cols, omma::NumberRange::AtLeast(1));
OMMA_FLAG_RANGE(pitch_mm,
                omma::NumberRange::AboveAtMost(0.0, omma::kMaxPitchMm));
OMMA_FLAG_RANGE(dpi, omma::NumberRange::In(10.0, 2400.0));
OMMA_FLAG_RANGE(margin_mm, omma::NumberRange::In(0.0, 1000.0));

namespace omma::cli {
namespace {

Board PrintedBoardFromFlags() {
  try {
    return Board(FLAGS_rows, FLAGS_cols, FLAGS_pitch_mm, FLAGS_first_code);
  } catch (const std::invalid_argument& e) {  // too many markers
    throw std::invalid_argument(std::string("--rows, --cols, --first_code: ") +
                                e.what());
  }
}

int RunBoard(const std::vector<std::string>&) {
  RequireFlag("out", FLAGS_out);
  const Board board = PrintedBoardFromFlags();
  const PrintedSheet sheet(board, FLAGS_margin_mm);
  const std::string json_path =
      FLAGS_board_json.empty()
          ? std::filesystem::path(FLAGS_out).replace_extension(".json").string()
          : FLAGS_board_json;
  CheckOutputAgainstInputs(json_path, {FLAGS_out});
  // Both outputs checked before either is written.
  CheckOutputExtension(FLAGS_out, kSheetExtensions);
  CheckOutputFile(FLAGS_out);
  CheckOutputFile(json_path);
  WriteSheet(FLAGS_out, sheet, FLAGS_dpi);
  WriteBoard(json_path, board);
  std::printf(
      "board %d x %d markers of %.2f mm (codes %d..%d), sheet %.1f x %.1f mm\n"
      "written %s and %s\n",
      board.rows(), board.cols(), board.pitch_mm(), board.first_code(),
      board.first_code() + board.MarkerCount() - 1, sheet.width_mm(),
      sheet.height_mm(), FLAGS_out.c_str(), json_path.c_str());
  return 0;
}

}  // namespace

Command BoardCommand() {
  Command command;
  command.name = "board";
  command.summary = "print a CALTag calibration board (PDF, SVG or PNG)";
  command.usage =
      "omma board --out board.pdf|board.svg|board.png [--rows 15] [--cols 22]\n"
      "           [--pitch_mm 50.8] [--first_code 0] [--dpi 300]\n"
      "           [--margin_mm 10] [--board_json FILE]\n\n"
      "A print-ready CALTag board (layout 1: rows x cols markers with\n"
      "their code cells and a half-pitch checkerboard border) at true\n"
      "scale, on a sheet with a white margin and an orientation dot near\n"
      "the bottom-left corner (the board origin). .pdf or .svg: a vector\n"
      "page of exactly the sheet's size (print at 100 %, no fitting) with\n"
      "a label (size, codes) and a scale bar in the bottom margin to check\n"
      "the print with a ruler; .png: 8-bit grey at --dpi, antialiased, the\n"
      "scale in its pHYs chunk (no label: the sheet the simulator sees). The\n"
      "default is the paper's A0 board (15 x 22 markers of 50.8 mm; sheet\n"
      "1188.4 x 832.8 mm). The board JSON (\"omma.board\") goes beside it.";
  command.flags = {"out",        "rows", "cols",      "pitch_mm",
                   "first_code", "dpi",  "margin_mm", "board_json"};
  command.run = RunBoard;
  return command;
}

}  // namespace omma::cli
