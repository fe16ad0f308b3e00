#include "model/camera_unit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "model/file_io.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

constexpr double kFocalPx = 1550.0;
constexpr double kGeometryTolerance = 1e-9;  // mm and px
constexpr double kAngleToleranceDeg = 1e-9;

CameraUnit PaperUnit() {
  return CameraUnit::Nominal(ShellConfig{}, SensorConfig{}, kFocalPx);
}

TEST(CameraUnitTest, NominalUnitMatchesTheLayout) {
  const CameraUnit unit = PaperUnit();
  const ShellLayout layout = unit.Layout();
  ASSERT_EQ(unit.EyeCount(), 127);
  for (const NominalEye& nominal : layout.Eyes()) {
    SCOPED_TRACE("eye " + std::to_string(nominal.id));
    const Eye& eye = unit.eye(nominal.id);
    EXPECT_EQ(eye.id, nominal.id);
    EXPECT_EQ(eye.ring, nominal.ring);
    EXPECT_EQ(eye.intrinsics.fx(), kFocalPx);
    EXPECT_EQ(eye.intrinsics.fy(), kFocalPx);
    EXPECT_FALSE(eye.intrinsics.HasUnmodelledTerms());
    for (int i = kK1; i <= kK3; ++i) {
      EXPECT_EQ(eye.intrinsics.parameters()[i], 0.0);
    }
    EXPECT_EQ(ComparePoses(eye.eye_from_rig, nominal.eye_from_rig).rotation_rad,
              0.0);
    EXPECT_EQ(eye.sub_image.centre_px, nominal.sub_image.centre_px);
    EXPECT_EQ(eye.sub_image.window_x, nominal.sub_image.window_x);

    // A point on the eye's axis is imaged at the disc centre of its
    // sub-image, in upright and (through the flip) in raw pixels.
    const Eigen::Vector3d target_in_rig =
        nominal.position_mm + 2000.0 * nominal.axis;
    const std::optional<Eigen::Vector2d> upright =
        eye.intrinsics.Project(eye.eye_from_rig * target_in_rig);
    ASSERT_TRUE(upright.has_value());
    EXPECT_LT((*upright - eye.sub_image.UprightCentre()).norm(),
              kGeometryTolerance);
    EXPECT_LT(
        (eye.sub_image.UprightToRaw(*upright) - nominal.sub_image.centre_px)
            .norm(),
        kGeometryTolerance);
  }
  EXPECT_THROW(unit.eye(0), std::out_of_range);
  EXPECT_THROW(unit.eye(128), std::out_of_range);
}

TEST(CameraUnitTest, NeighbourPairPosesAreSevenDegreesAndOneChordApart) {
  const CameraUnit unit = PaperUnit();
  // Chord between neighbouring optical centres: 2 R sin(7 deg / 2).
  const double chord = 2.0 * 68.0 * std::sin(DegToRad(3.5));
  for (int neighbour : {1, 2, 3, 4, 5, 6}) {
    const Pose b_from_a = unit.EyeBFromEyeA(127, neighbour);
    const PoseDifference d = ComparePoses(Pose::Identity(), b_from_a);
    EXPECT_NEAR(RadToDeg(d.rotation_rad), 7.0, kAngleToleranceDeg);
    EXPECT_NEAR(d.translation_mm, chord, kGeometryTolerance);
  }
  // b_from_a carries eye a's coordinates of a rig point into eye b's.
  const Eigen::Vector3d x_in_rig(30.0, -20.0, 900.0);
  const Pose b_from_a = unit.EyeBFromEyeA(25, 71);
  EXPECT_LT((b_from_a * (unit.eye(25).eye_from_rig * x_in_rig) -
             unit.eye(71).eye_from_rig * x_in_rig)
                .norm(),
            kGeometryTolerance);
}

// A unit as a calibration would produce it: every parameter a full-mantissa
// double, some eyes with unmodelled terms, poses off nominal.
CameraUnit PerturbedUnit(uint32_t seed) {
  CameraUnit unit = PaperUnit();
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  for (int id = 1; id <= unit.EyeCount(); ++id) {
    Eye& eye = unit.mutable_eye(id);
    EyeIntrinsics::Parameters& p = eye.intrinsics.mutable_parameters();
    p[kFx] *= 1.0 + 0.01 * normal(rng);
    p[kFy] *= 1.0 + 0.01 * normal(rng);
    p[kCx] += 3.0 * normal(rng);
    p[kCy] += 3.0 * normal(rng);
    p[kK1] = 0.05 * normal(rng);
    p[kK2] = 0.1 * normal(rng);
    p[kP1] = 5e-4 * normal(rng);
    p[kP2] = 5e-4 * normal(rng);
    p[kK3] = 0.01 * normal(rng);
    if (id % 3 == 0) {
      for (double& c : eye.intrinsics.mutable_unmodelled())
        c = 1e-3 * normal(rng);
    }
    const Pose spread = Pose::FromRotationVector(
        DegToRad(0.3) * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)),
        0.2 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)));
    eye.eye_from_rig = spread * eye.eye_from_rig;
  }
  return unit;
}

// Appends the eye id to `mismatches` unless every double matches exactly.
void CompareEyesBitwise(const Eye& expected, const Eye& actual,
                        std::string* intrinsic_mismatches,
                        std::string* pose_mismatches,
                        std::string* sub_image_mismatches) {
  const std::string id = std::to_string(expected.id) + " ";
  if (actual.id != expected.id || actual.ring != expected.ring ||
      actual.intrinsics.parameters() != expected.intrinsics.parameters() ||
      actual.intrinsics.unmodelled() != expected.intrinsics.unmodelled()) {
    *intrinsic_mismatches += id;
  }
  if (actual.eye_from_rig.rotation().coeffs() !=
          expected.eye_from_rig.rotation().coeffs() ||
      actual.eye_from_rig.translation() !=
          expected.eye_from_rig.translation()) {
    *pose_mismatches += id;
  }
  const SubImage& a = actual.sub_image;
  const SubImage& e = expected.sub_image;
  if (a.centre_px != e.centre_px || a.radius_px != e.radius_px ||
      a.window_x != e.window_x || a.window_y != e.window_y ||
      a.window_size != e.window_size) {
    *sub_image_mismatches += id;
  }
}

TEST(CameraUnitTest, FileRoundTripIsBitExact) {
  const ScopedTestDir dir;
  const std::string path = dir.File("unit.json");
  const CameraUnit unit = PerturbedUnit(31);
  WriteCameraUnit(path, unit);
  const CameraUnit back = ReadCameraUnit(path);

  EXPECT_EQ(back.shell().rings, unit.shell().rings);
  EXPECT_EQ(back.shell().radius_mm, unit.shell().radius_mm);
  EXPECT_EQ(back.shell().pitch_deg, unit.shell().pitch_deg);
  EXPECT_EQ(back.shell().half_fov_deg, unit.shell().half_fov_deg);
  EXPECT_EQ(back.sensor().width_px, unit.sensor().width_px);
  EXPECT_EQ(back.sensor().height_px, unit.sensor().height_px);
  EXPECT_EQ(back.sensor().pixel_size_um, unit.sensor().pixel_size_um);
  EXPECT_EQ(back.sensor().subimage_radius_px, unit.sensor().subimage_radius_px);
  EXPECT_EQ(back.sensor().pixels_per_pitch, unit.sensor().pixels_per_pitch);
  ASSERT_EQ(back.EyeCount(), unit.EyeCount());
  std::string intrinsics, poses, sub_images;
  for (int id = 1; id <= unit.EyeCount(); ++id) {
    CompareEyesBitwise(unit.eye(id), back.eye(id), &intrinsics, &poses,
                       &sub_images);
  }
  EXPECT_EQ(intrinsics, "") << "eyes whose intrinsics changed";
  EXPECT_EQ(poses, "") << "eyes whose eye_from_rig changed";
  EXPECT_EQ(sub_images, "") << "eyes whose sub-image changed";
  // Written again, the file is the same text.
  const std::string again = dir.File("again.json");
  WriteCameraUnit(again, back);
  EXPECT_TRUE(ReadFileToString(again) == ReadFileToString(path))
      << "saving a loaded unit changed the file";
}

TEST(CameraUnitTest, FileRoundTripKeepsWhatMattersToAUser) {
  const ScopedTestDir dir;
  const std::string path = dir.File("unit.json");
  const CameraUnit unit = PerturbedUnit(32);
  WriteCameraUnit(path, unit);
  const CameraUnit back = ReadCameraUnit(path);
  ASSERT_EQ(back.EyeCount(), unit.EyeCount());
  // A few ulps of a unit quaternion.
  constexpr double kReloadedPoseRad = 1e-14;
  for (int id = 1; id <= unit.EyeCount(); ++id) {
    const PoseDifference d =
        ComparePoses(unit.eye(id).eye_from_rig, back.eye(id).eye_from_rig);
    EXPECT_LT(d.rotation_rad, kReloadedPoseRad) << "eye " << id;
    EXPECT_EQ(back.eye(id).intrinsics.parameters(),
              unit.eye(id).intrinsics.parameters());
    EXPECT_EQ(back.eye(id).intrinsics.HasUnmodelledTerms(), id % 3 == 0);
  }
}

class CameraUnitLoadErrorTest : public ::testing::Test {
 protected:
  CameraUnitLoadErrorTest()
      : path_(dir_.File("unit.json")), json_(CameraUnitToJson(PaperUnit())) {}

  // Writes json_ and returns the message of the FormatError that loading
  // it throws ("" and a test failure when it loads).
  std::string LoadError() {
    WriteJsonFile(path_, json_);
    try {
      ReadCameraUnit(path_);
    } catch (const FormatError& e) {
      return e.what();
    }
    ADD_FAILURE() << "the unit loaded";
    return "";
  }

  // The error names the file and the key: "<file>: <key>: ...".
  void ExpectErrorAt(const std::string& key, const std::string& what) {
    const std::string message = LoadError();
    EXPECT_TRUE(Contains(message, path_ + ": " + key + ": ")) << message;
    EXPECT_TRUE(Contains(message, what)) << message;
  }

  ScopedTestDir dir_;
  std::string path_;
  nlohmann::json json_;
};

TEST_F(CameraUnitLoadErrorTest, NominalUnitLoads) {
  WriteJsonFile(path_, json_);
  EXPECT_EQ(ReadCameraUnit(path_).EyeCount(), 127);
}

TEST_F(CameraUnitLoadErrorTest, WrongFormat) {
  json_["format"] = "omma.board";
  ExpectErrorAt("format", "omma.camera_unit");
}

TEST_F(CameraUnitLoadErrorTest, FutureVersion) {
  json_["version"] = 2;
  ExpectErrorAt("version", "[1, 1]");
}

TEST_F(CameraUnitLoadErrorTest, MissingKey) {
  json_["eyes"][3]["intrinsics"].erase("fx");
  ExpectErrorAt("eyes[3].intrinsics.fx", "missing");
}

TEST_F(CameraUnitLoadErrorTest, WrongType) {
  json_["eyes"][3]["intrinsics"]["fx"] = "1550";
  ExpectErrorAt("eyes[3].intrinsics.fx", "expected a number, got string");
}

TEST_F(CameraUnitLoadErrorTest, NonPositiveFocalLength) {
  json_["eyes"][3]["intrinsics"]["fy"] = -1550.0;
  ExpectErrorAt("eyes[3].intrinsics.fy", "expected a number in (0, ");
}

TEST_F(CameraUnitLoadErrorTest, WrongEyeCount) {
  json_["eyes"].erase(json_["eyes"].size() - 1);
  ExpectErrorAt("eyes", "expected 127 eyes");
}

TEST_F(CameraUnitLoadErrorTest, EyesOutOfOrder) {
  std::swap(json_["eyes"][5], json_["eyes"][6]);
  ExpectErrorAt("eyes[5].id", "expected eye id 6");
}

TEST_F(CameraUnitLoadErrorTest, WrongRing) {
  json_["eyes"][126]["ring"] = 6;
  ExpectErrorAt("eyes[126].ring", "expected ring 0");
}

TEST_F(CameraUnitLoadErrorTest, NonUnitQuaternion) {
  json_["eyes"][3]["eye_from_rig"]["quaternion_wxyz"] = {1.0, 0.5, 0.0, 0.0};
  ExpectErrorAt("eyes[3].eye_from_rig.quaternion_wxyz", "unit quaternion");
}

TEST_F(CameraUnitLoadErrorTest, MissingUnmodelledTerm) {
  json_["eyes"][9]["intrinsics"]["unmodelled"] = {{"k4", 0.0}};
  ExpectErrorAt("eyes[9].intrinsics.unmodelled.k5", "missing");
}

TEST_F(CameraUnitLoadErrorTest, WindowOutsideTheSensor) {
  json_["eyes"][3]["sub_image"]["window_xy_size"] = {5000, 10, 384};
  ExpectErrorAt("eyes[3].sub_image.window_xy_size", "inside the 5120 x 5120");
}

TEST_F(CameraUnitLoadErrorTest, ShellOfWrongType) {
  json_["shell"]["rings"] = 6.5;
  ExpectErrorAt("shell.rings", "expected an integer");
}

TEST_F(CameraUnitLoadErrorTest, LayoutThatDoesNotFitTheSensor) {
  json_["sensor"]["width_px"] = 2000;
  ExpectErrorAt("sensor", "leaves the 2000 x 5120 sensor");
}

TEST_F(CameraUnitLoadErrorTest, NotJsonAtAll) {
  {
    std::ofstream out(path_);
    out << "{\"format\": \"omma.camera_unit\",\n  \"version\": 1,,\n}";
  }
  try {
    ReadCameraUnit(path_);
    FAIL() << "loaded";
  } catch (const FormatError& e) {
    EXPECT_TRUE(Contains(e.what(), path_ + ": ")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "line 2")) << e.what();
  }
}

TEST_F(CameraUnitLoadErrorTest, MissingFile) {
  const std::string missing = dir_.File("no-such-unit.json");
  try {
    ReadCameraUnit(missing);
    FAIL() << "loaded";
  } catch (const FormatError& e) {
    EXPECT_TRUE(Contains(e.what(), missing)) << e.what();
  }
}

}  // namespace
}  // namespace omma
