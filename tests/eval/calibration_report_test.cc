#include "eval/calibration_report.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>
#include <vector>

#include "eval/calibration_errors.h"
#include "tests/eval/eval_test_util.h"

namespace omma {
namespace {

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A report with something of everything: one eye off by 0.5 px in cx, one
// eye and one pair uncalibrated, one pair rotated, corners and RMS per eye.
CalibrationErrors MixedReport() {
  const CameraUnit truth = testing::SmallTrueUnit();
  Calibration c = testing::PerfectCalibration(truth);
  c.unit.mutable_eye(2).intrinsics.mutable_parameters()[kCx] += 0.5;
  c.eyes[8].calibrated = false;
  c.pairs[5].calibrated = false;
  c.pairs[6].second_from_first =
      c.pairs[6].second_from_first *
      Pose::FromRotationVector(Eigen::Vector3d(0, 0, 1e-4),
                               Eigen::Vector3d(0.01, 0, 0));
  for (EyeCalibration& e : c.eyes) {
    e.rms_px = 0.2 + 0.01 * e.id;
    e.corners_used = 100 + 10 * e.id;
  }
  CalibrationErrors r = EvaluateCalibration(truth, c);
  r.truth_file = "truth.json";
  r.calibration_file = "calib.json";
  return r;
}

TEST(CalibrationReportTest, JsonHasTheRequiredKeys) {
  const nlohmann::json json = ReportToJson(MixedReport());
  EXPECT_EQ(json.at("format"), "omma.calibration_report");
  EXPECT_EQ(json.at("version"), 1);
  for (const char* pointer : {
           "/method",
           "/dataset",
           "/eyes_total",
           "/eyes_calibrated",
           "/pairs_total",
           "/pairs_calibrated",
           "/loops_total",
           "/loops_closed",
           "/reprojection_rms_px",
           "/reprojection_rms_px_per_ring",
           "/eyes/projection_error_px/median",
           "/eyes/projection_error_px/p95",
           "/eyes/projection_error_px/max",
           "/eyes/fx_relative_error/median",
           "/eyes/fy_relative_error/max",
           "/eyes/principal_point_error_px/p95",
           "/eyes/position_error_mm/median",
           "/eyes/position_error_mm/p95",
           "/eyes/position_error_mm/max",
           "/eye_rows/0/position_error_mm",
           "/eye_rows/0/position_delta_mm",
           "/pairs/rotation_error_deg/median",
           "/pairs/rotation_error_deg/p95",
           "/pairs/rotation_error_deg/max",
           "/pairs/translation_error_mm/median",
           "/pairs/translation_error_mm/p95",
           "/pairs/translation_error_mm/max",
           "/pairs/disparity_error_2m_px/count",
           "/pairs/disparity_error_2m_px/median",
           "/pairs/disparity_error_5m_px/p95",
           "/pairs/disparity_error_10m_px/max",
           "/pair_rows/0/disparity_error_2m_px",
           "/pair_rows/0/disparity_error_5m_px",
           "/pair_rows/0/disparity_error_10m_px",
           "/pair_rows/0/disparity_points",
           "/loops/rotation_closure_deg/median",
           "/loops/rotation_closure_deg/max",
           "/loops/translation_closure_mm/median",
           "/loops/translation_closure_mm/max",
           "/eye_rows/0/projection_error_px",
           "/pair_rows/0/rotation_error_deg",
           "/loop_rows/0/rotation_closure_deg",
       }) {
    EXPECT_TRUE(json.contains(nlohmann::json::json_pointer(pointer)))
        << pointer;
  }
  EXPECT_EQ(json.at("eyes_total"), 19);
  EXPECT_EQ(json.at("eyes_calibrated"), 18);
  EXPECT_EQ(json.at("pairs_calibrated"), 41);
  EXPECT_EQ(json.at("reprojection_rms_px_per_ring").size(), 3u);
  EXPECT_EQ(json.at("eye_rows").size(), 19u);
  EXPECT_EQ(json.at("pair_rows").size(), 42u);
  EXPECT_NEAR(json.at("eyes").at("projection_error_px").at("max").get<double>(),
              0.5, 1e-9);
  // An uncalibrated eye's errors do not exist.
  EXPECT_TRUE(json.at("eye_rows").at(8).at("projection_error_px").is_null());
  EXPECT_TRUE(json.at("pair_rows").at(5).at("rotation_error_deg").is_null());
}

TEST(CalibrationReportTest, StatisticsOfNothingAreNull) {
  const CameraUnit truth = testing::SmallTrueUnit();
  Calibration c = testing::PerfectCalibration(truth);
  c.pairs.clear();
  const nlohmann::json json = ReportToJson(EvaluateCalibration(truth, c));
  EXPECT_EQ(json.at("pairs_calibrated"), 0);
  EXPECT_EQ(json.at("loops_closed"), 0);
  EXPECT_EQ(json.at("pairs").at("rotation_error_deg").at("count"), 0);
  EXPECT_TRUE(json.at("pairs").at("rotation_error_deg").at("median").is_null());
  EXPECT_TRUE(json.at("loops").at("rotation_closure_deg").at("max").is_null());
}

TEST(CalibrationReportTest, JsonParsesBackToTheSameReport) {
  const CalibrationErrors report = MixedReport();
  const nlohmann::json json = ReportToJson(report);
  const nlohmann::json parsed = nlohmann::json::parse(json.dump(2));
  const CalibrationErrors back =
      CalibrationErrorsFromJson(JsonNode::Root(parsed, "report.json"));
  EXPECT_EQ(ReportToJson(back), json);
  EXPECT_EQ(back.eyes_calibrated, report.eyes_calibrated);
  EXPECT_EQ(back.pairs_calibrated, report.pairs_calibrated);
  EXPECT_EQ(back.projection_error_px.p95, report.projection_error_px.p95);
  EXPECT_EQ(back.reprojection_rms_px, report.reprojection_rms_px);
  EXPECT_EQ(FormatReportTable(back), FormatReportTable(report));
}

TEST(CalibrationReportTest, WriteAndReadAFile) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) /
      ("omma_eval_tests_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "report.json").string();
  const CalibrationErrors report = MixedReport();
  WriteReport(path, report);
  EXPECT_EQ(ReportToJson(ReadReport(path)), ReportToJson(report));
  // Another format at that path (omma's writer would refuse to replace the
  // report by it).
  std::filesystem::remove(path);
  WriteJsonFile(path, {{"format", "omma.calibration"}, {"version", 1}});
  try {
    ReadReport(path);
    ADD_FAILURE() << "expected a FormatError";
  } catch (const FormatError& e) {
    EXPECT_TRUE(Contains(e.what(), path)) << e.what();
    EXPECT_TRUE(Contains(e.what(), "format")) << e.what();
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
}

TEST(CalibrationReportTest, PositionErrorsRoundTripAndMayBeAbsent) {
  const CameraUnit truth = testing::SmallTrueUnit();
  Calibration c = testing::PerfectCalibration(truth);
  Pose& moved = c.unit.mutable_eye(2).eye_from_rig;
  moved = moved * Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, -1));
  c.rig_frame.eyes_without_pose = {3};
  const nlohmann::json json = ReportToJson(EvaluateCalibration(truth, c));
  const nlohmann::json& rows = json.at("eye_rows");
  EXPECT_NEAR(rows.at(1).at("position_error_mm").get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(rows.at(1).at("position_delta_mm").at(2).get<double>(), 1.0,
              1e-9);
  EXPECT_TRUE(rows.at(2).at("position_error_mm").is_null());
  EXPECT_TRUE(rows.at(2).at("position_delta_mm").is_null());
  EXPECT_EQ(json.at("eyes").at("position_error_mm").at("count"), 18);
  EXPECT_NEAR(json.at("eyes").at("position_error_mm").at("max").get<double>(),
              1.0, 1e-9);
  const CalibrationErrors back =
      CalibrationErrorsFromJson(JsonNode::Root(json, "report.json"));
  EXPECT_EQ(ReportToJson(back), json);
  EXPECT_NEAR(back.eyes[1].position_delta_mm[2], 1.0, 1e-9);

  // Reports written before the position error read back without it.
  nlohmann::json old = json;
  for (nlohmann::json& row : old.at("eye_rows")) {
    row.erase("position_error_mm");
    row.erase("position_delta_mm");
  }
  const CalibrationErrors legacy =
      CalibrationErrorsFromJson(JsonNode::Root(old, "old.json"));
  EXPECT_EQ(legacy.position_error_mm.count, 0);
  EXPECT_EQ(legacy.eyes_calibrated, 19);
  EXPECT_TRUE(std::isnan(legacy.eyes[1].position_error_mm));
}

TEST(CalibrationReportTest, DisparityErrorsRoundTripAndMayBeAbsent) {
  const CalibrationErrors report = MixedReport();
  const nlohmann::json json = ReportToJson(report);
  // Eye 3's cx is off by 0.5 px: its pairs see it in the disparity.
  EXPECT_GT(
      json.at("pairs").at("disparity_error_5m_px").at("max").get<double>(),
      0.4);
  // Pairs of the uncalibrated eye 9 have no disparity error.
  EXPECT_LT(json.at("pairs").at("disparity_error_5m_px").at("count").get<int>(),
            41);
  const CalibrationErrors back =
      CalibrationErrorsFromJson(JsonNode::Root(json, "report.json"));
  EXPECT_EQ(ReportToJson(back), json);
  for (size_t i = 0; i < report.pairs.size(); ++i) {
    EXPECT_EQ(back.pairs[i].disparity_points, report.pairs[i].disparity_points);
  }

  // Reports written before the disparity error read back without it.
  nlohmann::json old = json;
  for (nlohmann::json& row : old.at("pair_rows")) {
    for (const char* key : {"disparity_error_2m_px", "disparity_error_5m_px",
                            "disparity_error_10m_px", "disparity_points"}) {
      row.erase(key);
    }
  }
  const CalibrationErrors legacy =
      CalibrationErrorsFromJson(JsonNode::Root(old, "old.json"));
  EXPECT_EQ(legacy.pair_disparity_error_2m_px.count, 0);
  EXPECT_EQ(legacy.pair_rotation_error_deg.count,
            report.pair_rotation_error_deg.count);

  // Predicted disparity errors round-trip too, and must be positive.
  nlohmann::json predicted = json;
  predicted.at("pair_rows").at(0).at("disparity_predicted_5m_px") = 0.05;
  const CalibrationErrors with_prediction =
      CalibrationErrorsFromJson(JsonNode::Root(predicted, "p.json"));
  EXPECT_EQ(with_prediction.pairs[0].disparity_predicted_px[1], 0.05);
  EXPECT_EQ(with_prediction.pair_disparity_predicted_5m_px.count, 1);
  predicted.at("pair_rows").at(0).at("disparity_predicted_5m_px") = 0.0;
  EXPECT_THROW(CalibrationErrorsFromJson(JsonNode::Root(predicted, "p.json")),
               FormatError);

  nlohmann::json negative = json;
  negative.at("pair_rows").at(0).at("disparity_error_5m_px") = -1.0;
  try {
    CalibrationErrorsFromJson(JsonNode::Root(negative, "bad.json"));
    ADD_FAILURE() << "expected a FormatError";
  } catch (const FormatError& e) {
    EXPECT_TRUE(Contains(e.what(), "pair_rows[0].disparity_error_5m_px"))
        << e.what();
  }
}

TEST(CalibrationReportTest, TableShowsCountsStatisticsAndRings) {
  const std::string table = FormatReportTable(MixedReport());
  EXPECT_TRUE(Contains(table, "eyes calibrated    18 of 19")) << table;
  EXPECT_TRUE(Contains(table, "pairs calibrated   41 of 42")) << table;
  EXPECT_TRUE(Contains(table, "eye projection error (px)")) << table;
  EXPECT_TRUE(Contains(table, "0.5000")) << table;
  EXPECT_TRUE(Contains(table, "ring 2")) << table;
  EXPECT_TRUE(Contains(table, "truth        truth.json")) << table;
  EXPECT_TRUE(Contains(table, "eye position error (mm)")) << table;
  EXPECT_TRUE(Contains(table, "no alignment")) << table;
  EXPECT_TRUE(Contains(table, "pair disparity at 2 m (px)")) << table;
  EXPECT_TRUE(Contains(table, "pair disparity at 10 m (px)")) << table;
}

TEST(CalibrationReportTest, ComparisonTableHasOneColumnPerReport) {
  const CalibrationErrors a = MixedReport();
  const CameraUnit truth = testing::SmallTrueUnit();
  const CalibrationErrors b =
      EvaluateCalibration(truth, testing::PerfectCalibration(truth));
  const std::string table = FormatComparisonTable({a, b}, {"mixed", "exact"});
  EXPECT_TRUE(Contains(table, "mixed")) << table;
  EXPECT_TRUE(Contains(table, "exact")) << table;
  EXPECT_TRUE(Contains(table, "18/19")) << table;
  EXPECT_TRUE(Contains(table, "19/19")) << table;
  EXPECT_TRUE(Contains(table, "ring 2")) << table;
  // Without labels the methods head the columns.
  EXPECT_TRUE(Contains(FormatComparisonTable({b}), "perfect"));
  EXPECT_THROW(FormatComparisonTable({a, b}, {"one"}), std::invalid_argument);
}

}  // namespace
}  // namespace omma
