#include "model/calibration.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "model/file_io.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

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
