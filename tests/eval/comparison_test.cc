#include "eval/comparison.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "eval/calibration_report.h"
#include "tests/eval/eval_test_util.h"

namespace omma {
namespace {

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Two strategies on one truth: the truth itself ("perfect") and one with
// eye 4 moved 2 mm along x and its fx 1 % long ("rough").
class ComparisonTest : public ::testing::Test {
 protected:
  ComparisonTest()
      : truth_(testing::SmallTrueUnit()),
        perfect_(testing::PerfectCalibration(truth_)),
        rough_(perfect_) {
    rough_.method = "rough";
    Eye& eye = rough_.unit.mutable_eye(4);
    eye.eye_from_rig = eye.eye_from_rig * Pose(Eigen::Matrix3d::Identity(),
                                               Eigen::Vector3d(-2.0, 0, 0));
    eye.intrinsics.mutable_parameters()[kFx] *= 1.01;
  }

  CameraUnit truth_;
  Calibration perfect_;
  Calibration rough_;
};

TEST_F(ComparisonTest, OneReportPerCalibrationAsEvalCalibGivesIt) {
  const Comparison c = CompareCalibrations(truth_, {perfect_, rough_},
                                           {"out/perfect.json", "rough.json"});
  ASSERT_EQ(c.entries.size(), 2u);
  EXPECT_EQ(c.entries[0].label, "perfect");
  EXPECT_EQ(c.entries[1].label, "rough");
  EXPECT_EQ(c.entries[0].file, "out/perfect.json");
  EXPECT_EQ(c.entries[1].report.calibration_file, "rough.json");
  // Each report is exactly what EvaluateCalibration gives alone.
  CalibrationErrors alone = EvaluateCalibration(truth_, rough_);
  alone.calibration_file = "rough.json";
  EXPECT_EQ(ReportToJson(c.entries[1].report), ReportToJson(alone));
  EXPECT_NEAR(c.entries[1].report.position_error_mm.max, 2.0, 1e-9);
  EXPECT_NEAR(c.entries[1].report.fx_relative_error.max, 0.01, 1e-12);
  EXPECT_LT(c.entries[0].report.position_error_mm.max, 1e-9);
}

TEST_F(ComparisonTest, TableHasAColumnPerLabelAndTheEvalCalibMetrics) {
  Comparison c = CompareCalibrations(truth_, {perfect_, rough_});
  c.truth_file = "truth.json";
  const std::string table = FormatComparison(c);
  EXPECT_TRUE(Contains(table, "truth  truth.json")) << table;
  EXPECT_TRUE(Contains(table, "perfect: method \"perfect\"")) << table;
  for (const char* metric :
       {"eye projection error (px)", "eye |fx / fx_true - 1|",
        "eye principal point error (px)", "eye position error (mm)",
        "pair rotation error (deg)", "loop translation closure (mm)",
        "reprojection RMS (px)", "ring 2", "no alignment"}) {
    EXPECT_TRUE(Contains(table, metric)) << metric << "\n" << table;
  }
  // The header line carries both labels, in order, after the metric column.
  const std::string header = table.substr(table.find("\n\n") + 2);
  const size_t p = header.find("perfect");
  const size_t r = header.find("rough");
  ASSERT_NE(p, std::string::npos) << table;
  ASSERT_NE(r, std::string::npos) << table;
  EXPECT_LT(p, r);
  EXPECT_LT(header.find('\n'), header.find("eyes calibrated"));
  EXPECT_TRUE(Contains(table, "2.0000")) << table;  // rough's position max
}

TEST_F(ComparisonTest, RepeatedMethodsAreToldApartByFileOrPosition) {
  Calibration again = rough_;
  const std::vector<Calibration> calibrations = {rough_, again, perfect_};
  Comparison c =
      CompareCalibrations(truth_, calibrations, {"a/x.json", "b/y.json", "z"});
  EXPECT_EQ(c.entries[0].label, "rough (x)");
  EXPECT_EQ(c.entries[1].label, "rough (y)");
  EXPECT_EQ(c.entries[2].label, "perfect");
  c = CompareCalibrations(truth_, calibrations, {"a/x.json", "b/x.json", "z"});
  EXPECT_EQ(c.entries[0].label, "rough #1");
  EXPECT_EQ(c.entries[1].label, "rough #2");
  c = CompareCalibrations(truth_, calibrations);
  EXPECT_EQ(c.entries[1].label, "rough #2");
  c = CompareCalibrations(truth_, calibrations, {}, {"one", "two", "three"});
  EXPECT_EQ(c.entries[2].label, "three");
}

TEST_F(ComparisonTest, RejectsBadInput) {
  EXPECT_THROW(CompareCalibrations(truth_, {}), std::invalid_argument);
  EXPECT_THROW(CompareCalibrations(truth_, {perfect_, rough_}, {"a.json"}),
               std::invalid_argument);
  EXPECT_THROW(CompareCalibrations(truth_, {perfect_, rough_}, {}, {"a"}),
               std::invalid_argument);
  EXPECT_THROW(CompareCalibrations(truth_, {perfect_, rough_}, {}, {"a", "a"}),
               std::invalid_argument);
  EXPECT_THROW(CompareCalibrations(truth_, {perfect_, rough_}, {}, {"a", ""}),
               std::invalid_argument);
  // A calibration of another layout is named in the error.
  Calibration other = rough_;
  other.eyes.pop_back();
  try {
    CompareCalibrations(truth_, {perfect_, other}, {"p.json", "other.json"});
    ADD_FAILURE() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "other.json")) << e.what();
  }
}

TEST_F(ComparisonTest, JsonHasAReportPerCalibrationAndParsesBack) {
  Comparison c =
      CompareCalibrations(truth_, {perfect_, rough_}, {"p.json", "r.json"});
  c.truth_file = "truth.json";
  const nlohmann::json json = ComparisonToJson(c);
  EXPECT_EQ(json.at("format"), "omma.comparison");
  EXPECT_EQ(json.at("version"), 1);
  EXPECT_EQ(json.at("truth"), "truth.json");
  ASSERT_EQ(json.at("reports").size(), 2u);
  const nlohmann::json& rough = json.at("reports").at(1);
  EXPECT_EQ(rough.at("label"), "rough");
  EXPECT_EQ(rough.at("file"), "r.json");
  EXPECT_EQ(rough.at("report").at("format"), "omma.calibration_report");
  EXPECT_EQ(rough.at("report"), ReportToJson(c.entries[1].report));
  EXPECT_NEAR(rough.at("report")
                  .at("eyes")
                  .at("position_error_mm")
                  .at("max")
                  .get<double>(),
              2.0, 1e-9);

  const nlohmann::json parsed = nlohmann::json::parse(json.dump());
  const Comparison back =
      ComparisonFromJson(JsonNode::Root(parsed, "compare.json"));
  EXPECT_EQ(ComparisonToJson(back), json);
  EXPECT_EQ(FormatComparison(back), FormatComparison(c));

  nlohmann::json twice = json;
  twice["reports"][1]["label"] = "perfect";
  try {
    ComparisonFromJson(JsonNode::Root(twice, "compare.json"));
    ADD_FAILURE() << "expected a FormatError";
  } catch (const FormatError& e) {
    EXPECT_TRUE(Contains(e.what(), "compare.json")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "label")) << e.what();
  }
  nlohmann::json none = json;
  none["reports"] = nlohmann::json::array();
  EXPECT_THROW(ComparisonFromJson(JsonNode::Root(none, "compare.json")),
               FormatError);
}

TEST_F(ComparisonTest, WriteAndReadAFile) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) /
      ("omma_eval_comparison_tests_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "compare.json").string();
  const Comparison c = CompareCalibrations(truth_, {perfect_, rough_});
  WriteComparison(path, c);
  EXPECT_EQ(ComparisonToJson(ReadComparison(path)), ComparisonToJson(c));
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
}

}  // namespace
}  // namespace omma
