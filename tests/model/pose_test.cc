#include "model/pose.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "model/file_io.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

// Poses here move points ~100 mm; double rounding over a few products.
constexpr double kPointTolerance = 1e-11;     // mm
constexpr double kRotationTolerance = 1e-12;  // rad
constexpr double kMatrixTolerance = 1e-14;
// Near 0 and near pi the angle must keep its relative (resp. absolute)
// precision: acos(w) would lose ~8 digits here.
constexpr double kSmallAngleRelativeTolerance = 1e-12;
constexpr double kNearPiTolerance = 1e-12;  // rad, 0.1 % of the 1e-9 gap

Eigen::Vector3d RandomUnitVector(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
}

Pose RandomPose(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-100.0, 100.0);
  const Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng),
                             normal(rng));
  return Pose(q, Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)));
}

Eigen::Vector3d RandomPoint(std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(-500.0, 500.0);
  return {uniform(rng), uniform(rng), uniform(rng)};
}

TEST(PoseTest, IdentityLeavesPointsAlone) {
  std::mt19937 rng(1);
  const Eigen::Vector3d x = RandomPoint(rng);
  EXPECT_EQ(Pose::Identity() * x, x);
  EXPECT_EQ(Pose() * x, x);
}

TEST(PoseTest, ComposeApplyAndInverseAreConsistent) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 200; ++trial) {
    const Pose c_from_b = RandomPose(rng);
    const Pose b_from_a = RandomPose(rng);
    const Pose d_from_c = RandomPose(rng);
    const Eigen::Vector3d x_in_a = RandomPoint(rng);
    // (c_from_b * b_from_a) * x == c_from_b * (b_from_a * x).
    EXPECT_LT(((c_from_b * b_from_a) * x_in_a - c_from_b * (b_from_a * x_in_a))
                  .norm(),
              kPointTolerance);
    // Associativity.
    EXPECT_LT((((d_from_c * c_from_b) * b_from_a) * x_in_a -
               (d_from_c * (c_from_b * b_from_a)) * x_in_a)
                  .norm(),
              kPointTolerance);
    // Inverse undoes the pose, on both sides.
    EXPECT_LT((b_from_a.Inverse() * (b_from_a * x_in_a) - x_in_a).norm(),
              kPointTolerance);
    const PoseDifference left =
        ComparePoses(Pose::Identity(), b_from_a.Inverse() * b_from_a);
    const PoseDifference right =
        ComparePoses(Pose::Identity(), b_from_a * b_from_a.Inverse());
    EXPECT_LT(left.rotation_rad, kRotationTolerance);
    EXPECT_LT(left.translation_mm, kPointTolerance);
    EXPECT_LT(right.rotation_rad, kRotationTolerance);
    EXPECT_LT(right.translation_mm, kPointTolerance);
    // (c_from_b * b_from_a)^-1 == b_from_a^-1 * c_from_b^-1.
    const PoseDifference reversed =
        ComparePoses((c_from_b * b_from_a).Inverse(),
                     b_from_a.Inverse() * c_from_b.Inverse());
    EXPECT_LT(reversed.rotation_rad, kRotationTolerance);
    EXPECT_LT(reversed.translation_mm, kPointTolerance);
    // The centre: where frame b's origin is in frame a.
    EXPECT_LT((b_from_a.InverseTranslation() - b_from_a.Inverse().translation())
                  .norm(),
              kPointTolerance);
    EXPECT_LT((b_from_a * b_from_a.InverseTranslation()).norm(),
              kPointTolerance);
    // The matrix form agrees with the quaternion form.
    EXPECT_LT((b_from_a.RotationMatrix() * x_in_a + b_from_a.translation() -
               b_from_a * x_in_a)
                  .norm(),
              kPointTolerance);
  }
}

TEST(PoseTest, MatrixConstructorMatchesQuaternion) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose pose = RandomPose(rng);
    const Pose from_matrix(pose.RotationMatrix(), pose.translation());
    EXPECT_LT(ComparePoses(pose, from_matrix).rotation_rad, kRotationTolerance);
    EXPECT_NEAR(from_matrix.rotation().norm(), 1.0, 1e-15);
  }
}

TEST(PoseTest, ConstructorNormalisesTheQuaternion) {
  const Pose pose(Eigen::Quaterniond(2.0, 0.0, 0.0, 2.0),
                  Eigen::Vector3d::Zero());
  EXPECT_NEAR(pose.rotation().norm(), 1.0, 1e-15);
  // 90 degrees about z.
  EXPECT_LT((pose * Eigen::Vector3d(1, 0, 0) - Eigen::Vector3d(0, 1, 0)).norm(),
            kPointTolerance);
}

TEST(PoseTest, RotationVectorRoundTrips) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> angle(1e-6, M_PI - 1e-6);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector3d axis = RandomUnitVector(rng);
    const Eigen::Vector3d rotation_vector = angle(rng) * axis;
    const Pose pose =
        Pose::FromRotationVector(rotation_vector, Eigen::Vector3d(1, 2, 3));
    EXPECT_LT((pose.RotationVector() - rotation_vector).norm(),
              kRotationTolerance);
    EXPECT_NEAR(RotationAngle(pose.rotation()), rotation_vector.norm(),
                kRotationTolerance);
    const Eigen::Matrix3d expected =
        Eigen::AngleAxisd(rotation_vector.norm(), axis).toRotationMatrix();
    EXPECT_LT((pose.RotationMatrix() - expected).cwiseAbs().maxCoeff(),
              kMatrixTolerance);
    EXPECT_EQ(pose.translation(), Eigen::Vector3d(1, 2, 3));
  }
}

TEST(PoseTest, RotationVectorIsTheSameForBothQuaternionSigns) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose pose = RandomPose(rng);
    Eigen::Quaterniond negated = pose.rotation();
    negated.coeffs() *= -1.0;
    const Pose same(negated, pose.translation());
    EXPECT_LT((same.RotationVector() - pose.RotationVector()).norm(),
              kRotationTolerance);
    EXPECT_NEAR(RotationAngle(negated), RotationAngle(pose.rotation()),
                kRotationTolerance);
    EXPECT_LE(pose.RotationVector().norm(), M_PI);
  }
}

TEST(PoseTest, NearIdentityRotationsKeepTheirPrecision) {
  std::mt19937 rng(6);
  for (double angle : {1e-9, 3e-11, 1e-13}) {
    SCOPED_TRACE("angle " + std::to_string(angle));
    const Eigen::Vector3d axis = RandomUnitVector(rng);
    const Pose pose =
        Pose::FromRotationVector(angle * axis, Eigen::Vector3d::Zero());
    EXPECT_NEAR(RotationAngle(pose.rotation()), angle,
                kSmallAngleRelativeTolerance * angle);
    EXPECT_LT((pose.RotationVector() - angle * axis).norm(),
              kSmallAngleRelativeTolerance * angle);
    // To first order the rotation moves x by (angle axis) x x.
    const Eigen::Vector3d x(100.0, -40.0, 250.0);
    const Eigen::Vector3d moved = pose * x - x;
    // Second-order terms are ~angle^2 |x|; the rest is rounding of x.
    constexpr double kRoundingOfXMm = 1e-13;
    EXPECT_LT((moved - (angle * axis).cross(x)).norm(),
              1e-6 * angle * x.norm() + kRoundingOfXMm);
  }
}

TEST(PoseTest, NearPiRotationsKeepTheirPrecision) {
  std::mt19937 rng(7);
  constexpr double kGap = 1e-9;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d axis = RandomUnitVector(rng);
    const Pose pose =
        Pose::FromRotationVector((M_PI - kGap) * axis, Eigen::Vector3d::Zero());
    EXPECT_NEAR(RotationAngle(pose.rotation()), M_PI - kGap, kNearPiTolerance);
    EXPECT_LT((pose.RotationVector() - (M_PI - kGap) * axis).norm(),
              kNearPiTolerance);
    // Just past pi the short way round is the opposite axis.
    const Pose past =
        Pose::FromRotationVector((M_PI + kGap) * axis, Eigen::Vector3d::Zero());
    EXPECT_NEAR(RotationAngle(past.rotation()), M_PI - kGap, kNearPiTolerance);
    EXPECT_LT((past.RotationVector() + (M_PI - kGap) * axis).norm(),
              kNearPiTolerance);
    const Eigen::Matrix3d expected =
        Eigen::AngleAxisd(M_PI - kGap, axis).toRotationMatrix();
    EXPECT_LT((pose.RotationMatrix() - expected).cwiseAbs().maxCoeff(),
              kMatrixTolerance);
  }
  // Exactly pi: a half turn about z.
  const Pose half_turn =
      Pose::FromRotationVector({0.0, 0.0, M_PI}, Eigen::Vector3d::Zero());
  EXPECT_NEAR(RotationAngle(half_turn.rotation()), M_PI, kNearPiTolerance);
  EXPECT_NEAR(std::abs(half_turn.RotationVector().z()), M_PI, kNearPiTolerance);
}

TEST(PoseTest, TemplatedFunctionsAgreeWithPose) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 200; ++trial) {
    const Pose pose = RandomPose(rng);
    const Eigen::Vector3d x = RandomPoint(rng);
    double q[4];
    double t[3];
    pose.ToArrays(q, t);
    EXPECT_EQ(q[0], pose.rotation().w());
    EXPECT_EQ(q[1], pose.rotation().x());
    double rotated[3];
    QuaternionRotatePoint(q, x.data(), rotated);
    EXPECT_LT((Eigen::Vector3d(rotated[0], rotated[1], rotated[2]) -
               pose.rotation() * x)
                  .norm(),
              kPointTolerance);
    double transformed[3];
    TransformPoint(q, t, x.data(), transformed);
    EXPECT_LT((Eigen::Vector3d(transformed[0], transformed[1], transformed[2]) -
               pose * x)
                  .norm(),
              kPointTolerance);
    const Pose back = Pose::FromArrays(q, t);
    EXPECT_LT(ComparePoses(pose, back).rotation_rad, kRotationTolerance);
    EXPECT_EQ(back.translation(), pose.translation());
  }
}

TEST(PoseTest, ComparePosesMeasuresTheRelativePose) {
  std::mt19937 rng(9);
  const Eigen::Vector3d axis = RandomUnitVector(rng);
  const Pose delta =
      Pose::FromRotationVector(0.01 * axis, Eigen::Vector3d(1.0, 2.0, 2.0));
  for (int trial = 0; trial < 20; ++trial) {
    const Pose expected = RandomPose(rng);
    const Pose actual = expected * delta;
    const PoseDifference d = ComparePoses(expected, actual);
    EXPECT_NEAR(d.rotation_rad, 0.01, kRotationTolerance);
    EXPECT_NEAR(d.translation_mm, 3.0, kPointTolerance);
    const PoseDifference reverse = ComparePoses(actual, expected);
    EXPECT_NEAR(reverse.rotation_rad, 0.01, kRotationTolerance);
    EXPECT_NEAR(reverse.translation_mm, 3.0, kPointTolerance);
    const PoseDifference none = ComparePoses(expected, expected);
    EXPECT_LT(none.rotation_rad, kRotationTolerance);
    EXPECT_LT(none.translation_mm, kPointTolerance);
  }
}

TEST(PoseTest, JsonRoundTripsThroughText) {
  std::mt19937 rng(10);
  for (int trial = 0; trial < 100; ++trial) {
    const Pose pose = RandomPose(rng);
    const nlohmann::json json = nlohmann::json::parse(PoseToJson(pose).dump(2));
    ASSERT_TRUE(json.contains("quaternion_wxyz"));
    ASSERT_TRUE(json.contains("translation_mm"));
    EXPECT_EQ(json["quaternion_wxyz"][0].get<double>(), pose.rotation().w());
    const Pose back = PoseFromJson(JsonNode::Root(json, "pose.json"));
    EXPECT_LT(ComparePoses(pose, back).rotation_rad, kRotationTolerance);
    EXPECT_EQ(back.translation(), pose.translation());
  }
}

// A pose that is saved and loaded must be the same pose, bit for bit, so a
// reloaded calibration reproduces its results exactly.
TEST(PoseTest, JsonRoundTripIsBitExact) {
  std::mt19937 rng(11);
  int changed = 0;
  std::string first_change;
  for (int trial = 0; trial < 100; ++trial) {
    const Pose pose = RandomPose(rng);
    const nlohmann::json json = nlohmann::json::parse(PoseToJson(pose).dump());
    const Pose back = PoseFromJson(JsonNode::Root(json, "pose.json"));
    if (back.rotation().coeffs() != pose.rotation().coeffs() ||
        back.translation() != pose.translation()) {
      if (changed++ == 0)
        first_change =
            PoseToJson(pose).dump() + " -> " + PoseToJson(back).dump();
    }
  }
  EXPECT_EQ(changed, 0) << "of 100 poses; first: " << first_change;
}

TEST(PoseTest, NonUnitQuaternionIsRejectedNamingTheKey) {
  const nlohmann::json json = {{"quaternion_wxyz", {1.0, 0.1, 0.0, 0.0}},
                               {"translation_mm", {0.0, 0.0, 0.0}}};
  const JsonNode node(json, "rig.json", "exposures[2].rig_from_board");
  try {
    PoseFromJson(node);
    FAIL() << "expected a FormatError";
  } catch (const FormatError& e) {
    const std::string message = e.what();
    EXPECT_TRUE(Contains(
        message, "rig.json: exposures[2].rig_from_board.quaternion_wxyz: "))
        << message;
    EXPECT_TRUE(Contains(message, "unit quaternion")) << message;
  }
  // Within the documented 1e-6 it is accepted (and normalised).
  const nlohmann::json nearly = {
      {"quaternion_wxyz", {1.0 + 5e-7, 0.0, 0.0, 0.0}},
      {"translation_mm", {0.0, 0.0, 0.0}}};
  EXPECT_NEAR(PoseFromJson(JsonNode::Root(nearly, "p.json")).rotation().norm(),
              1.0, 1e-15);
}

TEST(PoseTest, MalformedPoseJsonNamesTheKey) {
  const nlohmann::json short_quaternion = {{"quaternion_wxyz", {1.0, 0.0, 0.0}},
                                           {"translation_mm", {0, 0, 0}}};
  const nlohmann::json missing_translation = {
      {"quaternion_wxyz", {1.0, 0.0, 0.0, 0.0}}};
  const nlohmann::json text_translation = {
      {"quaternion_wxyz", {1.0, 0.0, 0.0, 0.0}},
      {"translation_mm", {0, "one", 0}}};
  const struct {
    const nlohmann::json* json;
    std::string key;
  } cases[] = {{&short_quaternion, "pose.json: quaternion_wxyz: "},
               {&missing_translation, "pose.json: translation_mm: "},
               {&text_translation, "pose.json: translation_mm[1]: "}};
  for (const auto& c : cases) {
    try {
      PoseFromJson(JsonNode::Root(*c.json, "pose.json"));
      ADD_FAILURE() << "no error for " << c.json->dump();
    } catch (const FormatError& e) {
      EXPECT_TRUE(Contains(e.what(), c.key)) << e.what();
    }
  }
}

}  // namespace
}  // namespace omma
