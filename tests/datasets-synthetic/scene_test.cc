#include "datasets-synthetic/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "model/file_io.h"

namespace omma {
namespace {

// Ray-object distances are solved in closed form: exact to rounding.
constexpr double kRangeToleranceMm = 1e-9;

Scene SceneOf(const std::string& objects) {
  const nlohmann::json json = nlohmann::json::parse(
      R"({"format": "omma.scene", "version": 1, "name": "t", "objects": [)" +
      objects + "]}");
  return SceneFromJson(JsonNode::Root(json, "scene.json"));
}

std::string ErrorOf(const std::string& objects) {
  try {
    SceneOf(objects);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(SceneTest, RaysMeetPlanesSpheresAndBoxesAtTheirDistance) {
  const Scene scene = SceneOf(
      R"({"type": "plane", "centre_mm": [0, 0, 3000], "normal": [0, 0, -1]},
         {"type": "sphere", "centre_mm": [0, 0, 1000], "radius_mm": 100},
         {"type": "box", "centre_mm": [500, 0, 2000], "size_mm": [200, 200, 400]})");
  const std::optional<SceneHit> sphere =
      scene.Intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 2));
  ASSERT_TRUE(sphere);
  EXPECT_EQ(sphere->object, 1);
  EXPECT_NEAR(sphere->range_mm, 900.0, kRangeToleranceMm);
  EXPECT_NEAR(sphere->normal.z(), -1.0, 1e-12);
  // Beside the sphere, the plane behind it.
  const std::optional<SceneHit> plane =
      scene.Intersect(Eigen::Vector3d(-300, 0, 0), Eigen::Vector3d(0, 0, 1));
  ASSERT_TRUE(plane);
  EXPECT_EQ(plane->object, 0);
  EXPECT_NEAR(plane->range_mm, 3000.0, kRangeToleranceMm);
  // The box's near face (z = 1800) is face 5 (-z).
  const std::optional<SceneHit> box =
      scene.Intersect(Eigen::Vector3d(500, 0, 0), Eigen::Vector3d(0, 0, 1));
  ASSERT_TRUE(box);
  EXPECT_EQ(box->object, 2);
  EXPECT_EQ(box->face, 5);
  EXPECT_NEAR(box->range_mm, 1800.0, kRangeToleranceMm);
  EXPECT_NE(box->SurfaceId(), plane->SurfaceId());
  // Away from everything: the background.
  EXPECT_FALSE(
      scene.Intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -1)));
}

TEST(SceneTest, TheGroundLiesBelowTheCamera) {
  // Rig y points down in the upright images: the ground is y = +height.
  const Scene scene = SceneOf(R"({"type": "ground", "height_mm": 1500})");
  const std::optional<SceneHit> hit = scene.Intersect(
      Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 1, 1).normalized());
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->point.y(), 1500.0, 1e-9);
  EXPECT_NEAR(hit->range_mm, 1500.0 * std::sqrt(2.0), 1e-9);
  EXPECT_FALSE(
      scene.Intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, -1, 1)));
}

TEST(SceneTest, TheTextureIsDeterministicTexturedAndBandLimited) {
  SceneTexture texture;
  texture.finest_mm = 2.0;
  texture.coarsest_mm = 64.0;
  const Eigen::Vector3d p(12.3, -4.5, 0.0);
  EXPECT_EQ(texture.Reflectance(p, 0.5), texture.Reflectance(p, 0.5));
  // Samples 1 mm apart at a 0.5 mm footprint vary; a footprint far beyond
  // the coarsest octave leaves the mean.
  double lo = 1.0, hi = 0.0;
  for (int i = 0; i < 200; ++i) {
    const double r = texture.Reflectance(p + Eigen::Vector3d(i, 0, 0), 0.5);
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  EXPECT_GT(hi - lo, 0.5);
  EXPECT_EQ(texture.Reflectance(p, 1000.0), texture.mean);
  texture.contrast = 0.0;
  EXPECT_EQ(texture.Reflectance(p, 0.5), texture.mean);
}

TEST(SceneTest, BadScenesNameTheFileAndTheKey) {
  EXPECT_NE(ErrorOf("").find("scene.json: objects: expected a list of at least "
                             "one object (an empty scene)"),
            std::string::npos)
      << ErrorOf("");
  EXPECT_NE(ErrorOf(R"({"type": "cone"})").find("objects[0].type"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"type": "sphere", "centre_mm": [0, 0, 1000],
                        "radius_mm": -1})")
                .find("objects[0].radius_mm"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"type": "plane", "centre_mm": [0, 0, 1000],
                        "normal": [0, 0, 0]})")
                .find("objects[0].normal"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"type": "sphere", "centre_mm": [0, 0, 1000],
                        "radius_mm": 10, "radius": 3})")
                .find("objects[0].radius: unknown key"),
            std::string::npos);
  // Behind the camera (the rig looks along +z).
  const std::string behind = ErrorOf(
      R"({"type": "sphere", "centre_mm": [0, 0, -1000], "radius_mm": 100},
                 {"type": "plane", "centre_mm": [0, 0, -500], "normal": [0, 0, 1]})");
  EXPECT_NE(behind.find("every object lies behind the camera"),
            std::string::npos)
      << behind;
  // One object in front is enough.
  EXPECT_NO_THROW(SceneOf(
      R"({"type": "sphere", "centre_mm": [0, 0, -1000], "radius_mm": 100},
         {"type": "sphere", "centre_mm": [0, 0, 1000], "radius_mm": 100})"));
}

TEST(SceneTest, TheStandardScenesLoad) {
  int scenes = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(OMMA_SCENES_DIR)) {
    if (entry.path().extension() != ".json") continue;
    EXPECT_NO_THROW(ReadScene(entry.path().string())) << entry.path();
    ++scenes;
  }
  EXPECT_EQ(scenes, 4);
  // The others (extra/): the distant scene and the far field.
  for (const char* name : {"distant", "far-field"}) {
    EXPECT_NO_THROW(
        ReadScene(std::string(OMMA_SCENES_DIR) + "/extra/" + name + ".json"))
        << name;
  }
}

}  // namespace
}  // namespace omma
