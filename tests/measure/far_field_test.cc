// Far-field tracks from the shipped far-field scene (a textured sphere
// 5 km away) rendered through the small true unit: every matched view
// must land where the true unit sees its track's scene point, whatever the
// calibration that predicted it.
#include "measure/far_field.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "datasets-synthetic/raw_renderer.h"
#include "datasets-synthetic/scene.h"
#include "datasets-synthetic/scene_renderer.h"
#include "model/file_io.h"
#include "model/statistics.h"
#include "spot_test_util.h"

namespace omma {
namespace {

// Bounds on a view's distance from the true unit's pixel of its track's
// direction (px): the fit's sigma is about 0.01 px per coordinate.
constexpr double kMaxMedianViewErrorPx = 0.03;
constexpr double kMaxP99ViewErrorPx = 0.12;
// The stated sigmas against the errors: RMS of error / (sqrt(2) sigma)
// per coordinate (1 when they are honest).
constexpr double kMinSigmaRatio = 0.5;
constexpr double kMaxSigmaRatio = 2.0;
// What a pair's tracks share: measured 0.0034 px per pair (0.0039 px without
// the flat field) where their noise alone would leave 0.0021 px (the solve
// treats it as noise; docs/calibration.md).
constexpr double kMaxPairBiasPx = 0.006;
// Most neighbours inside the disc find their match.
constexpr double kMinMatchedShare = 0.9;
// The perturbed calibration: rotations of this size (deg) about random
// axes, focal lengths scaled by up to this share.
constexpr double kPerturbationDeg = 0.03;
constexpr double kFocalPerturbation = 0.002;

struct Rendered {
  CameraUnit truth;
  cv::Mat raw;
  cv::Mat flat;
};

const Rendered& FarFieldImage() {
  static const Rendered* rendered = [] {
    auto* r = new Rendered;
    const SyntheticConfig config =
        ReadSyntheticConfig(std::string(OMMA_CONFIG_DIR) + "/small.json");
    r->truth = testing::SmallTrueUnit();
    const Scene scene =
        ReadScene(std::string(OMMA_SCENES_DIR) + "/extra/far-field.json");
    const RenderedScene image =
        SceneRenderer(r->truth, scene, config.render)
            .Render(SceneNoiseSeed(3), FlatFieldNoiseSeed(3));
    r->raw = image.raw;
    r->flat = image.flat;
    return r;
  }();
  return *rendered;
}

// The shipped scene's sphere: 5 km about the rig origin.
constexpr double kSkyRadiusMm = 5e6;

// Where the true unit sees, in view v's eye, the scene point that the
// track's first view sees (its ray met with the sphere).
std::optional<Eigen::Vector2d> TruePixel(const CameraUnit& truth,
                                         const FarFieldTrack& track,
                                         const FarFieldView& v) {
  const Eye& a = truth.eye(track.views[0].eye);
  const std::optional<Eigen::Vector3d> ray =
      a.intrinsics.Unproject(track.views[0].pixel);
  if (!ray) return std::nullopt;
  const Pose rig_from_a = a.eye_from_rig.Inverse();
  const Eigen::Vector3d c = rig_from_a.translation();
  const Eigen::Vector3d d = rig_from_a.RotationMatrix() * *ray;
  const double b = c.dot(d);
  const double t =
      -b + std::sqrt(b * b - (c.squaredNorm() - kSkyRadiusMm * kSkyRadiusMm));
  const Eye& eye = truth.eye(v.eye);
  return eye.intrinsics.Project(eye.eye_from_rig * (c + t * d));
}

struct ViewErrors {
  std::vector<double> norms;
  double sigma_ratio = 0.0;
  // RMS over the pairs (a, b) of the mean error of b's views: what does
  // not average out over a pair's tracks, beside what would.
  double pair_bias_px = 0.0;
  double pair_bias_from_noise_px = 0.0;
};

ViewErrors ErrorsAgainstTruth(const CameraUnit& truth,
                              const std::vector<FarFieldTrack>& tracks) {
  ViewErrors out;
  double squares = 0.0;
  std::map<std::pair<int, int>, std::vector<Eigen::Vector2d>> per_pair;
  for (const FarFieldTrack& t : tracks) {
    for (size_t i = 1; i < t.views.size(); ++i) {
      const std::optional<Eigen::Vector2d> p = TruePixel(truth, t, t.views[i]);
      if (!p) continue;
      const Eigen::Vector2d e = t.views[i].pixel - *p;
      out.norms.push_back(e.norm());
      per_pair[{t.views[0].eye, t.views[i].eye}].push_back(e);
      const double sigma = std::hypot(t.views[0].sigma_px, t.views[i].sigma_px);
      squares += e.squaredNorm() / (sigma * sigma);
    }
  }
  out.sigma_ratio = std::sqrt(squares / (2.0 * out.norms.size()));
  double bias = 0.0, noise = 0.0;
  for (const auto& [pair, errors] : per_pair) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& e : errors) mean += e;
    mean /= static_cast<double>(errors.size());
    double scatter = 0.0;
    for (const Eigen::Vector2d& e : errors) scatter += (e - mean).squaredNorm();
    bias += mean.squaredNorm();
    noise += scatter / (errors.size() - 1.0) / errors.size();
  }
  out.pair_bias_px = std::sqrt(bias / per_pair.size());
  out.pair_bias_from_noise_px = std::sqrt(noise / per_pair.size());
  return out;
}

void ExpectTrueMatches(const Calibration& calibration, const char* what,
                       bool with_flat = true) {
  const Rendered& r = FarFieldImage();
  FarFieldOptions options;
  options.threads = 2;
  FarFieldStats stats;
  const std::vector<FarFieldTrack> tracks = MatchFarField(
      calibration, r.raw, "far.png", with_flat ? r.flat : cv::Mat(),
      with_flat ? "far.flat.png" : "", options, &stats);
  const ViewErrors e = ErrorsAgainstTruth(r.truth, tracks);
  ASSERT_GT(e.norms.size(), 1000u);
  const double median = Median(e.norms);
  const double p99 = Percentile(e.norms, 0.99);
  std::printf(
      "%s: %d tracks, %d of %d candidates matched; error median %.4f px, "
      "p99 %.4f px; error / stated sigma %.2f; pairs' mean error %.4f px "
      "(%.4f px from the noise)\n",
      what, stats.tracks, stats.matched, stats.candidates, median, p99,
      e.sigma_ratio, e.pair_bias_px, e.pair_bias_from_noise_px);
  EXPECT_GE(stats.matched, kMinMatchedShare * stats.candidates);
  EXPECT_LT(median, kMaxMedianViewErrorPx);
  EXPECT_LT(p99, kMaxP99ViewErrorPx);
  EXPECT_GT(e.sigma_ratio, kMinSigmaRatio);
  EXPECT_LT(e.sigma_ratio, kMaxSigmaRatio);
  EXPECT_LT(e.pair_bias_px, kMaxPairBiasPx);
}

TEST(FarFieldTest, MatchesLandWhereTheTrueUnitSeesTheirPoint) {
  ExpectTrueMatches(CalibrationFromUnit(FarFieldImage().truth, "truth"),
                    "true calibration");
}

// The calibration only predicts where to look: a perturbed one (0.8 px
// off at the disc) finds the same matches.
TEST(FarFieldTest, APerturbedCalibrationFindsTheSameMatches) {
  CameraUnit unit = FarFieldImage().truth;
  uint32_t state = 12345;
  const auto uniform = [&state] {
    state = state * 1664525u + 1013904223u;
    return (state >> 8) / 16777216.0 * 2.0 - 1.0;
  };
  for (int id = 1; id <= unit.EyeCount(); ++id) {
    Eye& eye = unit.mutable_eye(id);
    const Eigen::Vector3d axis =
        Eigen::Vector3d(uniform(), uniform(), uniform()).normalized();
    const Eigen::Matrix3d turn =
        Eigen::AngleAxisd(kPerturbationDeg * M_PI / 180.0, axis)
            .toRotationMatrix();
    eye.eye_from_rig = Pose(turn * eye.eye_from_rig.RotationMatrix(),
                            eye.eye_from_rig.translation());
    std::vector<double> p(eye.intrinsics.parameters().begin(),
                          eye.intrinsics.parameters().end());
    const double scale = 1.0 + kFocalPerturbation * uniform();
    p[0] *= scale;
    p[1] *= scale;
    eye.intrinsics = EyeIntrinsics(eye.intrinsics.model(), p);
  }
  ExpectTrueMatches(CalibrationFromUnit(unit, "perturbed"),
                    "perturbed calibration");
}

// Without the flat field the gain's slope across each window takes up the
// vignetting (with a gain alone the median error was 0.086 px).
TEST(FarFieldTest, WithoutTheFlatFieldTheMatchesHoldToo) {
  ExpectTrueMatches(CalibrationFromUnit(FarFieldImage().truth, "truth"),
                    "true calibration, no flat field", /*with_flat=*/false);
}

TEST(FarFieldTest, AnImageOfAnotherSizeIsAnErrorNamingIt) {
  const cv::Mat small(100, 120, CV_8UC1, cv::Scalar(0));
  try {
    MatchFarField(CalibrationFromUnit(FarFieldImage().truth, "truth"), small,
                  "sky.png", cv::Mat(), "", FarFieldOptions());
    FAIL() << "expected an error";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("sky.png"), std::string::npos)
        << e.what();
  }
  FarFieldOptions bad;
  bad.search_px = 0;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace omma
