#include "model/calibration.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "model/file_io.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

// opencv5 eyes: 9 intrinsics + 6 pose parameters.
constexpr int kEyeParameterCount = 15;
constexpr int kParameters = kEyeParameterCount * kEyeParameterCount;

// A one-ring unit's perfect calibration with made-up covariances: eye e's
// entry (i, j) is e + i + 0.01 j, the cross block (a, b) entry (i, j) is
// -(100 a + b) - i - 0.01 j, so every number tells where it came from.
Calibration CalibrationWithCovariances() {
  ShellConfig shell;
  shell.rings = 1;
  Calibration c = CalibrationFromUnit(
      CameraUnit::Nominal(shell, SensorConfig{}, 1550.0), "global");
  for (EyeCalibration& eye : c.eyes) {
    EyeUncertainty u;
    u.intrinsics.assign(OpenCv5Lens::kParameterCount, 0.0);
    u.covariance.resize(kParameters);
    for (int i = 0; i < kEyeParameterCount; ++i) {
      for (int j = 0; j < kEyeParameterCount; ++j) {
        u.covariance[i * kEyeParameterCount + j] = eye.id + i + 0.01 * j;
      }
    }
    eye.uncertainty = u;
  }
  for (const auto& [a, b] : c.unit.Layout().UnitPairs()) {
    EyeCrossCovariance x{a, b, std::vector<double>(kParameters)};
    for (int i = 0; i < kEyeParameterCount; ++i) {
      for (int j = 0; j < kEyeParameterCount; ++j) {
        x.covariance[i * kEyeParameterCount + j] =
            -(100.0 * a + b) - i - 0.01 * j;
      }
    }
    c.cross_covariances.push_back(x);
  }
  return c;
}

TEST(CalibrationTest, ParameterCovarianceFindsOwnAndCrossBlocksEitherWay) {
  const Calibration c = CalibrationWithCovariances();
  EXPECT_DOUBLE_EQ(*c.ParameterCovariance(3, 4, 3, 5), 3 + 4 + 0.05);
  // Eyes 1 and 2 are adjacent: rows for eye 1.
  EXPECT_DOUBLE_EQ(*c.ParameterCovariance(1, 4, 2, 5), -102 - 4 - 0.05);
  // Cov(b_j, a_i) = Cov(a_i, b_j).
  EXPECT_DOUBLE_EQ(*c.ParameterCovariance(2, 5, 1, 4), -102 - 4 - 0.05);
  // Eyes 1 and 4 are opposite in ring 1: no unit holds both.
  EXPECT_FALSE(c.ParameterCovariance(1, 0, 4, 0).has_value());
  Calibration without = c;
  without.eyes[0].uncertainty.reset();
  EXPECT_FALSE(without.ParameterCovariance(1, 0, 1, 0).has_value());
}

TEST(CalibrationTest, CovariancesRoundTripThroughTheFile) {
  const Calibration c = CalibrationWithCovariances();
  ScopedTestDir dir;
  const std::string path = dir.File("calibration.json");
  WriteCalibration(path, c);
  const Calibration read = ReadCalibration(path);
  ASSERT_EQ(read.cross_covariances.size(), c.cross_covariances.size());
  for (size_t k = 0; k < c.cross_covariances.size(); ++k) {
    EXPECT_EQ(read.cross_covariances[k].first, c.cross_covariances[k].first);
    EXPECT_EQ(read.cross_covariances[k].second, c.cross_covariances[k].second);
    EXPECT_EQ(read.cross_covariances[k].covariance,
              c.cross_covariances[k].covariance);
  }
  for (const EyeCalibration& eye : c.eyes) {
    ASSERT_TRUE(read.eye(eye.id).uncertainty.has_value());
    EXPECT_EQ(read.eye(eye.id).uncertainty->covariance,
              eye.uncertainty->covariance);
  }
}

// Files written before lens models hold opencv5 covariances under
// "covariance_15x15"; they read as before.
TEST(CalibrationTest, OldFifteenByFifteenCovariancesStillRead) {
  const Calibration c = CalibrationWithCovariances();
  nlohmann::json json = CalibrationToJson(c);
  for (nlohmann::json& eye : json["eyes"]) {
    nlohmann::json& sigma = eye["sigma"];
    sigma["covariance_15x15"] = sigma["covariance"];
    sigma.erase("covariance");
    sigma.erase("covariance_shape");
  }
  for (nlohmann::json& x : json["cross_covariances"]) {
    x["covariance_15x15"] = x["covariance"];
    x.erase("covariance");
    x.erase("covariance_shape");
  }
  const Calibration read =
      CalibrationFromJson(JsonNode::Root(json, "old.json"));
  EXPECT_DOUBLE_EQ(*read.ParameterCovariance(3, 4, 3, 5), 3 + 4 + 0.05);
  EXPECT_DOUBLE_EQ(*read.ParameterCovariance(1, 4, 2, 5), -102 - 4 - 0.05);
}

// A richer lens model has a larger covariance: opencv12 eyes, 16 + 6.
TEST(CalibrationTest, CovarianceDimensionFollowsTheLensModel) {
  Calibration c = CalibrationWithCovariances();
  const LensModelId model = LensModelId::Of<OpenCv12Lens>();
  const int dimension = EyeParameterLayout(model).dimension();
  ASSERT_EQ(dimension, 22);
  for (const Eye& eye : c.unit.eyes()) {
    c.unit.mutable_eye(eye.id).intrinsics =
        eye.intrinsics.WithoutDistortion(model);
  }
  for (EyeCalibration& eye : c.eyes) {
    eye.uncertainty->intrinsics.assign(model.parameter_count(), 0.5);
    eye.uncertainty->covariance.assign(dimension * dimension, 0.0);
    for (int i = 0; i < dimension; ++i) {
      eye.uncertainty->covariance[i * dimension + i] = eye.id + i;
    }
  }
  for (EyeCrossCovariance& x : c.cross_covariances) {
    x.covariance.assign(dimension * dimension, 0.0);
    x.covariance[3 * dimension + 20] = -x.first - 0.01 * x.second;
  }
  const nlohmann::json json = CalibrationToJson(c);
  EXPECT_EQ(json["eyes"][0]["sigma"]["covariance_shape"],
            nlohmann::json::array({22, 22}));
  const Calibration read =
      CalibrationFromJson(JsonNode::Root(json, "opencv12.json"));
  EXPECT_EQ(*read.ParameterCovariance(2, 21, 2, 21), 2 + 21);
  EXPECT_EQ(*read.ParameterCovariance(1, 3, 2, 20), -1 - 0.02);
  EXPECT_EQ(*read.ParameterCovariance(2, 20, 1, 3), -1 - 0.02);
  // The position sigma is the last three of the layout.
  EXPECT_EQ(read.eye(2).uncertainty->Layout().position(), 19);

  // A covariance of the wrong shape for the eyes' model names the key.
  nlohmann::json wrong = json;
  wrong["eyes"][1]["sigma"]["covariance_shape"] = {15, 15};
  try {
    CalibrationFromJson(JsonNode::Root(wrong, "wrong.json"));
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("eyes[1].sigma.covariance_shape"),
              std::string::npos)
        << e.what();
  }
}

TEST(CalibrationTest, CrossCovariancesOutOfOrderNameTheKey) {
  Calibration c = CalibrationWithCovariances();
  std::swap(c.cross_covariances[0], c.cross_covariances[1]);
  ScopedTestDir dir;
  const std::string path = dir.File("calibration.json");
  WriteCalibration(path, c);
  try {
    ReadCalibration(path);
    FAIL() << "expected a FormatError";
  } catch (const FormatError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("cross_covariances[1].eyes"), std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace omma
