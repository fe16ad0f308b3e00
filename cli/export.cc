// omma export: a calibration in OpenCV's, Kalibr's or mrcal's format.
#include <gflags/gflags.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

#include "cli/command.h"
#include "cli/flags.h"
#include "export/calibration_export.h"
#include "model/calibration.h"

DEFINE_string(format, "",
              "export: opencv (one cv::FileStorage YAML), kalibr (a Kalibr "
              "camchain YAML) or mrcal (a folder of .cameramodel files).");
DEFINE_double(kalibr_max_refit_px, omma::ExportOptions().kalibr_max_refit_px,
              "export --format kalibr: the largest change (px) of an eye's "
              "projection over its disc that refitting k1, k2 without k3 "
              "may cost; beyond it the export fails naming the eye.");

namespace omma::cli {
namespace {

int RunExport(const std::vector<std::string>&) {
  RequireFlag("calib", FLAGS_calib);
  RequireFlag("format", FLAGS_format);
  RequireFlag("out", FLAGS_out);
  const ExportFormat format = ExportFormatFromName(FLAGS_format);
  ExportOptions options;
  options.inputs = {FLAGS_calib};
  options.kalibr_max_refit_px = FLAGS_kalibr_max_refit_px;
  options.force = FLAGS_force;
  const Calibration calibration = ReadCalibration(FLAGS_calib);
  const ExportResult result =
      ExportCalibration(calibration, format, FLAGS_out, options);
  std::fputs(FormatExportResult(result).c_str(), stdout);
  return 0;
}

}  // namespace

Command ExportCommand() {
  Command command;
  command.name = "export";
  command.summary = "write a calibration for OpenCV, Kalibr or mrcal";
  command.usage =
      "omma export --calib C.json --format opencv|kalibr|mrcal --out PATH\n"
      "            [--kalibr_max_refit_px 0.25]\n\n"
      "Writes the calibration C.json (omma calibrate) for other tools; the\n"
      "files are documented key by key in docs/formats.md (\"Exports\").\n"
      "Intrinsics are in each eye's upright sub-image pixels: upright\n"
      "pixel (x, y) is raw sensor pixel (window_x + S - 1 - x,\n"
      "window_y + S - 1 - y), the S x S window of the eye in C.json.\n\n"
      "  opencv  PATH is one cv::FileStorage YAML: per eye (eye_25) the\n"
      "          camera_matrix, distortion_coefficients (OpenCV's order:\n"
      "          k1 k2 p1 p2 k3 for opencv5, 8 or 12 for opencv8, opencv12),\n"
      "          image_size, and R, T (mm) of eye_from_rig; per adjacent\n"
      "          pair (pair_25_26) R, T of second_from_first, E and F\n"
      "          (x2^T F x1 = 0 in undistorted upright pixels); eye_ids,\n"
      "          pair_ids, the lens model, rig frame and omma version.\n"
      "  kalibr  PATH is a Kalibr camchain YAML: cam0, cam1, ... the eyes\n"
      "          in id order (omma_eye_id), pinhole with radtan distortion\n"
      "          [k1, k2, r1, r2], T_cn_cnm1 relative to the previous camera\n"
      "          in metres. radtan has no k3: k1, k2 are refitted with\n"
      "          k3 = 0 over each eye's disc, and the export fails when that\n"
      "          moves a projection by more than --kalibr_max_refit_px.\n"
      "  mrcal   PATH is a folder of eye_025.cameramodel files:\n"
      "          LENSMODEL_OPENCV5 [fx, fy, cx, cy, k1, k2, p1, p2, k3]\n"
      "          (LENSMODEL_OPENCV8, LENSMODEL_OPENCV12 for the richer\n"
      "          models),\n"
      "          extrinsics rt_cam_ref = eye_from_rig with the rig frame as\n"
      "          reference, in millimetres; the disc as valid region.\n\n"
      "Eyes that are not calibrated, or have no pose (zhang-pairs' rig\n"
      "did not reach them), are skipped and listed on stdout, with the\n"
      "pairs that need them; the export fails when no eye is left.\n"
      "One lens model per export: the eyes' (lens_model in C.json);\n"
      "eyes of OpenCV models of different sizes export as the largest,\n"
      "the others padded with zeros. kalibr carries opencv5 only and\n"
      "refuses the others by name.\n"
      "Outputs are written under a temporary name and renamed; --out may\n"
      "not be the --calib file.";
  command.flags = {"calib", "format", "out", "kalibr_max_refit_px", "force"};
  command.run = RunExport;
  return command;
}

}  // namespace omma::cli
