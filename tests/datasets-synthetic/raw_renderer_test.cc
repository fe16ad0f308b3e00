#include "datasets-synthetic/raw_renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "datasets-synthetic/exposure_planner.h"
#include "datasets-synthetic/unit_generator.h"
#include "model/statistics.h"
#include "tests/datasets-synthetic/test_configs.h"

namespace omma {
namespace {

constexpr uint64_t kSeed = 20221;
// A printed board's sag, so that every test also checks the warped hit.
constexpr double kSagXmm = 4.0;
constexpr double kSagYmm = 2.0;
// Pixel values at the centre of a 2 x 2-cell block of one shade: the PSF
// and the supersampling leave them within this fraction of white.
constexpr double kShadeTolerance = 0.03;
// cornerSubPix started 1 px off a true corner projection converges to it
// within this distance ...
constexpr double kSaddleTolerancePx = 0.05;
// ... for at least this fraction of the corners (cornerSubPix alone, on
// ideal blurred X corners, errs by 0.02 px median, 0.04 px at 90 %) ...
constexpr double kMinSaddleFraction = 0.9;
// ... and without a common offset (a pixel-convention error would show).
constexpr double kMaxMeanSaddleOffsetPx = 0.01;
// The flat field against its model: photon noise of one pixel at white
// (sqrt(20000) e- = 0.7 %) and rounding to DN.
constexpr double kFlatFieldTolerance = 0.03;

RenderConfig NoiseFree16Bit() {
  RenderConfig config;
  config.sensor.photon_noise = false;
  config.sensor.read_noise_e = 0.0;
  config.sensor.bit_depth = 16;
  return config;
}

// The small config with one ring of eyes around the centre (7 eyes, so
// that the ray tables take a fraction of a second).
SyntheticConfig OneRingConfig() {
  SyntheticConfig config = testing::SmallConfig();
  config.shell.rings = 1;
  return config;
}

// That unit photographing the board once, centred on the centre eye's axis
// at 2.2 m, tilted and rolled; rendered noise-free at 16 bits. Built once
// per test process.
struct Scene {
  Scene()
      : config(OneRingConfig()),
        unit(GenerateTrueUnit(config).unit),
        board(config.MakeBoard()),
        warp{kSagXmm, kSagYmm},
        renderer(unit, board, warp, NoiseFree16Bit()) {
    const Eye& centre = unit.eye(unit.Layout().CentreEyeId());
    const Eigen::Vector3d axis =
        centre.eye_from_rig.Inverse().rotation() * Eigen::Vector3d::UnitZ();
    PoseSet set;
    set.distance_mm = 2200.0;
    set.tilt_x_deg = 15.0;
    set.roll_deg = 5.0;
    rig_from_board = BoardPoseForAim(board, axis, set);
    image = renderer.RenderExposure(rig_from_board, kSeed);
    AddImageCornerTruth(unit, board, warp, rig_from_board, 0,
                        renderer.config().decodable_margin_px,
                        DegToRad(config.observations.max_obliquity_deg),
                        &corners);
  }

  // Eye `id`'s upright sub-image of `raw`: the point reflection of its
  // raw window.
  cv::Mat Upright(const cv::Mat& raw, int id) const {
    const SubImage& sub = unit.eye(id).sub_image;
    cv::Mat upright;
    cv::flip(raw(cv::Rect(sub.window_x, sub.window_y, sub.window_size,
                          sub.window_size)),
             upright, -1);
    return upright;
  }
  cv::Mat Upright(int id) const { return Upright(image, id); }

  // The upright pixel where eye `id` sees board point (x, y) of the warped
  // board.
  Eigen::Vector2d Sees(int id, double x_mm, double y_mm) const {
    const double sag[2] = {warp.sag_x_mm, warp.sag_y_mm};
    const Eigen::Vector3d p(
        x_mm, y_mm,
        BoardWarpHeight(sag, board.width_mm(), board.height_mm(), x_mm, y_mm));
    const Eye& eye = unit.eye(id);
    return *eye.intrinsics.Project(eye.eye_from_rig * (rig_from_board * p));
  }

  // The noise-free DN of `reflectance` at upright pixel p of eye `id`.
  double ExpectedDn(int id, const Eigen::Vector2d& p,
                    double reflectance) const {
    const RenderConfig& c = renderer.config();
    const SubImage& sub = unit.eye(id).sub_image;
    const double rho2 = (p - sub.UprightCentre()).squaredNorm() /
                        (sub.radius_px * sub.radius_px);
    const double a = 1.0 + rho2 * (1.0 / std::sqrt(c.vignetting_edge) - 1.0);
    return ElectronsToDn(
        c.sensor.background_e + c.white_e * reflectance / (a * a), c.sensor);
  }

  SyntheticConfig config;
  CameraUnit unit;
  Board board;
  BoardWarp warp;
  RawRenderer renderer;
  Pose rig_from_board;
  cv::Mat image;
  ImageCornerTruth corners;
};

const Scene& TheScene() {
  static const Scene scene;
  return scene;
}

// Markers whose four corners the eye sees well inside its disc.
std::vector<std::pair<int, int>> DecodableMarkers(const Scene& s, int eye) {
  std::vector<char> decodable(s.board.CornerCount(), 0);
  for (const Observation& o : s.corners.decodable) {
    if (o.eye == eye) decodable[s.board.CornerId(o.grid_row, o.grid_col)] = 1;
  }
  std::vector<std::pair<int, int>> markers;
  for (int r = 0; r < s.board.rows(); ++r) {
    for (int c = 0; c < s.board.cols(); ++c) {
      bool all = true;
      for (int corner : s.board.MarkerCorners(r, c)) all &= decodable[corner];
      if (all) markers.emplace_back(r, c);
    }
  }
  return markers;
}

TEST(RawRendererTest, ImageHasTheSensorSizeAndDepth) {
  const Scene& s = TheScene();
  EXPECT_EQ(s.image.cols, s.unit.sensor().width_px);
  EXPECT_EQ(s.image.rows, s.unit.sensor().height_px);
  EXPECT_EQ(s.image.type(), CV_16UC1);
}

// The centre of every marker's bottom-left 2 x 2 border block (one cell
// in from the marker corner, of the square's shade for a cell around it)
// reads white paper in white squares and printed black in black ones.
TEST(RawRendererTest, WhiteSquaresAreBrightBlackSquaresDark) {
  const Scene& s = TheScene();
  const int eye = s.unit.Layout().CentreEyeId();
  const cv::Mat upright = s.Upright(eye);
  const double cell = s.board.pitch_mm() / 8.0;
  const double white_dn =
      s.ExpectedDn(eye, s.unit.eye(eye).sub_image.UprightCentre(), 1.0);
  int checked[2] = {0, 0};
  for (const auto& [row, col] : DecodableMarkers(s, eye)) {
    const Eigen::Vector2d p = s.Sees(eye, col * s.board.pitch_mm() + cell,
                                     row * s.board.pitch_mm() + cell);
    const bool black = s.board.MarkerIsBlack(row, col);
    const double expected = s.ExpectedDn(
        eye, p, black ? s.renderer.config().black_reflectance : 1.0);
    const int x = static_cast<int>(std::lround(p.x()));
    const int y = static_cast<int>(std::lround(p.y()));
    EXPECT_NEAR(upright.at<uint16_t>(y, x), expected,
                kShadeTolerance * white_dn)
        << "marker (" << row << ", " << col << ")";
    ++checked[black];
  }
  EXPECT_GT(checked[0], 10);
  EXPECT_GT(checked[1], 10);
}

TEST(RawRendererTest, GapsBetweenTheDiscsHoldOnlyTheBackground) {
  const Scene& s = TheScene();
  cv::Mat in_disc(s.image.size(), CV_8UC1, cv::Scalar(0));
  for (const Eye& eye : s.unit.eyes()) {
    const SubImage& sub = eye.sub_image;
    for (int y = 0; y < sub.window_size; ++y) {
      for (int x = 0; x < sub.window_size; ++x) {
        if (!sub.ContainsUpright(Eigen::Vector2d(x, y))) continue;
        const Eigen::Vector2d raw = sub.UprightToRaw(Eigen::Vector2d(x, y));
        in_disc.at<uint8_t>(static_cast<int>(raw.y()),
                            static_cast<int>(raw.x())) = 1;
      }
    }
  }
  const SensorChainConfig& sensor = s.renderer.config().sensor;
  const double background = ElectronsToDn(sensor.background_e, sensor);
  int gap_pixels = 0, wrong = 0, lit = 0;
  for (int r = 0; r < s.image.rows; ++r) {
    for (int c = 0; c < s.image.cols; ++c) {
      const double value = s.image.at<uint16_t>(r, c);
      if (in_disc.at<uint8_t>(r, c)) {
        lit += value > background;
      } else {
        ++gap_pixels;
        wrong += value != background;
      }
    }
  }
  EXPECT_GT(gap_pixels, s.image.rows * s.image.cols / 4);
  EXPECT_EQ(wrong, 0);
  // Every disc pixel gets light: the board, the paper or the surround.
  EXPECT_EQ(lit, cv::countNonZero(in_disc));
}

// The true projection of a grid corner is the saddle of the rendered
// (noise-free, blurred) image: OpenCV's corner refinement started 1 px
// away converges to it. The image is flat-fielded first (divided by the
// flat field above the background, as a pipeline would with
// images/flat_field.png), since the vignetting's slope alone biases
// cornerSubPix by a few hundredths of a pixel. Eyes of the centre and the
// first ring, corners beside a decodable marker, away from the disc's edge.
TEST(RawRendererTest, TrueCornerProjectionsAreTheImageSaddles) {
  const Scene& s = TheScene();
  constexpr double kEdgeClearancePx = 8.0;
  const cv::Mat flat = s.renderer.RenderFlatField(kSeed);
  const SensorChainConfig& sensor = s.renderer.config().sensor;
  const float background =
      static_cast<float>(ElectronsToDn(sensor.background_e, sensor));
  std::vector<double> errors;
  Eigen::Vector2d offset_sum = Eigen::Vector2d::Zero();
  for (const Eye& eye : s.unit.eyes()) {
    if (eye.ring > 1) continue;
    std::vector<cv::Point2f> starts, truths;
    for (const Observation& o : s.corners.decodable) {
      if (o.eye != eye.id) continue;
      if ((o.pixel - eye.sub_image.UprightCentre()).norm() >
          eye.sub_image.radius_px - kEdgeClearancePx) {
        continue;
      }
      const double angle = 2.39996 * static_cast<double>(truths.size());
      truths.emplace_back(o.pixel.x(), o.pixel.y());
      starts.emplace_back(o.pixel.x() + std::cos(angle),
                          o.pixel.y() + std::sin(angle));
    }
    if (truths.empty()) continue;
    cv::Mat upright, white;
    s.Upright(eye.id).convertTo(upright, CV_32F);
    s.Upright(flat, eye.id).convertTo(white, CV_32F);
    const cv::Mat flat_fielded =
        (upright - background) / cv::max(white - background, 1.0f);
    cv::cornerSubPix(
        flat_fielded, starts, cv::Size(6, 6), cv::Size(-1, -1),
        cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100,
                         1e-4));
    for (size_t i = 0; i < truths.size(); ++i) {
      const Eigen::Vector2d offset(starts[i].x - truths[i].x,
                                   starts[i].y - truths[i].y);
      errors.push_back(offset.norm());
      offset_sum += offset;
    }
  }
  ASSERT_GT(errors.size(), 200u);
  EXPECT_LT((offset_sum / errors.size()).norm(), kMaxMeanSaddleOffsetPx);
  const size_t good = std::count_if(errors.begin(), errors.end(), [](double e) {
    return e < kSaddleTolerancePx;
  });
  EXPECT_GE(good, kMinSaddleFraction * errors.size())
      << "median " << Median(errors) << " px, 90 % " << Percentile(errors, 0.9)
      << " px";
}

// Each decodable marker's 16 code cells, sampled in the upright sub-image
// where the true eye sees their centres, spell Board::MarkerCode: the
// sub-image is inverted the documented way.
TEST(RawRendererTest, CodesReadFromTheUprightSubImageAreTheBoards) {
  const Scene& s = TheScene();
  const double pitch = s.board.pitch_mm();
  const double black = s.renderer.config().black_reflectance;
  int read = 0;
  for (const Eye& eye : s.unit.eyes()) {
    const cv::Mat upright = s.Upright(eye.id);
    for (const auto& [row, col] : DecodableMarkers(s, eye.id)) {
      uint16_t code = 0;
      for (int cell_row = 0; cell_row < 4; ++cell_row) {
        for (int cell_col = 0; cell_col < 4; ++cell_col) {
          const Eigen::Vector2d p =
              s.Sees(eye.id, (col + (2.5 + cell_col) / 8.0) * pitch,
                     (row + 1 - (2.5 + cell_row) / 8.0) * pitch);
          const double threshold = 0.5 * (s.ExpectedDn(eye.id, p, 1.0) +
                                          s.ExpectedDn(eye.id, p, black));
          const int x = static_cast<int>(std::lround(p.x()));
          const int y = static_cast<int>(std::lround(p.y()));
          code = static_cast<uint16_t>(code << 1) |
                 (upright.at<uint16_t>(y, x) > threshold ? 1 : 0);
        }
      }
      EXPECT_EQ(code, s.board.MarkerCode(row, col))
          << "eye " << eye.id << ", marker (" << row << ", " << col << ")";
      ++read;
    }
  }
  EXPECT_GT(read, 100);
}

TEST(RawRendererTest, CornerTruthIsInsideTheDiscsAndDecodableIsASubset) {
  const Scene& s = TheScene();
  ASSERT_FALSE(s.corners.decodable.empty());
  EXPECT_LT(s.corners.decodable.size(), s.corners.visible.size());
  for (const Observation& o : s.corners.visible) {
    EXPECT_TRUE(s.unit.eye(o.eye).sub_image.ContainsUpright(o.pixel));
  }
  for (const Observation& o : s.corners.decodable) {
    const bool listed =
        std::any_of(s.corners.visible.begin(), s.corners.visible.end(),
                    [&](const Observation& v) {
                      return v.eye == o.eye && v.grid_row == o.grid_row &&
                             v.grid_col == o.grid_col && v.pixel == o.pixel;
                    });
    EXPECT_TRUE(listed);
  }
}

TEST(RawRendererTest, SameSeedSameImageOtherSeedOtherNoise) {
  const Scene& s = TheScene();
  RenderConfig config;  // with noise
  config.sensor.bit_depth = 16;
  const RawRenderer noisy(s.unit, s.board, s.warp, config);
  const cv::Mat a = noisy.RenderExposure(s.rig_from_board, kSeed);
  const cv::Mat b = noisy.RenderExposure(s.rig_from_board, kSeed);
  const cv::Mat c = noisy.RenderExposure(s.rig_from_board, kSeed + 1);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
  EXPECT_GT(cv::countNonZero(a != c), static_cast<int>(a.total() / 4));
}

// 8 and 16 bits: the same electrons, quantised with each depth's gain.
TEST(RawRendererTest, EightAndSixteenBitImagesAgree) {
  const Scene& s = TheScene();
  RenderConfig config = NoiseFree16Bit();
  config.sensor.bit_depth = 8;
  const RawRenderer eight(s.unit, s.board, s.warp, config);
  const cv::Mat image8 = eight.RenderExposure(s.rig_from_board, kSeed);
  ASSERT_EQ(image8.type(), CV_8UC1);
  const double gain8 = config.sensor.EffectiveGain();
  const double gain16 = s.renderer.config().sensor.EffectiveGain();
  cv::Mat e8, e16;
  image8.convertTo(e8, CV_64F, gain8);
  s.image.convertTo(e16, CV_64F, gain16);
  cv::Mat difference = cv::abs(e8 - e16);
  double worst = 0.0;
  cv::minMaxLoc(difference, nullptr, &worst);
  EXPECT_LE(worst, 0.5 * gain8 + 0.5 * gain16 + 1e-6);
}

TEST(RawRendererTest, FlatFieldIsWhiteWithVignettingInsideTheDiscs) {
  const Scene& s = TheScene();
  const cv::Mat flat = s.renderer.RenderFlatField(kSeed);
  const SensorChainConfig& sensor = s.renderer.config().sensor;
  for (const Eye& eye : s.unit.eyes()) {
    const SubImage& sub = eye.sub_image;
    const Eigen::Vector2d centre = sub.UprightCentre();
    const Eigen::Vector2d edge = centre + Eigen::Vector2d(sub.radius_px - 1, 0);
    for (const Eigen::Vector2d& p : {centre, edge}) {
      const Eigen::Vector2d raw = sub.UprightToRaw(p.array().round().matrix());
      const double value = flat.at<uint16_t>(static_cast<int>(raw.y()),
                                             static_cast<int>(raw.x()));
      const double expected =
          s.ExpectedDn(eye.id, p.array().round().matrix(), 1.0);
      EXPECT_NEAR(value, expected, kFlatFieldTolerance * expected) << eye.id;
    }
  }
  EXPECT_EQ(flat.at<uint16_t>(0, 0),
            ElectronsToDn(sensor.background_e, sensor));
}

}  // namespace
}  // namespace omma
