#include "measure/measurement_output.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace omma {
namespace {

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line.substr(0, line.find('\n')));
  for (std::string field; std::getline(in, field, ',');) {
    fields.push_back(field);
  }
  return fields;
}

Point3D SomePoint() {
  Point3D p;
  p.method = TriangulationMethod::kNView;
  p.reference_eye = 127;
  p.eyes = {127, 25, 26};
  p.in_rig = {1.5, -2.25, 3200.125};
  p.in_reference = {0.5, 0.25, 3199.0};
  p.distance_mm = 3199.5;
  p.covariance = Eigen::Vector3d(0.01, 0.04, 6.25).asDiagonal();
  p.residuals = {{127, {0.3, 0.4}}, {25, {0.1, 0.0}}};
  return p;
}

TEST(MeasurementOutputTest, CsvRowHasTheHeadersColumnsAndTheValues) {
  const std::vector<std::string> header = Fields(MeasuredPointsCsvHeader());
  const std::vector<std::string> row =
      Fields(MeasuredPointsCsvRow(7, SomePoint()));
  ASSERT_EQ(row.size(), header.size());
  const auto column = [&](const std::string& name) {
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return row[i];
    }
    ADD_FAILURE() << "no column " << name;
    return std::string();
  };
  EXPECT_EQ(column("point"), "7");
  EXPECT_EQ(column("method"), "nview");
  EXPECT_EQ(column("eyes"), "127 25 26");
  EXPECT_DOUBLE_EQ(std::stod(column("z_rig_mm")), 3200.125);
  EXPECT_DOUBLE_EQ(std::stod(column("distance_mm")), 3199.5);
  EXPECT_DOUBLE_EQ(std::stod(column("sigma_z_mm")), 2.5);
  EXPECT_DOUBLE_EQ(std::stod(column("max_residual_px")), 0.5);
}

TEST(MeasurementOutputTest, SpotJsonNamesItsFormatUnitAndFoundSpotsOnly) {
  AddressedUnit unit;
  unit.n2 = 127;
  unit.n3 = 26;
  unit.others = {25};
  std::vector<SubImageSpot> spots(2);
  spots[0].eye = 127;
  spots[0].status = SpotStatus::kFound;
  spots[1].eye = 26;
  spots[1].status = SpotStatus::kNoSpot;
  const nlohmann::json json =
      SpotMeasurementToJson("raw.png", "c.json", unit, spots, SomePoint());
  EXPECT_EQ(json.at("format"), "omma.measurement");
  EXPECT_EQ(json.at("version"), 1);
  EXPECT_EQ(json.at("unit").at("reduced"), true);
  ASSERT_EQ(json.at("spots").size(), 1u);
  EXPECT_EQ(json.at("spots")[0].at("eye"), 127);
  EXPECT_DOUBLE_EQ(json.at("point").at("distance_mm").get<double>(), 3199.5);
}

}  // namespace
}  // namespace omma
