#include "datasets-synthetic/synthetic_config.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "model/file_io.h"
#include "tests/datasets-synthetic/test_configs.h"

namespace omma {
namespace {

nlohmann::json SmallJson() {
  return ReadJsonFile(testing::ConfigPath("small"));
}

// The error of loading `json`; fails the test when it loads.
std::string LoadError(const nlohmann::json& json) {
  try {
    SyntheticConfigFromJson(json, "bad.json");
  } catch (const FormatError& e) {
    return e.what();
  }
  ADD_FAILURE() << "config loaded without error";
  return "";
}

TEST(SyntheticConfigTest, ShippedConfigsLoadWithTheDocumentedDefaults) {
  const SyntheticConfig paper = testing::PaperDefaultConfig();
  EXPECT_EQ(paper.shell.rings, 6);
  EXPECT_DOUBLE_EQ(paper.shell.radius_mm, 68.0);
  EXPECT_EQ(paper.sensor.width_px, 5120);
  EXPECT_DOUBLE_EQ(paper.sensor.subimage_radius_px, 190.0);
  EXPECT_DOUBLE_EQ(paper.intrinsics.focal_px, 1550.0);
  EXPECT_DOUBLE_EQ(paper.observations.noise_px, 0.25);
  EXPECT_EQ(paper.board_rows, 15);
  EXPECT_EQ(paper.board_cols, 22);
  EXPECT_EQ(paper.exposures.pose_sets.size(), 15u);
  EXPECT_EQ(paper.exposures.min_qualifying_per_eye, 15);
  EXPECT_EQ(paper.exposures.min_markers_per_view, 50);

  const SyntheticConfig small = testing::SmallConfig();
  EXPECT_LE(small.shell.rings, 2);
}

TEST(SyntheticConfigTest, ShippedConfigsSpellOutTheRenderDefaults) {
  const RenderConfig defaults;
  for (const SyntheticConfig& config :
       {testing::PaperDefaultConfig(), testing::SmallConfig()}) {
    EXPECT_EQ(RenderConfigToJson(config.render), RenderConfigToJson(defaults))
        << config.name;
  }
  EXPECT_EQ(defaults.sensor.bit_depth, 8);
}

TEST(SyntheticConfigTest, RenderBlockIsOptionalButCompleteWhenGiven) {
  nlohmann::json json = SmallJson();
  json.erase("render");
  EXPECT_EQ(
      RenderConfigToJson(SyntheticConfigFromJson(json, "old.json").render),
      RenderConfigToJson(RenderConfig()));

  json = SmallJson();
  json["render"].erase("psf_sigma_px");
  EXPECT_NE(LoadError(json).find("render.psf_sigma_px"), std::string::npos);
  json = SmallJson();
  json["render"]["bit_depth"] = 12;
  EXPECT_NE(LoadError(json).find("render.bit_depth"), std::string::npos);
  json = SmallJson();
  json["render"]["black_reflectance"] = 1.5;
  EXPECT_NE(LoadError(json).find("render.black_reflectance"),
            std::string::npos);
}

TEST(SyntheticConfigTest, MissingKeyIsNamed) {
  nlohmann::json json = SmallJson();
  json["observations"].erase("noise_px");
  const std::string error = LoadError(json);
  EXPECT_NE(error.find("bad.json"), std::string::npos) << error;
  EXPECT_NE(error.find("observations.noise_px"), std::string::npos) << error;
  EXPECT_NE(error.find("missing"), std::string::npos) << error;
}

TEST(SyntheticConfigTest, WrongTypeIsNamed) {
  nlohmann::json json = SmallJson();
  json["shell"]["rings"] = "two";
  const std::string error = LoadError(json);
  EXPECT_NE(error.find("shell.rings"), std::string::npos) << error;
  EXPECT_NE(error.find("integer"), std::string::npos) << error;
}

TEST(SyntheticConfigTest, NegativeNoiseIsRejected) {
  nlohmann::json json = SmallJson();
  json["observations"]["noise_px"] = -0.1;
  const std::string error = LoadError(json);
  EXPECT_NE(error.find("observations.noise_px"), std::string::npos) << error;
  EXPECT_NE(error.find("in [0, 10]"), std::string::npos) << error;
}

// A config whose corners no later command accepts is refused first
// (noise_px 1e9 wrote coordinates of 1e9 px that omma info rejected).
TEST(SyntheticConfigTest, ErrorsBeyondAnyDetectorsAreRejected) {
  const std::vector<std::pair<std::vector<std::string>, double>> cases = {
      {{"observations", "noise_px"}, 1e9},
      {{"observations", "noise_px"}, 10.5},
      {{"observations", "outlier_max_px"}, 1e4},
      {{"realism", "detection_bias_sigma_px"}, 1e6},
      {{"intrinsics", "focal_px"}, 0.5}};
  for (const auto& [key, value] : cases) {
    nlohmann::json json = SmallJson();
    json[key[0]][key[1]] = value;
    const std::string error = LoadError(json);
    EXPECT_NE(error.find(key[0] + "." + key[1] + ": expected a number in"),
              std::string::npos)
        << error;
  }
}

TEST(SyntheticConfigTest, ZeroRingsIsRejected) {
  nlohmann::json json = SmallJson();
  json["shell"]["rings"] = 0;
  const std::string error = LoadError(json);
  EXPECT_NE(error.find("shell.rings"), std::string::npos) << error;
}

TEST(SyntheticConfigTest, WrongFormatIsRejected) {
  nlohmann::json json = SmallJson();
  json["format"] = "omma.camera_unit";
  EXPECT_NE(LoadError(json).find("format"), std::string::npos);
}

TEST(SyntheticConfigTest, SubImagesThatLeaveTheSensorAreRejected) {
  nlohmann::json json = SmallJson();
  json["sensor"]["width_px"] = 512;
  const std::string error = LoadError(json);
  EXPECT_NE(error.find("sensor"), std::string::npos) << error;
}

TEST(SyntheticConfigTest, StreamsAreIndependentAndSeeded) {
  EXPECT_EQ(StreamSeed(1, RandomStream::kUnit),
            StreamSeed(1, RandomStream::kUnit));
  EXPECT_NE(StreamSeed(1, RandomStream::kUnit),
            StreamSeed(1, RandomStream::kObservations));
  EXPECT_NE(StreamSeed(1, RandomStream::kUnit),
            StreamSeed(2, RandomStream::kUnit));
}

TEST(SyntheticConfigTest, UnknownKeysAreErrorsAndWrongIdsAreAKnob) {
  nlohmann::json typo = SmallJson();
  typo["shell"]["ringz"] = 3;
  EXPECT_NE(LoadError(typo).find("bad.json: shell.ringz: unknown key"),
            std::string::npos);
  nlohmann::json misspelt = SmallJson();
  misspelt["observations"]["wrong_id_fractoin"] = 0.1;
  EXPECT_NE(LoadError(misspelt).find("observations.wrong_id_fractoin"),
            std::string::npos);
  nlohmann::json json = SmallJson();
  EXPECT_EQ(
      SyntheticConfigFromJson(json, "c.json").observations.wrong_id_fraction,
      0.0);  // absent: no wrong ids
  json["observations"]["wrong_id_fraction"] = 0.02;
  EXPECT_EQ(
      SyntheticConfigFromJson(json, "c.json").observations.wrong_id_fraction,
      0.02);
  json["observations"]["wrong_id_fraction"] = 0.7;
  EXPECT_NE(LoadError(json).find("observations.wrong_id_fraction: expected a "
                                 "number in [0, 0.5]"),
            std::string::npos);
}
}  // namespace
}  // namespace omma
