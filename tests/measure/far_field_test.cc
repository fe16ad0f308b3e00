// Far-field tracks from the shipped far-field scene (a textured sphere
// 5 km away) rendered through the small true unit: every matched view
// must land where the true unit sees its track's direction, whatever the
// calibration that predicted it.
#include "measure/far_field.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

// Where the true unit sees, in view v's eye, the direction of the
// track's first view.
std::optional<Eigen::Vector2d> TruePixel(const CameraUnit& truth,
                                         const FarFieldTrack& track,
                                         const FarFieldView& v) {
  const Eye& a = truth.eye(track.views[0].eye);
  const Eye& b = truth.eye(v.eye);
  const std::optional<Eigen::Vector3d> ray =
      a.intrinsics.Unproject(track.views[0].pixel);
  if (!ray) return std::nullopt;
  return b.intrinsics.Project(b.eye_from_rig.RotationMatrix() *
                              a.eye_from_rig.RotationMatrix().transpose() *
                              *ray);
}

struct ViewErrors {
  std::vector<double> norms;
  double sigma_ratio = 0.0;
};

ViewErrors ErrorsAgainstTruth(const CameraUnit& truth,
                              const std::vector<FarFieldTrack>& tracks) {
  ViewErrors out;
  double squares = 0.0;
  for (const FarFieldTrack& t : tracks) {
    for (size_t i = 1; i < t.views.size(); ++i) {
      const std::optional<Eigen::Vector2d> p = TruePixel(truth, t, t.views[i]);
      if (!p) continue;
      const Eigen::Vector2d e = t.views[i].pixel - *p;
      out.norms.push_back(e.norm());
      const double sigma = std::hypot(t.views[0].sigma_px, t.views[i].sigma_px);
      squares += e.squaredNorm() / (sigma * sigma);
    }
  }
  out.sigma_ratio = std::sqrt(squares / (2.0 * out.norms.size()));
  return out;
}

double Percentile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  return values[static_cast<size_t>(q * (values.size() - 1))];
}

void ExpectTrueMatches(const Calibration& calibration, const char* what) {
  const Rendered& r = FarFieldImage();
  FarFieldOptions options;
  options.threads = 2;
  FarFieldStats stats;
  const std::vector<FarFieldTrack> tracks = MatchFarField(
      calibration, r.raw, "far.png", r.flat, "far.flat.png", options, &stats);
  const ViewErrors e = ErrorsAgainstTruth(r.truth, tracks);
  ASSERT_GT(e.norms.size(), 1000u);
  const double median = Median(e.norms);
  const double p99 = Percentile(e.norms, 0.99);
  std::printf(
      "%s: %d tracks, %d of %d candidates matched; error median %.4f px, "
      "p99 %.4f px; error / stated sigma %.2f\n",
      what, stats.tracks, stats.matched, stats.candidates, median, p99,
      e.sigma_ratio);
  EXPECT_GE(stats.matched, kMinMatchedShare * stats.candidates);
  EXPECT_LT(median, kMaxMedianViewErrorPx);
  EXPECT_LT(p99, kMaxP99ViewErrorPx);
  EXPECT_GT(e.sigma_ratio, kMinSigmaRatio);
  EXPECT_LT(e.sigma_ratio, kMaxSigmaRatio);
}

TEST(FarFieldTest, MatchesLandWhereTheTrueUnitSeesTheirDirection) {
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
