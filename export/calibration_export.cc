#include "export/calibration_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "export/mrcal_export.h"
#include "export/opencv_export.h"
#include "model/file_io.h"

namespace omma {
namespace {

constexpr char kFormats[] = "opencv, kalibr, mrcal";

// Throws when some eye's refit moves its projection beyond the bound.
void CheckRadtanFits(const std::vector<RadtanFit>& fits,
                     const ExportOptions& options) {
  for (const RadtanFit& fit : fits) {
    if (fit.max_error_px > options.kalibr_max_refit_px) {
      char message[320];
      std::snprintf(message, sizeof(message),
                    "kalibr: eye %d's k3 = %.6g cannot be dropped: the radtan "
                    "refit moves its projection by up to %.4f px, more than "
                    "--kalibr_max_refit_px %.4f; export it as opencv or mrcal",
                    fit.eye, fit.k3_dropped, fit.max_error_px,
                    options.kalibr_max_refit_px);
      throw std::invalid_argument(message);
    }
  }
}

std::string IdList(const std::vector<int>& ids) {
  std::string text;
  for (size_t i = 0; i < ids.size(); ++i) {
    text += (i > 0 ? " " : "") + std::to_string(ids[i]);
  }
  return text;
}

}  // namespace

ExportFormat ExportFormatFromName(const std::string& name) {
  if (name == "opencv") return ExportFormat::kOpenCv;
  if (name == "kalibr") return ExportFormat::kKalibr;
  if (name == "mrcal") return ExportFormat::kMrcal;
  throw std::invalid_argument("unknown export format \"" + name +
                              "\"; formats: " + kFormats);
}

std::string ExportFormatName(ExportFormat format) {
  switch (format) {
    case ExportFormat::kOpenCv:
      return "opencv";
    case ExportFormat::kKalibr:
      return "kalibr";
    case ExportFormat::kMrcal:
      return "mrcal";
  }
  return "";
}

void ExportOptions::Check() const {
  if (!(kalibr_max_refit_px >= 0.0) || !std::isfinite(kalibr_max_refit_px)) {
    throw std::invalid_argument(
        "kalibr_max_refit_px: expected a finite number >= 0, got " +
        std::to_string(kalibr_max_refit_px));
  }
}

ExportResult ExportCalibration(const Calibration& calibration,
                               ExportFormat format, const std::string& out,
                               const ExportOptions& options) {
  options.Check();
  ExportResult result;
  result.format = format;
  result.out = out;
  result.plan = PlanExport(calibration);
  CheckOutputAgainstInputs(out, options.inputs);
  switch (format) {
    case ExportFormat::kOpenCv:
      WriteFileAtomically(out, OpenCvYaml(calibration, result.plan));
      result.files.push_back(out);
      break;
    case ExportFormat::kKalibr: {
      KalibrCamchain chain = KalibrCamchainYaml(calibration, result.plan);
      CheckRadtanFits(chain.fits, options);
      WriteFileAtomically(out, chain.yaml);
      result.files.push_back(out);
      result.radtan_fits = std::move(chain.fits);
      break;
    }
    case ExportFormat::kMrcal: {
      AtomicDirectory folder(out, "mrcal export", options.force,
                             options.inputs);
      for (int id : result.plan.eyes) {
        const std::string name = MrcalFileName(id);
        WriteFileAtomically(folder.FilePath(name),
                            MrcalCameraModel(calibration, result.plan, id));
        result.files.push_back(out + "/" + name);
      }
      folder.Commit();
      break;
    }
  }
  return result;
}

std::string FormatExportResult(const ExportResult& r) {
  const ExportPlan& plan = r.plan;
  std::string out = "exported " + std::to_string(plan.eyes.size()) +
                    " eyes and " + std::to_string(plan.pairs.size()) +
                    " adjacent pairs as " + ExportFormatName(r.format) +
                    " (lens model " + plan.lens_model.name() + ") to " + r.out +
                    "\n";
  if (r.format == ExportFormat::kMrcal) {
    out += "  " + std::to_string(r.files.size()) + " .cameramodel files\n";
  }
  if (!r.radtan_fits.empty()) {
    const auto worst =
        std::max_element(r.radtan_fits.begin(), r.radtan_fits.end(),
                         [](const RadtanFit& a, const RadtanFit& b) {
                           return a.max_error_px < b.max_error_px;
                         });
    char line[160];
    std::snprintf(line, sizeof(line),
                  "  radtan refit without k3: largest projection change "
                  "%.2e px (eye %d)\n",
                  worst->max_error_px, worst->eye);
    out += line;
  }
  if (!plan.skipped_eyes.empty()) {
    std::vector<int> ids;
    for (const SkippedEye& e : plan.skipped_eyes) ids.push_back(e.id);
    out += "  eyes skipped (" + std::to_string(ids.size()) +
           "): " + IdList(ids) + "\n";
    for (const SkippedEye& e : plan.skipped_eyes) {
      out += "    eye " + std::to_string(e.id) + ": " + e.reason + "\n";
    }
  }
  if (!plan.skipped_pairs.empty()) {
    out += "  pairs skipped (" + std::to_string(plan.skipped_pairs.size()) +
           "):\n";
    for (const SkippedPair& p : plan.skipped_pairs) {
      out += "    pair " + std::to_string(p.first) + "-" +
             std::to_string(p.second) + ": " + p.reason + "\n";
    }
  }
  return out;
}

}  // namespace omma
