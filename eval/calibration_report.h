// Calibration reports: the JSON file "omma.calibration_report" v1
// (docs/formats.md) and fixed-width text tables, one report alone or
// several side by side (strategy comparisons).
#ifndef OMMA_EVAL_CALIBRATION_REPORT_H_
#define OMMA_EVAL_CALIBRATION_REPORT_H_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/calibration_errors.h"
#include "model/file_io.h"

namespace omma {

// Summaries, counts, per-ring RMS and the per-eye, per-pair and per-loop
// rows. Values that do not exist (statistics of nothing, errors of an
// uncalibrated eye, the RMS of a ring without corners) are null.
nlohmann::json ReportToJson(const CalibrationErrors& errors);
// Reads the header and the rows, validated, and recomputes every summary
// from the rows with SummarizeRows.
CalibrationErrors CalibrationErrorsFromJson(const JsonNode& node);
CalibrationErrors ReadReport(const std::string& path);
// Atomic (temporary name, then rename).
void WriteReport(const std::string& path, const CalibrationErrors& errors);

// One report for a terminal: counts, one line per statistic (count,
// median, p95, max) and the reprojection RMS overall and per ring.
std::string FormatReportTable(const CalibrationErrors& errors);

// Several reports side by side, one column each, one line per statistic.
// Column headers are `labels` (one per report) or, when `labels` is empty,
// each report's method. Rings run up to the outermost ring of any report.
// Throws std::invalid_argument when labels and reports differ in number.
std::string FormatComparisonTable(const std::vector<CalibrationErrors>& reports,
                                  const std::vector<std::string>& labels = {});

}  // namespace omma

#endif  // OMMA_EVAL_CALIBRATION_REPORT_H_
