// omma detect: the CALTag grid corners of one image, as a CSV.
#include <gflags/gflags.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/command.h"
#include "cli/flags.h"
#include "detect/caltag_detector.h"
#include "detect/image_set_detection.h"
#include "detect/raw_detection.h"
#include "eval/detection_errors.h"
#include "image/raw_image.h"
#include "model/board.h"
#include "model/dataset.h"
#include "model/file_io.h"
#include "model/observations.h"
#include "model/parallel.h"
#include "model/statistics.h"
#include "model/unit_design.h"

DEFINE_int32(board_rows, 0, "detect: markers per board column (rows).");
DEFINE_int32(board_cols, 0, "detect: markers per board row (columns).");
DEFINE_string(mask, "",
              "detect: optional mask image of the same size, non-zero "
              "where pixels are valid (e.g. a sub-image's disc).");
DEFINE_int32(repeat, 1,
             "detect: run the detection this many times and print the "
             "first and the median time (a benchmark).");

DEFINE_string(images, "",
              "detect: a folder of photographs of the board (PNG, TIFF, "
              "JPEG, PGM; 8 or 16 bit; colour converted to grey), taken in "
              "the natural order of their names.");
DEFINE_string(design, "",
              "The unit's design file (omma.unit_design, `omma design`).");
DEFINE_string(board, "",
              "The board file (omma.board, the board.json `omma board` "
              "writes).");
DEFINE_string(dark, "",
              "detect --images: a dark frame (lens capped, the same exposure "
              "settings), subtracted first.");
OMMA_FLAG_RANGE(board_rows, omma::NumberRange::AtLeast(0));
OMMA_FLAG_RANGE(board_cols, omma::NumberRange::AtLeast(0));
OMMA_FLAG_RANGE(repeat, omma::NumberRange::In(1, 10000));

namespace omma::cli {
namespace {

// The board's pitch plays no part in detection.
constexpr double kAnyPitchMm = 1.0;

Board DetectionBoardFromFlags() {
  if (FLAGS_board_rows < 1 || FLAGS_board_cols < 1) {
    throw std::invalid_argument(
        "--board_rows and --board_cols are required (markers, >= 1)");
  }
  try {
    return Board(FLAGS_board_rows, FLAGS_board_cols, kAnyPitchMm,
                 FLAGS_first_code);
  } catch (const std::invalid_argument& e) {  // too many markers
    throw std::invalid_argument(
        std::string("--board_rows, --board_cols, --first_code: ") + e.what());
  }
}

std::string CornersCsv(const CaltagDetection& detection) {
  std::string csv = "grid_row,grid_col,x_px,y_px\n";
  char line[96];
  for (const CaltagCorner& c : detection.corners) {
    std::snprintf(line, sizeof(line), "%d,%d,%.6f,%.6f\n", c.grid_row,
                  c.grid_col, c.position_px.x, c.position_px.y);
    csv += line;
  }
  return csv;
}

void PrintStats(const CaltagDetectionStats& s) {
  std::printf("  quad candidates %d, markers decoded %d, rejected %d",
              s.quad_candidates, s.markers_decoded, s.MarkersRejected());
  const char* separator = " (";
  for (int i = 0; i < kMarkerRejectionCount; ++i) {
    if (s.markers_rejected[i] == 0) continue;
    std::printf("%s%s %d", separator,
                MarkerRejectionName(static_cast<MarkerRejection>(i)).c_str(),
                s.markers_rejected[i]);
    separator = ", ";
  }
  std::printf("%s\n", separator[0] == ',' ? ")" : "");
  std::printf(
      "  corners: from markers %d, predicted %d, refined %d, off the grid "
      "%d, validated %d\n",
      s.corners_from_markers, s.corners_predicted, s.corners_refined,
      s.corners_off_grid, s.corners_validated);
}

cv::Mat MaskFromFlag(const cv::Mat& image) {
  if (FLAGS_mask.empty()) return cv::Mat();
  const cv::Mat mask = ReadRawImage(FLAGS_mask);
  if (mask.size() != image.size()) {
    throw FormatError(
        FLAGS_mask + ": mask of " + std::to_string(mask.cols) + " x " +
        std::to_string(mask.rows) + " px, expected the image's " +
        std::to_string(image.cols) + " x " + std::to_string(image.rows));
  }
  return mask != 0;
}

// The terminal progress line of a long detection: done/total, images per
// second and the time left; one plain line per image when stdout is not a
// terminal (a log).
ImageDetectionProgress DetectionProgressPrinter() {
  const bool terminal = isatty(fileno(stdout)) != 0;
  const auto start = std::chrono::steady_clock::now();
  return [terminal, start](const ImageDetectionReport& image, int done,
                           int total) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count();
    const double rate = done / std::max(elapsed, 1e-9);
    const double left = (total - done) / std::max(rate, 1e-9);
    if (!image.skipped.empty()) {
      std::fprintf(stderr, "%sskipped: %s\n", terminal ? "\r\033[K" : "",
                   image.skipped.c_str());
    }
    if (terminal) {
      std::printf("\r\033[Kdetect: %d/%d images, %.2f images/s, ETA %.0f s",
                  done, total, rate, left);
      if (done == total) std::printf("\n");
    } else {
      std::printf(
          "detect: %d/%d %s: %d discs, %d corners, %.2f s%s; %.2f images/s, "
          "ETA %.0f s\n",
          done, total, image.file.c_str(), image.discs, image.corners,
          image.seconds, image.skipped.empty() ? "" : " (skipped)", rate, left);
    }
    std::fflush(stdout);
  };
}

RawDetectionOptions DetectionOptionsFromFlags() {
  RawDetectionOptions options;
  options.threads = FLAGS_threads > 0 ? FLAGS_threads : HardwareThreads();
  return options;
}

void PrintDetectionSummary(const ImageSetDetection& detection) {
  std::printf("%s\n", DetectionSummary(detection).c_str());
  for (const ImageDetectionReport& r : detection.images) {
    if (!r.skipped.empty()) std::printf("  skipped %s\n", r.skipped.c_str());
  }
}

// --dataset: every raw image of the dataset's manifest, into a new dataset
// folder that `omma calibrate` reads.
int RunDetectDataset() {
  RequireFlag("out", FLAGS_out);
  const Dataset dataset = ReadDataset(FLAGS_dataset);
  const DatasetManifest& source = dataset.manifest;
  if (source.images.exposures.empty()) {
    throw std::invalid_argument(
        FLAGS_dataset +
        "/manifest.json: files.images.exposures: no raw "
        "images (simulate with --render)");
  }
  std::vector<ImageToDetect> images;
  for (const ExposureImage& image : source.images.exposures) {
    images.push_back(
        {image.exposure, dataset.FilePath(image.file), image.file});
  }
  AtomicDirectory out(FLAGS_out, "dataset", FLAGS_force, dataset.InputFiles());
  const ShellLayout layout(source.shell, source.sensor);
  const ImageSetDetection detection =
      DetectImageSet(images, layout, dataset.board, DetectionOptionsFromFlags(),
                     FlatDarkCorrection(), DetectionProgressPrinter());

  int skipped = 0;
  for (const ImageDetectionReport& r : detection.images) {
    skipped += !r.skipped.empty();
  }
  if (skipped == static_cast<int>(detection.images.size())) {
    throw std::runtime_error(
        "no image could be used: all " + std::to_string(skipped) +
        " were skipped (the first: " + detection.images.front().skipped + ")");
  }
  DatasetManifest manifest = source;
  manifest.observations = static_cast<int>(detection.observations.size());
  manifest.images = DatasetImages{};
  manifest.extra["detected_from"] = FLAGS_dataset;
  manifest.truth_file.clear();
  if (dataset.HasTruth()) {
    manifest.truth_file = "truth.json";
    WriteFileAtomically(out.FilePath("truth.json"),
                        ReadFileToString(dataset.TruthPath()));
  }
  WriteJsonFile(out.FilePath("manifest.json"), ManifestToJson(manifest));
  if (dataset.design) {
    WriteUnitDesign(out.FilePath(manifest.design_file), *dataset.design);
  }
  WriteBoard(out.FilePath(manifest.board_file), dataset.board);
  WriteObservations(out.FilePath(manifest.observations_file),
                    detection.observations);
  WriteJsonFile(out.FilePath("detection.json"),
                DetectionReportToJson(FLAGS_dataset, detection));
  PrintDetectionSummary(detection);
  const DatasetImages& truth_files = source.images;
  if (!truth_files.corners_truth.empty() &&
      !truth_files.corners_decodable.empty()) {
    const DetectionErrors errors = CompareDetections(
        detection.observations,
        ReadObservations(dataset.FilePath(truth_files.corners_truth)),
        ReadObservations(dataset.FilePath(truth_files.corners_decodable)));
    WriteJsonFile(out.FilePath("detection_errors.json"),
                  DetectionErrorsToJson(errors));
    std::printf(
        "against the truth: %.2f %% of the %d corners beside a decodable "
        "marker found, %d wrong ids, RMS %.4f px (max %.3f px)\n",
        100.0 * errors.recall, errors.decodable, errors.wrong, errors.rms_px,
        errors.max_error_px);
  }
  out.Commit();
  std::printf("written %s (observations.csv, detection.json)\n",
              FLAGS_out.c_str());
  return 0;
}

FlatDarkCorrection CorrectionFromFlags() {
  const cv::Mat flat =
      FLAGS_flat.empty() ? cv::Mat() : ReadRawImage(FLAGS_flat);
  const cv::Mat dark =
      FLAGS_dark.empty() ? cv::Mat() : ReadRawImage(FLAGS_dark);
  return FlatDarkCorrection(flat, dark, FLAGS_flat, FLAGS_dark);
}

// --images: a folder of photographs, the unit's design and the board, into
// a dataset folder without truth that `omma calibrate` reads.
int RunDetectImages() {
  RequireFlag("design", FLAGS_design);
  RequireFlag("board", FLAGS_board);
  RequireFlag("out", FLAGS_out);
  std::vector<std::string> inputs = {FLAGS_images, FLAGS_design, FLAGS_board};
  for (const std::string& frame : {FLAGS_flat, FLAGS_dark}) {
    if (!frame.empty()) inputs.push_back(frame);
  }
  AtomicDirectory out(FLAGS_out, "dataset", FLAGS_force, inputs);
  const UnitDesign design = ReadUnitDesign(FLAGS_design);
  const Board board = ReadBoard(FLAGS_board);
  const std::vector<ImageToDetect> images = ImagesOfFolder(FLAGS_images);
  const FlatDarkCorrection correction = CorrectionFromFlags();
  const ShellLayout layout = design.Layout();
  std::printf("detect: %zu images in %s, unit \"%s\" (%d eyes)\n",
              images.size(), FLAGS_images.c_str(), design.name.c_str(),
              layout.EyeCount());
  const ImageSetDetection detection =
      DetectImageSet(images, layout, board, DetectionOptionsFromFlags(),
                     correction, DetectionProgressPrinter());
  if (detection.Used() == 0) {
    throw std::runtime_error("no image of " + FLAGS_images +
                             " could be used (each is named above)");
  }
  DatasetManifest manifest;
  manifest.name = design.name;
  manifest.shell = design.shell;
  manifest.sensor = design.sensor;
  manifest.eyes = layout.EyeCount();
  manifest.pairs = static_cast<int>(layout.AdjacentPairs().size());
  manifest.exposures = static_cast<int>(images.size());
  manifest.observations = static_cast<int>(detection.observations.size());
  manifest.design_file = "design.json";
  manifest.extra["detected_from"] = FLAGS_images;
  WriteJsonFile(out.FilePath("manifest.json"), ManifestToJson(manifest));
  WriteUnitDesign(out.FilePath(manifest.design_file), design);
  WriteBoard(out.FilePath(manifest.board_file), board);
  WriteObservations(out.FilePath(manifest.observations_file),
                    detection.observations);
  WriteJsonFile(out.FilePath("detection.json"),
                DetectionReportToJson(FLAGS_images, detection));
  PrintDetectionSummary(detection);
  out.Commit();
  std::printf(
      "written %s (manifest.json, design.json, board.json, observations.csv, "
      "detection.json)\n",
      FLAGS_out.c_str());
  return 0;
}

int RunDetect(const std::vector<std::string>&) {
  const int modes =
      !FLAGS_dataset.empty() + !FLAGS_images.empty() + !FLAGS_image.empty();
  if (modes > 1) {
    throw std::invalid_argument(
        "--dataset, --images and --image exclude each other");
  }
  if (!FLAGS_images.empty()) return RunDetectImages();
  if (!FLAGS_dataset.empty()) return RunDetectDataset();
  RequireFlag("image", FLAGS_image);
  RequireFlag("out", FLAGS_out);
  const Board board = DetectionBoardFromFlags();
  CheckOutputAgainstInputs(FLAGS_out, {FLAGS_image, FLAGS_mask});
  CheckOutputFile(FLAGS_out);
  const cv::Mat image = ReadRawImage(FLAGS_image);
  const cv::Mat mask = MaskFromFlag(image);
  CaltagDetection detection;
  // Wall and process CPU time per run: on a shared machine the CPU time
  // is the detector's own cost.
  std::vector<double> wall_ms, cpu_ms;
  for (int run = 0; run < FLAGS_repeat; ++run) {
    const auto start = std::chrono::steady_clock::now();
    const std::clock_t cpu_start = std::clock();
    detection = DetectCaltag(image, board, {}, mask);
    cpu_ms.push_back(1000.0 * (std::clock() - cpu_start) / CLOCKS_PER_SEC);
    wall_ms.push_back(std::chrono::duration<double, std::milli>(
                          std::chrono::steady_clock::now() - start)
                          .count());
  }
  WriteFileAtomically(FLAGS_out, CornersCsv(detection));
  std::printf("%s: %d x %d px, board %d x %d markers from code %d\n",
              FLAGS_image.c_str(), image.cols, image.rows, board.rows(),
              board.cols(), board.first_code());
  PrintStats(detection.stats);
  if (FLAGS_repeat == 1) {
    std::printf("detected %zu corners in %.2f ms (%.2f ms CPU)\n",
                detection.corners.size(), wall_ms[0], cpu_ms[0]);
  } else {
    const double first = wall_ms[0];
    std::printf(
        "detected %zu corners in %.2f ms (%.2f ms CPU; median of %d runs; "
        "the first, with one-time set-up, %.2f ms)\n",
        detection.corners.size(), Median(wall_ms), Median(cpu_ms), FLAGS_repeat,
        first);
  }
  std::printf("written %s\n", FLAGS_out.c_str());
  return 0;
}

}  // namespace

Command DetectCommand() {
  Command command;
  command.name = "detect";
  command.summary =
      "detect CALTag corners: a dataset's raw images, or one image";
  command.usage =
      "omma detect --images DIR --design unit.json --board board.json\n"
      "            [--flat FILE] [--dark FILE] [--threads N] --out D\n"
      "omma detect --dataset D --out D2 [--threads N]\n"
      "omma detect --image FILE --board-rows R --board-cols C\n"
      "            [--first-code 0] [--mask FILE] [--repeat 1]\n"
      "            --out corners.csv\n\n"
      "--images: every image file in DIR (.png .tif .tiff .jpg .jpeg .pgm\n"
      ".pnm; 8 or 16 bit; colour converted to grey), in the natural order\n"
      "of their names (shot2 before shot10), numbered as exposures 0, 1,\n"
      "...; no manifest is needed. Each is corrected by --dark (subtracted)\n"
      "and --flat (vignetting gain) when given, its sub-image discs found\n"
      "and numbered with the design's layout, and its CALTag corners\n"
      "detected with the board of --board. Writes the folder D, a dataset\n"
      "without truth that omma calibrate reads: manifest.json,\n"
      "design.json, board.json, observations.csv (upright sub-image\n"
      "pixels) and detection.json (per image and per eye counts; each\n"
      "skipped image with the reason). A progress line shows images done,\n"
      "images per second and the time left (plain lines when stdout is not\n"
      "a terminal).\n\n"
      "--dataset: every raw image listed in D/manifest.json\n"
      "(files.images, omma simulate --render): the sub-image discs are\n"
      "found and numbered with the layout, each is cut upright and its\n"
      "CALTag corners detected with D's board. Writes the folder D2, a\n"
      "dataset that omma calibrate reads as it reads simulated corners:\n"
      "manifest.json, board.json, truth.json (when D has one),\n"
      "observations.csv (upright sub-image pixels) and detection.json\n"
      "(per image and per eye counts, skipped images with the reason).\n"
      "An unreadable, truncated or wrong-size image is skipped and named;\n"
      "the others go on. When D holds the true corners, the detections\n"
      "are judged against them (detection_errors.json: recall of the\n"
      "corners beside a decodable marker, wrong ids, RMS).\n\n"
      "--image: finds the grid corners of a CALTag board (layout 1: R x C "
      "markers\n"
      "carrying the code table's entries from --first-code in row-major\n"
      "order from the bottom row) in one image (PNG or any format OpenCV\n"
      "reads, 8 or 16 bit, colour converted to grey) and writes them as\n"
      "CSV with the header grid_row,grid_col,x_px,y_px: grid_row counts\n"
      "up from the board's bottom edge and grid_col from its left edge\n"
      "((R + 1) x (C + 1) corners, the outer border included), positions\n"
      "in OpenCV pixels (centre of the first pixel = 0,0), sorted by\n"
      "corner. Corners are reported only where --mask (if given) is\n"
      "non-zero around them. Prints the detector's counts and its time\n"
      "(--repeat N times it N times). A corner that fails any check is\n"
      "left out; an unreadable image is an error and writes nothing.\n"
      "Steps, options and accuracy: docs/detection.md.";
  command.flags = {"out"};
  command.modes = {
      {"images",
       "--images",
       "omma detect --images DIR --design unit.json --board board.json\n"
       "            [--flat FILE] [--dark FILE] [--threads N] [--force]\n"
       "            --out D\n\n"
       "A folder of photographs detected into the new dataset folder D\n"
       "without truth (see omma detect --help).",
       {"images", "design", "board", "flat", "dark", "threads", "force"}},
      {"dataset",
       "--dataset",
       "omma detect --dataset D --out D2 [--threads N] [--force]\n\n"
       "Every raw image listed in D/manifest.json, detected into the new\n"
       "dataset folder D2 (see omma detect --help). An existing D2 is\n"
       "replaced only when omma wrote it and --force is given.",
       {"dataset", "threads", "force"}},
      {"image",
       "--image",
       "omma detect --image FILE --board-rows R --board-cols C\n"
       "            [--first-code 0] [--mask FILE] [--repeat 1]\n"
       "            --out corners.csv\n\n"
       "The grid corners of one CALTag board image (see omma detect --help).",
       {"image", "board_rows", "board_cols", "first_code", "mask", "repeat"}}};
  command.selected_mode = [](const std::vector<std::string>&) {
    return std::string(!FLAGS_images.empty()    ? "images"
                       : !FLAGS_dataset.empty() ? "dataset"
                       : !FLAGS_image.empty()   ? "image"
                                                : "");
  };
  command.mode_key = "--images, --dataset or --image";
  command.run = RunDetect;
  return command;
}

}  // namespace omma::cli
