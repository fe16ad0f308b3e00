// A calibration written for other tools: `omma export` (docs/formats.md,
// "Exports"). The formats and what each carries:
//   opencv  one cv::FileStorage YAML: per eye camera matrix, distortion,
//           image size and eye_from_rig; per adjacent pair R, T, E, F;
//   kalibr  a Kalibr camchain YAML (pinhole-radtan, metres);
//   mrcal   a folder of .cameramodel files, one per eye.
// Eyes without intrinsics or a pose are skipped and listed; the export
// fails when none is left, or when the lens model does not fit the format.
#ifndef OMMA_EXPORT_CALIBRATION_EXPORT_H_
#define OMMA_EXPORT_CALIBRATION_EXPORT_H_

#include <string>
#include <vector>

#include "export/export_plan.h"
#include "export/kalibr_export.h"
#include "model/calibration.h"

namespace omma {

enum class ExportFormat { kOpenCv, kKalibr, kMrcal };

// "opencv", "kalibr", "mrcal"; anything else throws std::invalid_argument
// listing the formats.
ExportFormat ExportFormatFromName(const std::string& name);
std::string ExportFormatName(ExportFormat format);

struct ExportOptions {
  // kalibr: the largest projection change (px) over an eye's disc that the
  // radtan refit (kalibr_export.h) may cost; beyond it the export fails
  // naming the eye. The paper's 0.25 px corner noise at the worst rim
  // point; paper-default's estimates (|k3| up to about 3000) need at most
  // 0.12 px.
  double kalibr_max_refit_px = 0.25;
  // mrcal: replace an existing folder that omma wrote (its marker file,
  // model/file_io.h); without it an existing folder is an error.
  bool force = false;
  // The files the export is made from (the calibration): the output never
  // replaces one, nor a folder that holds one (model/file_io.h).
  std::vector<std::string> inputs;
  void Check() const;  // throws std::invalid_argument
};

struct ExportResult {
  ExportFormat format = ExportFormat::kOpenCv;
  ExportPlan plan;
  std::string out;                     // the file or folder written
  std::vector<std::string> files;      // every file written, full paths
  std::vector<RadtanFit> radtan_fits;  // kalibr only, one per eye
};

// Writes `calibration` as `format` to `out` atomically (a file for opencv
// and kalibr, a folder for mrcal, replaced only when complete).
ExportResult ExportCalibration(const Calibration& calibration,
                               ExportFormat format, const std::string& out,
                               const ExportOptions& options = ExportOptions());

// What was written and what was left out, for a terminal.
std::string FormatExportResult(const ExportResult& result);

}  // namespace omma

#endif  // OMMA_EXPORT_CALIBRATION_EXPORT_H_
