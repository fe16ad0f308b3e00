#include "eval/comparison.h"

#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>

#include "eval/calibration_report.h"
#include "model/file_io.h"

namespace omma {
namespace {

constexpr char kComparisonFormat[] = "omma.comparison";
constexpr int kComparisonVersion = 1;

// Throws unless every label is non-empty and they are distinct.
void CheckLabels(const std::vector<std::string>& labels) {
  std::set<std::string> seen;
  for (const std::string& label : labels) {
    if (label.empty()) {
      throw std::invalid_argument("comparison labels must not be empty");
    }
    if (!seen.insert(label).second) {
      throw std::invalid_argument("comparison label \"" + label +
                                  "\" is used twice");
    }
  }
}

}  // namespace

std::vector<std::string> DefaultComparisonLabels(
    const std::vector<std::string>& methods,
    const std::vector<std::string>& files) {
  if (!files.empty() && files.size() != methods.size()) {
    throw std::invalid_argument(
        "DefaultComparisonLabels: " + std::to_string(files.size()) +
        " files for " + std::to_string(methods.size()) + " calibrations");
  }
  std::map<std::string, int> method_count;
  for (const std::string& m : methods) ++method_count[m];
  // Stems among the calibrations of each repeated method.
  std::map<std::string, std::map<std::string, int>> stem_count;
  for (size_t i = 0; i < methods.size() && !files.empty(); ++i) {
    ++stem_count[methods[i]][FileStem(files[i])];
  }
  std::vector<std::string> labels;
  for (size_t i = 0; i < methods.size(); ++i) {
    const std::string& method =
        methods[i].empty() ? std::string("calibration") : methods[i];
    if (method_count[methods[i]] == 1 && !methods[i].empty()) {
      labels.push_back(method);
      continue;
    }
    const std::string stem = files.empty() ? "" : FileStem(files[i]);
    if (!stem.empty() && stem_count[methods[i]][stem] == 1) {
      labels.push_back(method + " (" + stem + ")");
    } else {
      labels.push_back(method + " #" + std::to_string(i + 1));
    }
  }
  return labels;
}

Comparison CompareCalibrations(const CameraUnit& truth,
                               const std::vector<Calibration>& calibrations,
                               const std::vector<std::string>& files,
                               const std::vector<std::string>& labels,
                               const EvaluationOptions& options) {
  if (calibrations.empty()) {
    throw std::invalid_argument("a comparison needs at least one calibration");
  }
  if (!files.empty() && files.size() != calibrations.size()) {
    throw std::invalid_argument(
        "CompareCalibrations: " + std::to_string(files.size()) + " files for " +
        std::to_string(calibrations.size()) + " calibrations");
  }
  if (!labels.empty() && labels.size() != calibrations.size()) {
    throw std::invalid_argument(std::to_string(labels.size()) + " labels for " +
                                std::to_string(calibrations.size()) +
                                " calibrations");
  }
  std::vector<CalibrationErrors> reports;
  for (size_t i = 0; i < calibrations.size(); ++i) {
    try {
      reports.push_back(EvaluateCalibration(truth, calibrations[i], options));
    } catch (const std::invalid_argument& e) {
      const std::string which =
          files.empty() ? "calibration " + std::to_string(i + 1) : files[i];
      throw std::invalid_argument(which + ": " + e.what());
    }
    if (!files.empty()) reports.back().calibration_file = files[i];
  }
  std::vector<std::string> methods;
  for (const CalibrationErrors& r : reports) methods.push_back(r.method);
  const std::vector<std::string> names =
      labels.empty() ? DefaultComparisonLabels(methods, files) : labels;
  CheckLabels(names);
  Comparison comparison;
  for (size_t i = 0; i < reports.size(); ++i) {
    comparison.entries.push_back(
        {names[i], files.empty() ? "" : files[i], std::move(reports[i])});
  }
  return comparison;
}

nlohmann::json ComparisonToJson(const Comparison& comparison) {
  nlohmann::json reports = nlohmann::json::array();
  for (const ComparisonEntry& e : comparison.entries) {
    reports.push_back({{"label", e.label},
                       {"file", e.file},
                       {"report", ReportToJson(e.report)}});
  }
  return {{"format", kComparisonFormat},
          {"version", kComparisonVersion},
          {"truth", comparison.truth_file},
          {"reports", reports}};
}

Comparison ComparisonFromJson(const JsonNode& node) {
  node.CheckFormat(kComparisonFormat, kComparisonVersion);
  Comparison comparison;
  comparison.truth_file = node.String("truth");
  const JsonNode reports = node["reports"];
  if (reports.Size() == 0) reports.Fail("expected at least one report");
  std::set<std::string> labels;
  for (size_t i = 0; i < reports.Size(); ++i) {
    const JsonNode entry = reports[i];
    ComparisonEntry e;
    e.label = entry.String("label");
    if (e.label.empty()) entry["label"].Fail("expected a non-empty label");
    if (!labels.insert(e.label).second) {
      entry["label"].Fail("expected a label not used before, got \"" + e.label +
                          "\"");
    }
    e.file = entry.String("file");
    e.report = CalibrationErrorsFromJson(entry["report"]);
    comparison.entries.push_back(std::move(e));
  }
  return comparison;
}

Comparison ReadComparison(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  return ComparisonFromJson(JsonNode::Root(json, path));
}

void WriteComparison(const std::string& path, const Comparison& comparison) {
  WriteJsonFile(path, ComparisonToJson(comparison));
}

std::string FormatComparison(const Comparison& comparison) {
  std::string out = "comparison of " +
                    std::to_string(comparison.entries.size()) +
                    " calibrations against the truth\n";
  if (!comparison.truth_file.empty()) {
    out += "  truth  " + comparison.truth_file + "\n";
  }
  std::vector<CalibrationErrors> reports;
  std::vector<std::string> labels;
  for (const ComparisonEntry& e : comparison.entries) {
    out += "  " + e.label + ": method \"" + e.report.method + "\", dataset \"" +
           e.report.dataset + "\"";
    if (!e.file.empty()) out += ", " + e.file;
    out += "\n";
    reports.push_back(e.report);
    labels.push_back(e.label);
  }
  out += "\n";
  out += FormatComparisonTable(reports, labels);
  return out;
}

}  // namespace omma
