#include "datasets-synthetic/unit_generator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/datasets-synthetic/test_configs.h"

namespace omma {
namespace {

// With n samples the sample standard deviation of a Gaussian has relative
// standard error about 1/sqrt(2n); these bounds allow about 3.5 of those
// for the 127-eye unit (n >= 127 samples per quantity).
constexpr double kSpreadRelativeTolerance = 0.25;

double RootMeanSquare(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v * v;
  return std::sqrt(sum / values.size());
}

TEST(UnitGeneratorTest, SameSeedSameUnitOtherSeedOtherUnit) {
  SyntheticConfig config = testing::SmallConfig();
  const GeneratedUnit a = GenerateTrueUnit(config);
  const GeneratedUnit b = GenerateTrueUnit(config);
  config.seed += 1;
  const GeneratedUnit c = GenerateTrueUnit(config);
  EXPECT_EQ(CameraUnitToJson(a.unit), CameraUnitToJson(b.unit));
  EXPECT_NE(CameraUnitToJson(a.unit), CameraUnitToJson(c.unit));
}

TEST(UnitGeneratorTest, ChangingTheNoiseDoesNotChangeTheUnit) {
  SyntheticConfig config = testing::SmallConfig();
  const GeneratedUnit a = GenerateTrueUnit(config);
  config.observations.noise_px = 1.0;
  EXPECT_EQ(CameraUnitToJson(a.unit),
            CameraUnitToJson(GenerateTrueUnit(config).unit));
}

TEST(UnitGeneratorTest, SpreadsMatchTheConfig) {
  const SyntheticConfig config = testing::PaperDefaultConfig();
  const GeneratedUnit generated = GenerateTrueUnit(config);
  const ShellLayout layout = generated.unit.Layout();
  std::vector<double> position, tilt, roll, focal, principal;
  for (const Eye& eye : generated.unit.eyes()) {
    const NominalEye& nominal = layout.Eye(eye.id);
    const Pose rig_from_eye = eye.eye_from_rig.Inverse();
    const Eigen::Vector3d offset =
        rig_from_eye.translation() - nominal.position_mm;
    for (int i = 0; i < 3; ++i) position.push_back(offset[i]);
    // The perturbation in the nominal eye frame: tilt moves the axis, roll
    // turns about it.
    const Eigen::Quaterniond delta =
        nominal.eye_from_rig.rotation() * rig_from_eye.rotation();
    const Eigen::Vector3d axis = delta * Eigen::Vector3d::UnitZ();
    tilt.push_back(std::asin(axis.x()));
    tilt.push_back(std::asin(axis.y()));
    roll.push_back(Pose(delta, Eigen::Vector3d::Zero()).RotationVector().z());
    focal.push_back(eye.intrinsics.fx() / config.intrinsics.focal_px - 1.0);
    const Eigen::Vector2d centre = nominal.sub_image.UprightCentre();
    principal.push_back(eye.intrinsics.cx() - centre.x());
    principal.push_back(eye.intrinsics.cy() - centre.y());
  }
  const auto expect_spread = [](const std::vector<double>& v, double sigma,
                                const char* what) {
    EXPECT_NEAR(RootMeanSquare(v) / sigma, 1.0, kSpreadRelativeTolerance)
        << what;
  };
  const ManufacturingSpread& m = config.manufacturing;
  expect_spread(position, m.position_sigma_mm, "position");
  expect_spread(tilt, DegToRad(m.axis_tilt_sigma_deg), "axis tilt");
  expect_spread(roll, DegToRad(m.roll_sigma_deg), "roll");
  expect_spread(focal, config.intrinsics.focal_sigma_rel, "focal");
  expect_spread(principal, config.intrinsics.principal_point_sigma_px,
                "principal point");
}

// The true eyes' lens model carries exactly the terms asked for, and the
// other draws do not depend on them.
TEST(UnitGeneratorTest, RicherTrueLensModelsOnlyWhenAskedFor) {
  SyntheticConfig config = testing::SmallConfig();
  const GeneratedUnit plain = GenerateTrueUnit(config);
  for (const Eye& eye : plain.unit.eyes()) {
    EXPECT_STREQ(eye.intrinsics.model().name(), "opencv5");
  }
  config.realism.rational_sigma = 0.5;
  const GeneratedUnit rational = GenerateTrueUnit(config);
  config.realism.thin_prism_sigma = 1e-3;
  const GeneratedUnit prism = GenerateTrueUnit(config);
  for (const Eye& eye : plain.unit.eyes()) {
    const EyeIntrinsics& r = rational.unit.eye(eye.id).intrinsics;
    const EyeIntrinsics& p = prism.unit.eye(eye.id).intrinsics;
    EXPECT_STREQ(r.model().name(), "opencv8");
    EXPECT_STREQ(p.model().name(), "opencv12");
    for (int k = 0; k < OpenCv5Lens::kParameterCount; ++k) {
      EXPECT_EQ(r.parameters()[k], eye.intrinsics.parameters()[k]);
      EXPECT_EQ(p.parameters()[k], eye.intrinsics.parameters()[k]);
    }
    EXPECT_NE(r.parameters()[kK4], 0.0);
    EXPECT_EQ(p.parameters()[kK4], r.parameters()[kK4]);
    EXPECT_NE(p.parameters()[kS1], 0.0);
  }
}

}  // namespace
}  // namespace omma
