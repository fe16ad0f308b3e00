#include "detect/subimage_extraction.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "datasets-synthetic/synthetic_config.h"
#include "detect/circle_fit.h"
#include "model/file_io.h"
#include "tests/detect/synthetic_raw_image.h"

namespace omma {
namespace {

using testing::RawImageSpec;
using testing::RawImageTruth;
using testing::RenderRawImage;

// Flat field: the disc rim is the only edge, every ray measures it.
constexpr double kFlatCentrePx = 0.3;
constexpr double kFlatRadiusPx = 0.3;
// Textured exposures: board edges near the rim, dark rim squares and discs
// lit over a small segment only.
constexpr double kTexturedCentrePx = 1.0;
constexpr double kTexturedRadiusPx = 1.0;
// The mounting from 127 (19) discs is known far better than one disc.
constexpr double kMountingShiftPx = 0.1;
constexpr double kMountingRotationDeg = 0.005;

// A sensor mounted a few px off and slightly rotated, as the tests assume.
constexpr double kShiftX = 3.3;
constexpr double kShiftY = -2.1;
constexpr double kRotationDeg = 0.3;
// A field stop a little smaller than the layout's 190 px.
constexpr double kRadiusPx = 189.4;

ShellLayout LayoutOf(const std::string& config) {
  const SyntheticConfig c = ReadSyntheticConfig(std::string(OMMA_CONFIG_DIR) +
                                                "/" + config + ".json");
  return ShellLayout(c.shell, c.sensor);
}

SubImageSearchOptions TestOptions() {
  SubImageSearchOptions options;
  options.threads = 2;
  return options;
}

RawImageSpec MountedSpec(bool textured, int bit_depth, unsigned seed) {
  RawImageSpec spec;
  spec.shift_px = {kShiftX, kShiftY};
  spec.rotation_deg = kRotationDeg;
  spec.disc_radius_px = kRadiusPx;
  spec.textured = textured;
  spec.bit_depth = bit_depth;
  if (bit_depth == 8) {
    spec.pedestal_dn = 6.0;
    spec.white_dn = 220.0;
    spec.noise_dn = 1.5;
  }
  spec.seed = seed;
  return spec;
}

// Every eye found under its own number, within the tolerances of the truth.
void ExpectEveryEyeFound(const SubImageMap& map, const RawImageTruth& truth,
                         double centre_px, double radius_px) {
  ASSERT_EQ(map.discs.size(), truth.centres.size());
  EXPECT_TRUE(map.missing_eyes.empty()) << map.Summary();
  EXPECT_TRUE(map.misplaced_eyes.empty()) << map.Summary();
  EXPECT_TRUE(map.unmatched_blobs.empty()) << map.Summary();
  double worst_centre = 0.0;
  double worst_radius = 0.0;
  for (const FoundDisc& disc : map.discs) {
    const Eigen::Vector2d& true_centre = truth.centres[disc.eye - 1];
    EXPECT_EQ(disc.status, DiscStatus::kFound) << disc.message;
    const double centre_error = (disc.centre_px - true_centre).norm();
    const double radius_error = std::abs(disc.radius_px - truth.radius_px);
    EXPECT_LT(centre_error, centre_px) << "eye " << disc.eye;
    EXPECT_LT(radius_error, radius_px) << "eye " << disc.eye;
    worst_centre = std::max(worst_centre, centre_error);
    worst_radius = std::max(worst_radius, radius_error);
  }
  ::testing::Test::RecordProperty("worst_centre_error_px",
                                  std::to_string(worst_centre));
  ::testing::Test::RecordProperty("worst_radius_error_px",
                                  std::to_string(worst_radius));
}

void ExpectMounting(const SubImageMap& map) {
  EXPECT_NEAR(map.mounting.shift_px.x(), kShiftX, kMountingShiftPx);
  EXPECT_NEAR(map.mounting.shift_px.y(), kShiftY, kMountingShiftPx);
  EXPECT_NEAR(map.mounting.rotation_rad * 180.0 / M_PI, kRotationDeg,
              kMountingRotationDeg);
}

TEST(SubImageExtractionTest, FlatFieldPaperDefaultFindsEveryEye) {
  const ShellLayout layout = LayoutOf("paper-default");
  RawImageTruth truth;
  const cv::Mat raw =
      RenderRawImage(layout, MountedSpec(false, 16, 11), &truth);
  const SubImageMap map = FindSubImages(raw, layout, TestOptions());
  ExpectEveryEyeFound(map, truth, kFlatCentrePx, kFlatRadiusPx);
  ExpectMounting(map);
  for (const FoundDisc& disc : map.discs) {
    EXPECT_TRUE(disc.radius_fitted) << "eye " << disc.eye;
  }
}

TEST(SubImageExtractionTest, FlatFieldSmall8BitFindsEveryEye) {
  const ShellLayout layout = LayoutOf("small");
  RawImageTruth truth;
  const cv::Mat raw = RenderRawImage(layout, MountedSpec(false, 8, 12), &truth);
  const SubImageMap map = FindSubImages(raw, layout, TestOptions());
  ExpectEveryEyeFound(map, truth, kFlatCentrePx, kFlatRadiusPx);
  ExpectMounting(map);
}

// 8- and 16-bit, sharp and blurred (a 1.5 px PSF), black print at 6 % and
// at 0 % of white (in 8 bits 6 % at the vignetted rim is below the lit
// threshold too: black squares look like the gaps).
TEST(SubImageExtractionTest, TexturedSmallFindsEveryEye) {
  const ShellLayout layout = LayoutOf("small");
  unsigned seed = 21;
  for (int bit_depth : {8, 16}) {
    for (double blur_px : {0.0, 1.5}) {
      for (double black : {0.06, 0.0}) {
        SCOPED_TRACE("bit depth " + std::to_string(bit_depth) + ", blur " +
                     std::to_string(blur_px) + " px, black " +
                     std::to_string(black) + ", seed " + std::to_string(seed));
        RawImageSpec spec = MountedSpec(true, bit_depth, seed++);
        spec.blur_sigma_px = blur_px;
        spec.black_reflectance = black;
        RawImageTruth truth;
        const cv::Mat raw = RenderRawImage(layout, spec, &truth);
        const SubImageMap map = FindSubImages(raw, layout, TestOptions());
        ExpectEveryEyeFound(map, truth, kTexturedCentrePx, kTexturedRadiusPx);
      }
    }
  }
}

TEST(SubImageExtractionTest, TexturedPaperDefaultFindsEveryEye) {
  const ShellLayout layout = LayoutOf("paper-default");
  RawImageSpec spec = MountedSpec(true, 16, 31);
  spec.blur_sigma_px = 1.0;
  RawImageTruth truth;
  const cv::Mat raw = RenderRawImage(layout, spec, &truth);
  const SubImageMap map = FindSubImages(raw, layout, TestOptions());
  ExpectEveryEyeFound(map, truth, kTexturedCentrePx, kTexturedRadiusPx);
  ExpectMounting(map);
}

// Rotated by a whole degree: 41 px at the outer ring, found by the coarse
// pass only near the centre; the mounting carries the search outward.
TEST(SubImageExtractionTest, RotatedSensorPaperDefault) {
  const ShellLayout layout = LayoutOf("paper-default");
  RawImageSpec spec = MountedSpec(true, 16, 41);
  spec.rotation_deg = 1.0;
  RawImageTruth truth;
  const cv::Mat raw = RenderRawImage(layout, spec, &truth);
  const SubImageMap map = FindSubImages(raw, layout, TestOptions());
  ExpectEveryEyeFound(map, truth, kTexturedCentrePx, kTexturedRadiusPx);
  EXPECT_NEAR(map.mounting.rotation_rad * 180.0 / M_PI, 1.0,
              kMountingRotationDeg);
  // Outer discs lie 40 px off their layout windows: warned, and clipped.
  const FoundDisc& outer = map.disc(1 + 3 * 5 * 6);  // ring 6, first eye
  EXPECT_NE(outer.warning.find("eye 91:"), std::string::npos) << outer.warning;
  EXPECT_GT(outer.window_clip_px, 30.0);
  EXPECT_NE(map.Summary().find("layout windows cut"), std::string::npos);
}

TEST(SubImageExtractionTest, BlackedOutDiscsAreReportedByEye) {
  const ShellLayout layout = LayoutOf("small");
  RawImageSpec spec = MountedSpec(false, 16, 51);
  spec.blacked_out_eyes = {5, 19};
  RawImageTruth truth;
  const cv::Mat raw = RenderRawImage(layout, spec, &truth);
  const SubImageMap map = FindSubImages(raw, layout, TestOptions());
  EXPECT_EQ(map.missing_eyes, (std::vector<int>{5, 19}));
  EXPECT_FALSE(map.AllFound());
  for (int eye : {5, 19}) {
    const FoundDisc& disc = map.disc(eye);
    EXPECT_EQ(disc.status, DiscStatus::kNotFound);
    EXPECT_EQ(disc.message.rfind("eye " + std::to_string(eye) + ": no disc", 0),
              0u)
        << disc.message;
    // Still placed by the mounting, for a caller that cuts it anyway.
    EXPECT_LT((disc.centre_px - truth.centres[eye - 1]).norm(), kFlatCentrePx);
    EXPECT_NE(map.Summary().find(disc.message), std::string::npos);
  }
  EXPECT_TRUE(map.misplaced_eyes.empty());
  EXPECT_EQ(map.mounting.eyes_used, 17);
}

TEST(SubImageExtractionTest, DisplacedDiscIsMisplaced) {
  const ShellLayout layout = LayoutOf("small");
  RawImageSpec spec = MountedSpec(false, 16, 61);
  spec.displaced_eyes[7] = {9.0, -4.0};
  RawImageTruth truth;
  const cv::Mat raw = RenderRawImage(layout, spec, &truth);
  const SubImageMap map = FindSubImages(raw, layout, TestOptions());
  EXPECT_EQ(map.misplaced_eyes, std::vector<int>{7});
  const FoundDisc& disc = map.disc(7);
  EXPECT_EQ(disc.status, DiscStatus::kMisplaced);
  EXPECT_LT((disc.centre_px - truth.centres[6]).norm(), kFlatCentrePx);
  EXPECT_NEAR(disc.residual_px, std::hypot(9.0, 4.0), kFlatCentrePx);
  EXPECT_EQ(disc.message.rfind("eye 7: disc found", 0), 0u) << disc.message;
  ExpectMounting(map);
}

TEST(SubImageExtractionTest, LitDiscOutsideTheLayoutIsAnUnmatchedBlob) {
  const ShellLayout layout = LayoutOf("small");
  RawImageSpec spec = MountedSpec(false, 16, 71);
  const Eigen::Vector2d stray(150.0, 1850.0);  // the sensor's corner
  spec.stray_discs.push_back({stray, 60.0});
  const cv::Mat raw = RenderRawImage(layout, spec);
  const SubImageMap map = FindSubImages(raw, layout, TestOptions());
  EXPECT_TRUE(map.missing_eyes.empty());
  ASSERT_EQ(map.unmatched_blobs.size(), 1u) << map.Summary();
  const UnmatchedBlob& blob = map.unmatched_blobs[0];
  constexpr double kBinningPx = 2.0;  // found on a 4 x 4 binned image
  EXPECT_LT((blob.centroid_px - stray).norm(), kBinningPx);
  EXPECT_NEAR(blob.area_px, M_PI * 60.0 * 60.0, 0.1 * M_PI * 60.0 * 60.0);
  EXPECT_FALSE(map.AllFound());
  EXPECT_NE(map.Summary().find("unmatched lit blob"), std::string::npos);
}

TEST(SubImageExtractionTest, UnitOverloadUsesTheUnitsWindows) {
  const ShellLayout layout = LayoutOf("small");
  const CameraUnit unit =
      CameraUnit::Nominal(layout.shell(), layout.sensor(), 1550.0);
  RawImageTruth truth;
  const cv::Mat raw = RenderRawImage(layout, MountedSpec(true, 16, 81), &truth);
  const SubImageMap map = FindSubImages(raw, unit, TestOptions());
  ExpectEveryEyeFound(map, truth, kTexturedCentrePx, kTexturedRadiusPx);
}

TEST(SubImageExtractionTest, CutUprightFollowsTheLayoutWindow) {
  const ShellLayout layout = LayoutOf("small");
  RawImageTruth truth;
  const cv::Mat raw = RenderRawImage(layout, MountedSpec(true, 16, 91), &truth);
  const SubImageMap map = FindSubImages(raw, layout, TestOptions());
  for (int eye : {1, 8, 19}) {
    SCOPED_TRACE("eye " + std::to_string(eye));
    const SubImage& window = layout.Eye(eye).sub_image;
    const FoundDisc& disc = map.disc(eye);
    const UprightSubImage cut = CutUpright(raw, window, disc);
    ASSERT_EQ(cut.image.type(), raw.type());
    ASSERT_EQ(cut.image.size(),
              cv::Size(window.window_size, window.window_size));
    ASSERT_EQ(cut.mask.type(), CV_8UC1);
    ASSERT_EQ(cut.mask.size(), cut.image.size());
    int mismatches = 0;
    int mask_errors = 0;
    const Eigen::Vector2d centre = window.RawToUpright(disc.centre_px);
    for (int y = 0; y < cut.image.rows; ++y) {
      for (int x = 0; x < cut.image.cols; ++x) {
        const Eigen::Vector2d r = window.UprightToRaw(Eigen::Vector2d(x, y));
        const int u = static_cast<int>(std::lround(r.x()));
        const int v = static_cast<int>(std::lround(r.y()));
        if (cut.image.at<uint16_t>(y, x) != raw.at<uint16_t>(v, u)) {
          ++mismatches;
        }
        const bool inside = (Eigen::Vector2d(x, y) - centre).norm() <=
                            disc.radius_px - TestOptions().mask_margin_px;
        if (inside != (cut.mask.at<uchar>(y, x) == 255)) ++mask_errors;
      }
    }
    EXPECT_EQ(mismatches, 0);
    EXPECT_EQ(mask_errors, 0);
    EXPECT_LT((cut.disc_centre_px - window.RawToUpright(truth.centres[eye - 1]))
                  .norm(),
              kTexturedCentrePx);
    // The mask stays inside the true disc.
    const int outside_true_disc = [&] {
      int n = 0;
      const Eigen::Vector2d true_centre =
          window.RawToUpright(truth.centres[eye - 1]);
      for (int y = 0; y < cut.mask.rows; ++y) {
        for (int x = 0; x < cut.mask.cols; ++x) {
          if (cut.mask.at<uchar>(y, x) &&
              (Eigen::Vector2d(x, y) - true_centre).norm() > truth.radius_px) {
            ++n;
          }
        }
      }
      return n;
    }();
    EXPECT_EQ(outside_true_disc, 0);
  }
}

TEST(SubImageExtractionTest, CutUprightRejectsAWindowOutsideTheImage) {
  const cv::Mat raw(100, 100, CV_8UC1, cv::Scalar(0));
  SubImage window;
  window.window_x = 50;
  window.window_y = 10;
  window.window_size = 60;
  FoundDisc disc;
  disc.eye = 3;
  try {
    CutUpright(raw, window, disc);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("eye 3: window"), std::string::npos)
        << e.what();
  }
}

void ExpectFormatError(const cv::Mat& raw, const std::string& expected) {
  const ShellLayout layout = LayoutOf("small");
  try {
    FindSubImages(raw, layout, TestOptions(), "shot-7.png");
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos)
        << e.what();
  }
}

TEST(SubImageExtractionTest, BadImagesGiveClearErrors) {
  const std::string expected =
      "shot-7.png: expected a 2048 x 2048 single-channel 8- or 16-bit image "
      "(the layout's sensor), got ";
  ExpectFormatError(cv::Mat(), expected + "an empty image");
  ExpectFormatError(cv::Mat(5120, 5120, CV_16UC1, cv::Scalar(0)),
                    expected + "5120 x 5120 CV_16UC1");
  ExpectFormatError(cv::Mat(2048, 2048, CV_32FC1, cv::Scalar(0)),
                    expected + "2048 x 2048 CV_32FC1");
  ExpectFormatError(cv::Mat(2048, 2048, CV_8UC3, cv::Scalar(0)),
                    expected + "2048 x 2048 CV_8UC3");
}

TEST(SubImageExtractionTest, BadOptionsNameTheField) {
  const auto expect_error = [](SubImageSearchOptions options,
                               const std::string& field) {
    try {
      options.Check();
      FAIL() << "expected std::invalid_argument for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos)
          << e.what();
    }
  };
  SubImageSearchOptions options;
  EXPECT_NO_THROW(options.Check());
  options.rays = 4;
  expect_error(options, "rays");
  options = {};
  options.edge_contrast_sigmas = options.lit_sigmas;
  expect_error(options, "edge_contrast_sigmas");
  options = {};
  options.min_edge_fraction = 0.0;
  expect_error(options, "min_edge_fraction");
  options = {};
  options.threads = -1;
  expect_error(options, "threads");
  options = {};
  options.max_offset_px = 60.0;  // over a quarter of 190 px
  const ShellLayout layout = LayoutOf("small");
  const cv::Mat raw(2048, 2048, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(FindSubImages(raw, layout, options), std::invalid_argument);
}

TEST(SubImageExtractionTest, DarkImageFindsNothingAndSaysSo) {
  const ShellLayout layout = LayoutOf("small");
  const cv::Mat raw(2048, 2048, CV_16UC1, cv::Scalar(400));
  const SubImageMap map = FindSubImages(raw, layout, TestOptions());
  EXPECT_EQ(map.missing_eyes.size(), 19u);
  EXPECT_EQ(map.mounting.eyes_used, 0);
  EXPECT_NE(map.Summary().find("0 of 19 discs found"), std::string::npos)
      << map.Summary();
}

// The circle fit alone: 30 % gross outliers, points on a half circle.
TEST(CircleFitTest, RobustToOutliersAndShortArcs) {
  constexpr double kFitPx = 1e-6;
  const Circle truth{{100.0, 50.0}, 40.0};
  std::vector<Eigen::Vector2d> points;
  for (int k = 0; k < 100; ++k) {
    const double angle = M_PI * k / 100.0;
    const double radius = truth.radius + (k % 10 < 3 ? 5.0 + k % 7 : 0.0);
    points.push_back(truth.centre + radius * Eigen::Vector2d(std::cos(angle),
                                                             std::sin(angle)));
  }
  const CircleFit fit = FitCircle(points, {1.0, 10, 1.0});
  ASSERT_TRUE(fit.ok);
  EXPECT_EQ(fit.inliers, 70);
  EXPECT_LT((fit.circle.centre - truth.centre).norm(), kFitPx);
  EXPECT_NEAR(fit.circle.radius, truth.radius, kFitPx);
  // Inliers run from 3 pi / 100 to 99 pi / 100.
  EXPECT_NEAR(fit.largest_gap_rad, 2.0 * M_PI - 0.96 * M_PI, 1e-9);

  const CircleFit fixed =
      FitCircleOfRadius(points, truth.radius, {101.0, 52.0}, {1.0, 10, 1.0});
  ASSERT_TRUE(fixed.ok);
  EXPECT_LT((fixed.circle.centre - truth.centre).norm(), kFitPx);
  EXPECT_EQ(fixed.radius_sigma_px, 0.0);
}

}  // namespace
}  // namespace omma
