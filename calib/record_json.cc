#include "calib/record_json.h"

namespace omma {
namespace {

std::string SourceName(const Calibration& calibration) {
  return calibration.record.source.empty() ? "(calibration)"
                                           : calibration.record.source;
}

JsonNode RecordNode(const Calibration& calibration, const std::string& strategy,
                    const nlohmann::json& value, const std::string& key) {
  const SolveRecord& record = calibration.record;
  if (!record.HasOptions()) {
    throw FormatError(SourceName(calibration) +
                      ": solver: expected the solve record of a strategy "
                      "(omma.calibration v2; a file written before records, "
                      "or a calibration no strategy made, has none: "
                      "calibrate again to re-solve it)");
  }
  if (record.strategy != strategy) {
    throw FormatError(SourceName(calibration) +
                      ": solver.strategy: expected \"" + strategy +
                      "\", got \"" + record.strategy + "\"");
  }
  return JsonNode::RootAt(value, SourceName(calibration), "solver." + key);
}

}  // namespace

LensModelId LensModelFromJson(const JsonNode& node) {
  const std::string name = node.String();
  const std::optional<LensModelId> model = LensModelId::FromName(name);
  if (!model) {
    node.Fail("expected one of " + LensModelId::NameList() + ", got \"" +
              OneLine(name) + "\"");
  }
  return *model;
}

std::vector<std::string> StringsFromJson(const JsonNode& node) {
  std::vector<std::string> out;
  for (size_t i = 0; i < node.Size(); ++i) out.push_back(node[i].String());
  return out;
}

JsonNode RecordOptionsNode(const Calibration& calibration,
                           const std::string& strategy) {
  return RecordNode(calibration, strategy, calibration.record.options,
                    "options");
}

JsonNode RecordSummaryNode(const Calibration& calibration,
                           const std::string& strategy) {
  return RecordNode(calibration, strategy, calibration.record.summary,
                    "summary");
}

}  // namespace omma
