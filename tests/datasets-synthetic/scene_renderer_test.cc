#include "datasets-synthetic/scene_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "datasets-synthetic/raw_renderer.h"
#include "datasets-synthetic/unit_generator.h"
#include "model/file_io.h"
#include "tests/datasets-synthetic/test_configs.h"

namespace omma {
namespace {

constexpr double kPlaneZMm = 1000.0;
// The renderer's pixel ray is the mean of its four corner rays: it differs
// from the exact unprojection of the pixel centre by far less than this.
constexpr double kDepthToleranceMm = 0.01;
// 8-bit raw images: the gaps read the background only (about 0.3 DN).
constexpr double kDarkGapDn = 2.0;

Scene PlaneAt(double z_mm) {
  const nlohmann::json json = {{"format", "omma.scene"},
                               {"version", 1},
                               {"name", "plane"},
                               {"objects",
                                {{{"type", "plane"},
                                  {"centre_mm", {0, 0, z_mm}},
                                  {"normal", {0, 0, -1}}}}}};
  return SceneFromJson(JsonNode::Root(json, "plane.json"));
}

class SceneRendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    unit_ = new CameraUnit(GenerateTrueUnit(testing::SmallConfig()).unit);
    renderer_ = new SceneRenderer(*unit_, PlaneAt(kPlaneZMm), RenderConfig());
    rendered_ = new RenderedScene(
        renderer_->Render(SceneNoiseSeed(1), FlatFieldNoiseSeed(1)));
  }
  static void TearDownTestSuite() {
    delete rendered_;
    delete renderer_;
    delete unit_;
  }
  static CameraUnit* unit_;
  static SceneRenderer* renderer_;
  static RenderedScene* rendered_;
};
CameraUnit* SceneRendererTest::unit_ = nullptr;
SceneRenderer* SceneRendererTest::renderer_ = nullptr;
RenderedScene* SceneRendererTest::rendered_ = nullptr;

TEST_F(SceneRendererTest, TheTrueDepthIsTheRangeAlongEachPixelsRay) {
  ASSERT_EQ(rendered_->eyes_seeing_scene.size(), 19u);
  ASSERT_EQ(rendered_->depth_mm.type(), CV_32FC1);
  int checked = 0;
  for (const Eye& eye : unit_->eyes()) {
    const Pose rig_from_eye = eye.eye_from_rig.Inverse();
    const Eigen::Vector2d centre = eye.sub_image.UprightCentre();
    for (const Eigen::Vector2d& offset :
         {Eigen::Vector2d(0, 0), Eigen::Vector2d(120, -40),
          Eigen::Vector2d(-90, 150), Eigen::Vector2d(-170, 3)}) {
      const Eigen::Vector2d upright = (centre + offset).array().round();
      const Eigen::Vector3d d = rig_from_eye.rotation() *
                                eye.intrinsics.Unproject(upright)->normalized();
      const double range = (kPlaneZMm - rig_from_eye.translation().z()) / d.z();
      const Eigen::Vector2d raw = eye.sub_image.UprightToRaw(upright);
      const float depth = rendered_->depth_mm.at<float>(
          static_cast<int>(raw.y()), static_cast<int>(raw.x()));
      EXPECT_NEAR(depth, range, kDepthToleranceMm) << "eye " << eye.id;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 76);
  // No depth and no light between the discs.
  const Eye& eye = unit_->eye(unit_->EyeCount());
  const Eigen::Vector2d gap =
      eye.sub_image.centre_px + Eigen::Vector2d(eye.sub_image.radius_px + 4, 0);
  EXPECT_EQ(rendered_->depth_mm.at<float>(static_cast<int>(gap.y()),
                                          static_cast<int>(gap.x())),
            0.0f);
  EXPECT_LT(rendered_->raw.at<uint8_t>(static_cast<int>(gap.y()),
                                       static_cast<int>(gap.x())),
            kDarkGapDn);
}

TEST_F(SceneRendererTest, SubImagesShowTheTextureAndTheFlatFieldDoesNot) {
  const Eye& eye = unit_->eye(unit_->EyeCount());
  const cv::Rect window(static_cast<int>(eye.sub_image.centre_px.x()) - 60,
                        static_cast<int>(eye.sub_image.centre_px.y()) - 60, 120,
                        120);
  cv::Scalar mean, deviation, flat_mean, flat_deviation;
  cv::meanStdDev(rendered_->raw(window), mean, deviation);
  cv::meanStdDev(rendered_->flat(window), flat_mean, flat_deviation);
  // Texture: tens of DN; the flat field only its photon noise and the
  // vignetting's slope (about 4 DN over 120 px).
  EXPECT_GT(deviation[0], 3.0 * flat_deviation[0]);
  EXPECT_LT(flat_deviation[0], 6.0);
  EXPECT_GT(flat_mean[0], 150.0);  // white reads about 170 DN
}

TEST_F(SceneRendererTest, RenderingIsDeterministic) {
  const RenderedScene again =
      renderer_->Render(SceneNoiseSeed(1), FlatFieldNoiseSeed(1));
  EXPECT_EQ(cv::norm(again.raw, rendered_->raw, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(again.depth_mm, rendered_->depth_mm, cv::NORM_INF), 0.0);
}

TEST_F(SceneRendererTest, ASceneNoEyeSeesIsAnError) {
  // In front (z > 0) but 80 degrees off the axis, outside the 35 degree
  // field of 2 rings.
  const nlohmann::json json = {{"format", "omma.scene"},
                               {"version", 1},
                               {"name", "aside"},
                               {"objects",
                                {{{"type", "sphere"},
                                  {"centre_mm", {5000, 0, 880}},
                                  {"radius_mm", 100}}}}};
  const SceneRenderer renderer(
      *unit_, SceneFromJson(JsonNode::Root(json, "aside.json")),
      RenderConfig());
  try {
    renderer.Render(1, 1);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("scene \"aside\": no eye sees"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace omma
