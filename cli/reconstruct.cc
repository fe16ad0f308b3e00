// omma reconstruct: the reconstructed image and the depth map of one raw
// image (the paper's Fig. 12b and c).
#include <gflags/gflags.h>

#include <chrono>
#include <cstdio>
#include <future>
#include <stdexcept>
#include <string>

#include "cli/command.h"
#include "cli/flags.h"
#include "image/raw_image.h"
#include "measure/depth_map.h"
#include "measure/depth_outputs.h"
#include "model/calibration.h"
#include "model/file_io.h"
#include "model/parallel.h"

namespace omma::cli {
namespace {

int RunReconstruct(const std::vector<std::string>&) {
  RequireFlag("calib", FLAGS_calib);
  RequireFlag("image", FLAGS_image);
  RequireFlag("out", FLAGS_out);
  const auto start = std::chrono::steady_clock::now();
  const TriangulationMethod method = TriangulationFromFlag();
  if (method == TriangulationMethod::kBinocular) {
    throw std::invalid_argument(
        "--triangulation: expected avg-binocular or nview for a depth map");
  }
  std::vector<std::string> inputs = {FLAGS_calib, FLAGS_image};
  if (!FLAGS_flat.empty()) inputs.push_back(FLAGS_flat);
  AtomicDirectory out(FLAGS_out, "reconstruction", FLAGS_force, inputs);
  const int threads = FLAGS_threads > 0 ? FLAGS_threads : HardwareThreads();
  // The flat field is decoded on a second thread, beside the raw image.
  std::future<cv::Mat> flat_read = std::async(
      threads > 1 ? std::launch::async : std::launch::deferred,
      [] { return FLAGS_flat.empty() ? cv::Mat() : ReadRawImage(FLAGS_flat); });
  const Calibration calibration = ReadCalibration(FLAGS_calib);
  const cv::Mat raw = ReadRawImage(FLAGS_image);
  const cv::Mat flat = flat_read.get();
  if (flat.empty()) {
    Progress("no --flat: the vignetting is not divided out (less accurate)");
  }
  DepthMapOptions options;
  options.methods = {method};
  options.threads = threads;
  const DepthMap map = ComputeDepthMap(calibration, raw, FLAGS_image, flat,
                                       FLAGS_flat, options, Progress);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  WriteReconstruction(out, map, 0,
                      {{"image", FLAGS_image},
                       {"flat", FLAGS_flat},
                       {"calibration", FLAGS_calib},
                       {"calibration_method", calibration.method},
                       {"threads", options.threads},
                       {"seconds_total_before_writing", seconds}},
                      options.threads);
  out.Commit();
  const double total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  std::printf(
      "panorama %d x %d px: %d pixels owned by %d eyes, %d with a depth "
      "(%.1f %%), %s\n"
      "seconds: %.2f cells, %.2f matching, %.2f image, %.2f in all "
      "(%d threads)\nwritten %s/ (reconstructed.png, depth.png, depth.tiff, "
      "confidence.png, points.ply, reconstruction.json)\n",
      map.panorama.geometry().size, map.panorama.geometry().size,
      map.stats.panorama_pixels, map.stats.eyes_matched,
      map.stats.matched_pixels,
      100.0 * map.stats.matched_pixels / std::max(1, map.stats.panorama_pixels),
      MethodName(method).c_str(), map.stats.seconds_cells,
      map.stats.seconds_matching, map.stats.seconds_image, total,
      options.threads, FLAGS_out.c_str());
  return 0;
}

}  // namespace

Command ReconstructCommand() {
  Command command;
  command.name = "reconstruct";
  command.summary = "reconstructed image and depth map of one raw image";
  command.usage =
      "omma reconstruct --calib C.json --image raw.png --out DIR\n"
      "                 [--flat flat.png] [--triangulation "
      "avg-binocular|nview]\n"
      "                 [--threads N] [--force]\n\n"
      "The paper's 3D imaging (Fig. 12): every sub-image mapped onto one\n"
      "panorama of the rig's viewing sphere (azimuthal equidistant about\n"
      "the rig's +z, at the eyes' angular resolution) and blended, and for\n"
      "every panorama pixel that two eyes see, the range of its point:\n"
      "matched in the other eyes of its measurement unit along the\n"
      "calibration's epipolar curves (ZNCC, sub-pixel, checked across the\n"
      "eyes) and triangulated by --triangulation (docs/depth.md). Writes\n"
      "DIR/reconstructed.png, depth.png (colour, scale bar in metres),\n"
      "depth.tiff (float32 range in mm from the pixel's reference eye, 0\n"
      "where none), confidence.png, points.ply (rig frame, mm, coloured)\n"
      "and reconstruction.json; progress goes to stderr. An existing DIR is\n"
      "replaced only when omma wrote it and --force is given.";
  command.flags = {"calib", "image",         "flat",   "out",
                   "force", "triangulation", "threads"};
  command.run = RunReconstruct;
  return command;
}

}  // namespace omma::cli
