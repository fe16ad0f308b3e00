#include "model/calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "model/file_io.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

// opencv5 eyes: 9 intrinsics + 6 pose parameters.
constexpr int kEyeParameterCount = 15;
constexpr int kParameters = kEyeParameterCount * kEyeParameterCount;

// The sigmas of `u`: the square roots of its covariance's diagonal.
void SetSigmasFromCovariance(int intrinsics, EyeUncertainty* u) {
  const int n = intrinsics + 6;
  const auto sigma = [&](int k) { return std::sqrt(u->covariance[k * n + k]); };
  u->intrinsics.resize(intrinsics);
  for (int k = 0; k < intrinsics; ++k) u->intrinsics[k] = sigma(k);
  for (int k = 0; k < 3; ++k) {
    u->rotation_rad[k] = sigma(intrinsics + k);
    u->position_mm[k] = sigma(intrinsics + 3 + k);
  }
}

// A one-ring unit's perfect calibration with made-up covariances that are
// covariances (symmetric, diagonally dominant): eye e's entry (i, j) is
// e + 0.01 (i + j) off the diagonal and 1000 + e + i on it, the cross block
// (a, b) entry (i, j) is -(a + 0.01 b) - 0.1 i - 0.001 j, so every number
// tells where it came from.
Calibration CalibrationWithCovariances() {
  ShellConfig shell;
  shell.rings = 1;
  Calibration c = CalibrationFromUnit(
      CameraUnit::Nominal(shell, SensorConfig{}, 1550.0), "global");
  for (EyeCalibration& eye : c.eyes) {
    EyeUncertainty u;
    u.covariance.resize(kParameters);
    for (int i = 0; i < kEyeParameterCount; ++i) {
      for (int j = 0; j < kEyeParameterCount; ++j) {
        u.covariance[i * kEyeParameterCount + j] =
            i == j ? 1000.0 + eye.id + i : eye.id + 0.01 * (i + j);
      }
    }
    SetSigmasFromCovariance(OpenCv5Lens::kParameterCount, &u);
    eye.uncertainty = u;
  }
  for (const auto& [a, b] : c.unit.Layout().UnitPairs()) {
    EyeCrossCovariance x{a, b, std::vector<double>(kParameters)};
    for (int i = 0; i < kEyeParameterCount; ++i) {
      for (int j = 0; j < kEyeParameterCount; ++j) {
        x.covariance[i * kEyeParameterCount + j] =
            -(a + 0.01 * b) - 0.1 * i - 0.001 * j;
      }
    }
    c.cross_covariances.push_back(x);
  }
  return c;
}

TEST(CalibrationTest, ParameterCovarianceFindsOwnAndCrossBlocksEitherWay) {
  const Calibration c = CalibrationWithCovariances();
  EXPECT_DOUBLE_EQ(*c.ParameterCovariance(3, 4, 3, 5), 3 + 0.09);
  // Eyes 1 and 2 are adjacent: rows for eye 1.
  EXPECT_DOUBLE_EQ(*c.ParameterCovariance(1, 4, 2, 5), -1.02 - 0.4 - 0.005);
  // Cov(b_j, a_i) = Cov(a_i, b_j).
  EXPECT_DOUBLE_EQ(*c.ParameterCovariance(2, 5, 1, 4), -1.02 - 0.4 - 0.005);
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
  EXPECT_DOUBLE_EQ(*read.ParameterCovariance(3, 4, 3, 5), 3 + 0.09);
  EXPECT_DOUBLE_EQ(*read.ParameterCovariance(1, 4, 2, 5), -1.02 - 0.4 - 0.005);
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
    eye.uncertainty->covariance.assign(dimension * dimension, 0.0);
    for (int i = 0; i < dimension; ++i) {
      eye.uncertainty->covariance[i * dimension + i] = eye.id + i;
    }
    SetSigmasFromCovariance(model.parameter_count(), &*eye.uncertainty);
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

// The message of the FormatError that reading `json` throws, or "".
std::string ReadError(const nlohmann::json& json) {
  try {
    CalibrationFromJson(JsonNode::Root(json, "c.json"));
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A covariance that is no covariance would give NaN sigmas in every later
// command (omma measure printed "1 sigma (-nan, -nan, -nan)"): it is an
// error naming the file and the key.
TEST(CalibrationTest, ACovarianceThatIsNoCovarianceIsRefused) {
  const nlohmann::json good = CalibrationToJson(CalibrationWithCovariances());
  ASSERT_EQ(ReadError(good), "");
  const int n = kEyeParameterCount;
  const std::string key = "c.json: eyes[2].sigma.covariance: expected ";

  nlohmann::json asymmetric = good;
  asymmetric["eyes"][2]["sigma"]["covariance"][1] = 50.0;
  EXPECT_TRUE(Contains(ReadError(asymmetric), key + "a symmetric covariance"))
      << ReadError(asymmetric);

  // Symmetric, but a correlation of 2 between parameters 0 and 1.
  nlohmann::json indefinite = good;
  nlohmann::json& c = indefinite["eyes"][2]["sigma"]["covariance"];
  const double big =
      2.0 * std::sqrt(c[0].get<double>() * c[n + 1].get<double>());
  c[1] = big;
  c[n] = big;
  EXPECT_TRUE(Contains(ReadError(indefinite),
                       key + "a positive semi-definite covariance"))
      << ReadError(indefinite);

  nlohmann::json negative = good;
  negative["eyes"][2]["sigma"]["covariance"][n + 1] = -1.0;
  EXPECT_TRUE(
      Contains(ReadError(negative), key + "a covariance with variances"))
      << ReadError(negative);

  nlohmann::json sigma = good;
  sigma["eyes"][2]["sigma"]["intrinsics"][0] = 1.0;
  EXPECT_TRUE(Contains(ReadError(sigma), key + "a diagonal equal to the "
                                               "squared sigmas"))
      << ReadError(sigma);

  nlohmann::json negative_sigma = good;
  negative_sigma["eyes"][2]["sigma"]["position_mm"][1] = -0.1;
  EXPECT_TRUE(Contains(ReadError(negative_sigma),
                       "c.json: eyes[2].sigma.position_mm[1]: expected a "
                       "number >= 0"))
      << ReadError(negative_sigma);

  // Each eye's own block is fine; together with them the cross block
  // claims more correlation than can be.
  nlohmann::json joint = good;
  for (nlohmann::json& v : joint["cross_covariances"][0]["covariance"]) {
    v = v.get<double>() * 100.0;
  }
  EXPECT_TRUE(Contains(ReadError(joint),
                       "c.json: cross_covariances[0].covariance: expected, "
                       "with the two eyes' own covariances, a positive "
                       "semi-definite covariance"))
      << ReadError(joint);
}

// eval calib accepted a calibration with no calibrated eye and 42
// calibrated pairs; a pair is calibrated only with both its eyes.
TEST(CalibrationTest, PairsNeedTheirEyesAndACalibrationNeedsAnEye) {
  const nlohmann::json good = CalibrationToJson(CalibrationWithCovariances());
  nlohmann::json lonely_pair = good;
  lonely_pair["eyes"][0]["calibrated"] = false;
  lonely_pair["eyes"][0].erase("sigma");
  lonely_pair.erase("cross_covariances");
  const std::string pair_error = ReadError(lonely_pair);
  EXPECT_TRUE(Contains(pair_error,
                       ".calibrated: expected false: eye 1 of the "
                       "pair is not calibrated"))
      << pair_error;

  nlohmann::json none = lonely_pair;
  for (nlohmann::json& eye : none["eyes"]) {
    eye["calibrated"] = false;
    eye.erase("sigma");
  }
  for (nlohmann::json& pair : none["pairs"]) {
    pair["calibrated"] = false;
    pair.erase("second_from_first");
  }
  EXPECT_TRUE(Contains(ReadError(none),
                       "c.json: eyes: expected at least one calibrated eye"))
      << ReadError(none);
}

}  // namespace
}  // namespace omma
