#include "datasets-synthetic/sensor_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "model/file_io.h"

namespace omma {
namespace {

constexpr uint64_t kSeed = 11;
// Means over 128 x 128 pixels: a few standard errors of one DN's spread.
constexpr double kMeanToleranceDn = 0.05;

// A 256 x 256 sensor whose left half receives the background only (the
// tabulated sampler) and whose right half a signal of 0 electrons (the
// per-pixel draw): both halves must follow the same law.
cv::Mat HalfLit(const SensorChainConfig& config) {
  return ExposeSensor(256, 256, config, kSeed, [](int, double* signal) {
    for (int c = 128; c < 256; ++c) signal[c] = 0.0;
  });
}

void ExpectHalvesAgree(const SensorChainConfig& config) {
  const cv::Mat image = HalfLit(config);
  cv::Mat left, right;
  image(cv::Rect(0, 0, 128, 256)).convertTo(left, CV_64F);
  image(cv::Rect(128, 0, 128, 256)).convertTo(right, CV_64F);
  cv::Scalar mean_left, sd_left, mean_right, sd_right;
  cv::meanStdDev(left, mean_left, sd_left);
  cv::meanStdDev(right, mean_right, sd_right);
  EXPECT_NEAR(mean_left[0], mean_right[0],
              kMeanToleranceDn * std::max(1.0, sd_left[0]));
  EXPECT_NEAR(sd_left[0], sd_right[0], 0.05 * std::max(1.0, sd_left[0]));
}

TEST(SensorModelTest, TabulatedBackgroundMatchesThePerPixelDraw) {
  SensorChainConfig config;
  config.background_e = 400.0;
  config.gain_e_per_dn = 4.0;  // sigma ~ 5 DN
  ExpectHalvesAgree(config);
}

TEST(SensorModelTest, TabulatedBackgroundMatchesThroughAGammaCurve) {
  SensorChainConfig config;
  config.background_e = 2000.0;
  config.bit_depth = 8;
  config.gamma = 2.2;
  ExpectHalvesAgree(config);
}

TEST(SensorModelTest, GammaMapsBlackToZeroAndFullWellToTheTop) {
  SensorChainConfig config;
  config.bit_depth = 8;
  config.gamma = 2.2;
  EXPECT_EQ(ElectronsToDn(0.0, config), 0.0);
  EXPECT_EQ(ElectronsToDn(config.full_well_e, config), 255.0);
  // A quarter of the full well encodes to 255 * 0.25^(1 / 2.2).
  EXPECT_EQ(ElectronsToDn(0.25 * config.full_well_e, config),
            std::round(255.0 * std::pow(0.25, 1.0 / 2.2)));
  config.gamma = 1.0;
  EXPECT_EQ(ElectronsToDn(0.25 * config.full_well_e, config),
            std::round(0.25 * 255.0));
}

TEST(SensorModelTest, ConfigErrorsNameTheField) {
  SensorChainConfig config;
  config.bit_depth = 10;
  try {
    config.Check("test");
    FAIL() << "bit_depth 10 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("test: bit_depth"), std::string::npos);
  }
  config = SensorChainConfig();
  config.gamma = 0.0;
  EXPECT_THROW(config.Check("test"), std::invalid_argument);
}

TEST(SensorModelTest, JsonRoundTripsAndOldFilesReadAsLinear) {
  SensorChainConfig config;
  config.gamma = 1.8;
  config.bit_depth = 8;
  nlohmann::json json = nlohmann::json::object();
  AddSensorChainJson(config, &json);
  const SensorChainConfig back =
      SensorChainFromJson(JsonNode::Root(json, "x.json"));
  EXPECT_EQ(back.gamma, 1.8);
  EXPECT_EQ(back.bit_depth, 8);
  EXPECT_DOUBLE_EQ(back.gain_e_per_dn, config.EffectiveGain());
  json.erase("gamma");
  EXPECT_EQ(SensorChainFromJson(JsonNode::Root(json, "x.json")).gamma, 1.0);
}

}  // namespace
}  // namespace omma
