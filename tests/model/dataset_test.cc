#include "model/dataset.h"

#include <gtest/gtest.h>

#include <string>

#include "model/file_io.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

DatasetManifest ManifestWithImages() {
  DatasetManifest m;
  m.name = "test";
  m.eyes = m.shell.EyeCount();
  m.pairs =
      static_cast<int>(ShellLayout(m.shell, m.sensor).AdjacentPairs().size());
  m.exposures = 5;
  m.images.exposures = {{0, "images/exposure_0000.png"},
                        {3, "images/exposure_0003.png"}};
  m.images.flat_field = "images/flat_field.png";
  m.images.corners_truth = "images/corners_truth.csv";
  m.images.corners_decodable = "images/corners_decodable.csv";
  return m;
}

std::string ManifestError(const nlohmann::json& json) {
  try {
    ManifestFromJson(JsonNode::Root(json, "manifest.json"));
  } catch (const FormatError& e) {
    return e.what();
  }
  ADD_FAILURE() << "manifest read without error";
  return "";
}

TEST(DatasetManifestTest, ImageListingRoundTrips) {
  const nlohmann::json json = ManifestToJson(ManifestWithImages());
  const DatasetManifest back =
      ManifestFromJson(JsonNode::Root(json, "manifest.json"));
  ASSERT_EQ(back.images.exposures.size(), 2u);
  EXPECT_EQ(back.images.exposures[1].exposure, 3);
  EXPECT_EQ(back.images.exposures[1].file, "images/exposure_0003.png");
  EXPECT_EQ(back.images.flat_field, "images/flat_field.png");
  EXPECT_EQ(back.images.corners_decodable, "images/corners_decodable.csv");
}

TEST(DatasetManifestTest, DatasetWithoutImagesHasNoImageKey) {
  DatasetManifest m = ManifestWithImages();
  m.images = DatasetImages();
  const nlohmann::json json = ManifestToJson(m);
  EXPECT_FALSE(json["files"].contains("images"));
  EXPECT_TRUE(
      ManifestFromJson(JsonNode::Root(json, "manifest.json")).images.empty());
}

TEST(DatasetManifestTest, ImageOfAnUnknownOrRepeatedExposureIsNamed) {
  nlohmann::json json = ManifestToJson(ManifestWithImages());
  json["files"]["images"]["exposures"][1]["exposure"] = 5;  // of 0..4
  EXPECT_TRUE(
      Contains(ManifestError(json), "files.images.exposures[1].exposure"));
  json["files"]["images"]["exposures"][1]["exposure"] = 0;  // repeated
  EXPECT_TRUE(
      Contains(ManifestError(json), "files.images.exposures[1].exposure"));
}

}  // namespace
}  // namespace omma
