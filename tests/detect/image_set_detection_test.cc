#include "detect/image_set_detection.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "datasets-synthetic/exposure_planner.h"
#include "datasets-synthetic/raw_renderer.h"
#include "datasets-synthetic/unit_generator.h"
#include "tests/datasets-synthetic/test_configs.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

constexpr uint64_t kSeed = 7;
// A one-ring unit (7 eyes) sees a board at 2.2 m; every disc is found and
// the centre eye alone decodes a few hundred corners.
constexpr int kMinCornersPerImage = 200;
// Flat-field correction removes the vignetting the detector copes with
// anyway: it keeps nearly every corner.
constexpr double kMinCornerShareAfterCorrection = 0.95;

struct Photographs {
  Photographs()
      : config(OneRing()),
        unit(GenerateTrueUnit(config).unit),
        board(config.MakeBoard()),
        renderer(unit, board, BoardWarp{}, RenderConfig()) {
    const Eigen::Vector3d axis = unit.eye(unit.Layout().CentreEyeId())
                                     .eye_from_rig.Inverse()
                                     .rotation() *
                                 Eigen::Vector3d::UnitZ();
    PoseSet set;
    set.distance_mm = 2200.0;
    set.tilt_x_deg = 10.0;
    first = renderer.RenderExposure(BoardPoseForAim(board, axis, set), kSeed);
    set.roll_deg = 20.0;
    second = renderer.RenderExposure(BoardPoseForAim(board, axis, set), kSeed);
    flat = renderer.RenderFlatField(kSeed);
  }
  static SyntheticConfig OneRing() {
    SyntheticConfig c = testing::SmallConfig();
    c.shell.rings = 1;
    return c;
  }
  SyntheticConfig config;
  CameraUnit unit;
  Board board;
  RawRenderer renderer;
  cv::Mat first, second, flat;
};

const Photographs& ThePhotographs() {
  static const Photographs photographs;
  return photographs;
}

TEST(ImageSetDetectionTest,
     AFolderIsDetectedInNaturalOrderAndBadImagesAreNamed) {
  const Photographs& p = ThePhotographs();
  ScopedTestDir dir;
  // Natural order: shot2 (the second pose) before shot10 (the first).
  ASSERT_TRUE(cv::imwrite(dir.File("shot10.png"), p.first));
  ASSERT_TRUE(cv::imwrite(dir.File("shot2.png"), p.second));
  std::ofstream(dir.File("shot3.png")) << "not a png";
  const std::vector<ImageToDetect> images = ImagesOfFolder(dir.path());
  ASSERT_EQ(images.size(), 3u);
  EXPECT_EQ(images[0].name, "shot2.png");
  EXPECT_EQ(images[1].name, "shot3.png");
  EXPECT_EQ(images[2].name, "shot10.png");
  EXPECT_EQ(images[2].exposure, 2);

  int calls = 0;
  const ImageSetDetection detection =
      DetectImageSet(images, p.unit.Layout(), p.board, RawDetectionOptions(),
                     FlatDarkCorrection(),
                     [&](const ImageDetectionReport&, int done, int total) {
                       EXPECT_EQ(done, ++calls);
                       EXPECT_EQ(total, 3);
                     });
  EXPECT_EQ(calls, 3);
  ASSERT_EQ(detection.images.size(), 3u);
  EXPECT_EQ(detection.Skipped(), 1);
  EXPECT_TRUE(Contains(detection.images[1].skipped, "shot3.png"))
      << detection.images[1].skipped;
  for (int i : {0, 2}) {
    EXPECT_TRUE(detection.images[i].skipped.empty());
    EXPECT_EQ(detection.images[i].discs, p.unit.Layout().EyeCount());
    EXPECT_GE(detection.images[i].corners, kMinCornersPerImage);
  }
  int in_first = 0, in_third = 0;
  for (const Observation& o : detection.observations) {
    ASSERT_NE(o.exposure, 1);  // the skipped image gives none
    (o.exposure == 0 ? in_first : in_third) += 1;
  }
  EXPECT_EQ(in_first, detection.images[0].corners);
  EXPECT_EQ(in_third, detection.images[2].corners);

  const nlohmann::json report = DetectionReportToJson(dir.path(), detection);
  EXPECT_EQ(report["format"], "omma.detection");
  EXPECT_EQ(report["images_skipped"], 1);
  EXPECT_EQ(report["images"][1]["file"], "shot3.png");
  EXPECT_TRUE(report["images"][1].contains("skipped"));
}

TEST(ImageSetDetectionTest, FlatFieldCorrectionKeepsTheCorners) {
  const Photographs& p = ThePhotographs();
  ScopedTestDir dir;
  ASSERT_TRUE(cv::imwrite(dir.File("a.png"), p.first));
  const std::vector<ImageToDetect> images = ImagesOfFolder(dir.path());
  const ImageSetDetection plain =
      DetectImageSet(images, p.unit.Layout(), p.board, RawDetectionOptions(),
                     FlatDarkCorrection());
  const FlatDarkCorrection correction(p.flat, cv::Mat(), "flat", "dark");
  const ImageSetDetection corrected = DetectImageSet(
      images, p.unit.Layout(), p.board, RawDetectionOptions(), correction);
  ASSERT_EQ(corrected.Skipped(), 0) << corrected.images[0].skipped;
  EXPECT_GE(corrected.observations.size(),
            kMinCornerShareAfterCorrection * plain.observations.size());
}

}  // namespace
}  // namespace omma
