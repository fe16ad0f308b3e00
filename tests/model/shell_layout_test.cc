#include "model/shell_layout.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

namespace omma {
namespace {

constexpr double kGeometryTolerance = 1e-9;  // mm, unit vectors
constexpr double kAngleToleranceDeg = 1e-9;  // exact-by-construction angles
constexpr double kCriticalDistanceToleranceMm = 1.0;  // paper quotes whole mm
// Azimuthal equidistant mapping keeps radial lattice steps at exactly one
// pitch and shrinks steps across the radius by sin(theta) / theta, so
// adjacent axes are at most 7 deg apart and at least 7 sin(42) / 42[rad] =
// 6.39 deg; the layout measures 6.539 deg (ring-6 pairs such as 93-94).
constexpr double kMaxAdjacentAngleDeg = 7.0 + kAngleToleranceDeg;
constexpr double kMinAdjacentAngleDeg = 6.5;
// The rhombus diagonal n1-n4: 7 sqrt(3) = 12.124 deg on the plane lattice,
// shrunk the same way (measured 11.23 deg at the rim).
constexpr double kMaxDiagonalAngleDeg = 7.0 * 1.7320508075688772 + 1e-9;
constexpr double kMinDiagonalAngleDeg = 11.0;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return RadToDeg(std::atan2(a.cross(b).norm(), a.dot(b)));
}

double AzimuthRad(const Eigen::Vector3d& axis) {
  double a = std::atan2(axis.y(), axis.x());
  if (a < 0) a += 2.0 * M_PI;
  return a;
}

const ShellLayout& PaperLayout() {
  static const ShellLayout layout{ShellConfig{}, SensorConfig{}};
  return layout;
}

// A sensor big enough for 7 rings at the default spacing.
SensorConfig LargeSensor() {
  SensorConfig sensor;
  sensor.width_px = 6400;
  sensor.height_px = 6400;
  return sensor;
}

TEST(ShellLayoutTest, CountsEyesAndPairsForOneToSevenRings) {
  for (int k = 1; k <= 7; ++k) {
    SCOPED_TRACE("rings " + std::to_string(k));
    ShellConfig shell;
    shell.rings = k;
    const ShellLayout layout(shell, LargeSensor());
    EXPECT_EQ(layout.EyeCount(), 3 * k * (k + 1) + 1);
    EXPECT_EQ(shell.EyeCount(), 3 * k * (k + 1) + 1);
    EXPECT_EQ(static_cast<int>(layout.AdjacentPairs().size()),
              9 * k * k + 3 * k);
    EXPECT_EQ(layout.CentreEyeId(), layout.EyeCount());
  }
  EXPECT_EQ(PaperLayout().EyeCount(), 127);
  EXPECT_EQ(PaperLayout().AdjacentPairs().size(), 342u);
}

// The regular patch's axes, listed explicitly (shuffled), give the same
// layout: numbering, rings, neighbours, pairs and sub-images.
TEST(ShellLayoutTest, AnExplicitEyeListOfTheRegularAxesIsTheRegularLayout) {
  constexpr double kDirectionTolerance = 1e-12;
  constexpr double kPixelTolerance = 1e-9;
  ShellConfig regular;
  regular.rings = 3;
  const ShellLayout expected(regular, LargeSensor());
  ShellConfig listed = regular;
  for (const NominalEye& eye : expected.Eyes()) {
    DesignEye e;
    e.id = eye.id;
    e.polar_deg = RadToDeg(std::acos(std::clamp(eye.axis.z(), -1.0, 1.0)));
    e.azimuth_deg = RadToDeg(std::atan2(eye.axis.y(), eye.axis.x()));
    listed.eyes.push_back(e);
  }
  std::reverse(listed.eyes.begin(), listed.eyes.end());
  listed.rings = 0;
  const ShellLayout layout(listed, LargeSensor());
  EXPECT_EQ(layout.shell().rings, 3);
  ASSERT_EQ(layout.EyeCount(), expected.EyeCount());
  EXPECT_EQ(layout.AdjacentPairs(), expected.AdjacentPairs());
  EXPECT_EQ(layout.Triangles(), expected.Triangles());
  for (const NominalEye& eye : expected.Eyes()) {
    const NominalEye& got = layout.Eye(eye.id);
    EXPECT_EQ(got.ring, eye.ring) << eye.id;
    EXPECT_EQ(got.lattice, eye.lattice) << eye.id;
    EXPECT_EQ(got.neighbours, eye.neighbours) << eye.id;
    EXPECT_LT((got.axis - eye.axis).norm(), kDirectionTolerance) << eye.id;
    EXPECT_LT((got.sub_image.centre_px - eye.sub_image.centre_px).norm(),
              kPixelTolerance)
        << eye.id;
  }
}

TEST(ShellLayoutTest, BadExplicitEyeListsAreNamed) {
  ShellConfig shell;
  shell.eyes = {{1, 7.0, 0.0}, {2, 7.0, 60.0}, {3, 0.0, 0.0}};
  EXPECT_NO_THROW(ShellLayout(shell, LargeSensor()));
  const auto message = [](const ShellConfig& s) -> std::string {
    try {
      ShellLayout layout(s, LargeSensor());
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  ShellConfig twice = shell;
  twice.eyes[1].id = 1;
  EXPECT_NE(message(twice).find("eye 1 is listed twice"), std::string::npos)
      << message(twice);
  ShellConfig off_axis = shell;
  off_axis.eyes[2].polar_deg = 1.0;
  EXPECT_NE(message(off_axis).find("reference eye"), std::string::npos);
  ShellConfig far = shell;
  far.eyes[1].polar_deg = 40.0;  // no neighbour chain to eye 3
  EXPECT_NE(message(far).find("eye 2 has no chain"), std::string::npos)
      << message(far);
  ShellConfig overlapping = shell;
  overlapping.eyes[1].has_subimage_centre = true;
  overlapping.eyes[1].subimage_centre_px =
      ShellLayout(shell, LargeSensor()).Eye(1).sub_image.centre_px;
  EXPECT_NE(message(overlapping).find("overlap"), std::string::npos);
}

TEST(ShellLayoutTest, CriticalDistancesMatchThePaper) {
  const double alpha = DegToRad(7.0);
  EXPECT_NEAR(CriticalDistanceMm(68.0, alpha, DegToRad(7.0)), 68.0,
              kCriticalDistanceToleranceMm);
  EXPECT_NEAR(CriticalDistanceMm(68.0, alpha, DegToRad(12.13)), 437.0,
              kCriticalDistanceToleranceMm);
  EXPECT_NEAR(RadToDeg(DegToRad(12.13)), 12.13, 1e-12);
}

TEST(ShellLayoutTest, NeighbourRelationIsSymmetricAndMatchesPairs) {
  const ShellLayout& layout = PaperLayout();
  int six_neighbours = 0;
  size_t neighbour_entries = 0;
  for (const NominalEye& eye : layout.Eyes()) {
    std::set<int> unique(eye.neighbours.begin(), eye.neighbours.end());
    EXPECT_EQ(unique.size(), eye.neighbours.size()) << "eye " << eye.id;
    EXPECT_EQ(unique.count(eye.id), 0u) << "eye " << eye.id;
    EXPECT_LE(eye.neighbours.size(), 6u);
    for (int n : eye.neighbours) {
      EXPECT_TRUE(layout.AreAdjacent(n, eye.id)) << eye.id << " - " << n;
    }
    neighbour_entries += eye.neighbours.size();
    if (eye.neighbours.size() == 6) ++six_neighbours;
    // Only the outer ring has fewer than six.
    EXPECT_EQ(eye.neighbours.size() == 6, eye.ring < 6) << "eye " << eye.id;
  }
  EXPECT_EQ(six_neighbours, 91);
  EXPECT_EQ(neighbour_entries, 2 * layout.AdjacentPairs().size());
  std::set<std::pair<int, int>> pairs;
  for (const auto& [a, b] : layout.AdjacentPairs()) {
    EXPECT_LT(a, b);
    EXPECT_TRUE(layout.AreAdjacent(a, b));
    pairs.insert({a, b});
  }
  EXPECT_EQ(pairs.size(), layout.AdjacentPairs().size());
  EXPECT_TRUE(std::is_sorted(layout.AdjacentPairs().begin(),
                             layout.AdjacentPairs().end()));
  EXPECT_FALSE(layout.AreAdjacent(127, 7));  // centre and ring 2
}

TEST(ShellLayoutTest, NumberingFollowsThePaper) {
  const ShellLayout& layout = PaperLayout();
  const NominalEye& centre = layout.Eye(127);
  EXPECT_EQ(centre.ring, 0);
  EXPECT_LT((centre.axis - Eigen::Vector3d::UnitZ()).norm(),
            kGeometryTolerance);
  EXPECT_EQ(layout.Eye(25).ring, 3);  // the paper's "middle" eye
  EXPECT_EQ(layout.Eye(71).ring, 5);  // the paper's "marginal" eye
  for (int k = 1; k <= 6; ++k) {
    for (int id = 3 * k * (k - 1) + 1; id <= 3 * k * (k + 1); ++id) {
      EXPECT_EQ(layout.Eye(id).ring, k) << "eye " << id;
      EXPECT_EQ(layout.Eye(id).id, id);
    }
  }
  EXPECT_THROW(layout.Eye(0), std::out_of_range);
  EXPECT_THROW(layout.Eye(128), std::out_of_range);
}

TEST(ShellLayoutTest, RingsStartOnPlusXAndRunCounterClockwise) {
  const ShellLayout& layout = PaperLayout();
  for (int k = 1; k <= 6; ++k) {
    SCOPED_TRACE("ring " + std::to_string(k));
    const int first = 3 * k * (k - 1) + 1;
    const int last = 3 * k * (k + 1);
    const Eigen::Vector3d& start = layout.Eye(first).axis;
    EXPECT_NEAR(start.y(), 0.0, kGeometryTolerance);
    EXPECT_GT(start.x(), 0.0);
    for (int id = first + 1; id <= last; ++id) {
      EXPECT_GT(AzimuthRad(layout.Eye(id).axis),
                AzimuthRad(layout.Eye(id - 1).axis))
          << "eye " << id;
    }
  }
  // Seen from the front, eye 2 is counter-clockwise of eye 1: toward +y.
  EXPECT_GT(layout.Eye(2).axis.y(), 0.0);
  // The centre's neighbours, counter-clockwise from +x, are ring 1 in order.
  EXPECT_EQ(layout.Eye(127).neighbours, (std::vector<int>{1, 2, 3, 4, 5, 6}));
}

TEST(ShellLayoutTest, NeighbouringAxesAreAboutSevenDegreesApart) {
  const ShellLayout& layout = PaperLayout();
  for (int n : layout.Eye(127).neighbours) {
    EXPECT_NEAR(AngleDeg(layout.Eye(127).axis, layout.Eye(n).axis), 7.0,
                kAngleToleranceDeg);
  }
  double smallest = 180.0;
  double largest = 0.0;
  for (const auto& [a, b] : layout.AdjacentPairs()) {
    const double angle = AngleDeg(layout.Eye(a).axis, layout.Eye(b).axis);
    smallest = std::min(smallest, angle);
    largest = std::max(largest, angle);
  }
  EXPECT_GE(smallest, kMinAdjacentAngleDeg);
  EXPECT_LE(largest, kMaxAdjacentAngleDeg);
  EXPECT_NEAR(largest, 7.0, kAngleToleranceDeg);  // radial pairs
}

TEST(ShellLayoutTest, OuterRingReachesFortyTwoDegrees) {
  const ShellLayout& layout = PaperLayout();
  double widest = 0.0;
  for (const NominalEye& eye : layout.Eyes()) {
    widest = std::max(widest, AngleDeg(eye.axis, Eigen::Vector3d::UnitZ()));
  }
  EXPECT_NEAR(widest, 42.0, kAngleToleranceDeg);
  // The six corners of ring 6 (its first eye and every sixth after it).
  for (int corner = 0; corner < 6; ++corner) {
    const int id = 91 + 6 * corner;
    EXPECT_NEAR(AngleDeg(layout.Eye(id).axis, Eigen::Vector3d::UnitZ()), 42.0,
                kAngleToleranceDeg)
        << "eye " << id;
  }
  // Whole field: 2 (42 + 7) = 98 deg, as the paper says.
  EXPECT_NEAR(2.0 * (widest + layout.shell().half_fov_deg), 98.0,
              kAngleToleranceDeg);
}

TEST(ShellLayoutTest, EyesSitOnTheShellLookingOutward) {
  const ShellLayout& layout = PaperLayout();
  for (const NominalEye& eye : layout.Eyes()) {
    SCOPED_TRACE("eye " + std::to_string(eye.id));
    EXPECT_NEAR(eye.axis.norm(), 1.0, kGeometryTolerance);
    EXPECT_NEAR(eye.position_mm.norm(), 68.0, kGeometryTolerance);
    EXPECT_LT((eye.position_mm - 68.0 * eye.axis).norm(), kGeometryTolerance);
    // eye_from_rig: the optical centre to the origin, the axis to +z.
    EXPECT_LT((eye.eye_from_rig * eye.position_mm).norm(), kGeometryTolerance);
    EXPECT_LT(
        (eye.eye_from_rig.rotation() * eye.axis - Eigen::Vector3d::UnitZ())
            .norm(),
        kGeometryTolerance);
    // The rig origin (shell centre) is 68 mm behind the eye on its axis.
    EXPECT_LT((eye.eye_from_rig * Eigen::Vector3d::Zero() -
               Eigen::Vector3d(0, 0, -68.0))
                  .norm(),
              kGeometryTolerance);
    // The minimal rotation from rig z to the axis turns about an axis in
    // the rig's x-y plane, by the polar angle.
    const Eigen::Vector3d turn = eye.eye_from_rig.Inverse().RotationVector();
    EXPECT_NEAR(turn.z(), 0.0, kGeometryTolerance);
    EXPECT_NEAR(RadToDeg(turn.norm()),
                AngleDeg(eye.axis, Eigen::Vector3d::UnitZ()),
                kAngleToleranceDeg);
  }
  EXPECT_LT(ComparePoses(Pose(Eigen::Quaterniond::Identity(), {0, 0, -68.0}),
                         layout.Eye(127).eye_from_rig)
                .translation_mm,
            kGeometryTolerance);
  // Eye 1 tilts toward +x about rig y, so its y axis stays the rig's y.
  EXPECT_LT((layout.Eye(1).eye_from_rig.rotation() * Eigen::Vector3d::UnitY() -
             Eigen::Vector3d::UnitY())
                .norm(),
            kGeometryTolerance);
}

TEST(ShellLayoutTest, SubImagesLieInsideTheSensorAndDoNotOverlap) {
  const ShellLayout& layout = PaperLayout();
  const SensorConfig& sensor = layout.sensor();
  for (const NominalEye& eye : layout.Eyes()) {
    SCOPED_TRACE("eye " + std::to_string(eye.id));
    const SubImage& s = eye.sub_image;
    EXPECT_EQ(s.radius_px, 190.0);
    EXPECT_GE(s.window_x, 0);
    EXPECT_GE(s.window_y, 0);
    EXPECT_LE(s.window_x + s.window_size, sensor.width_px);
    EXPECT_LE(s.window_y + s.window_size, sensor.height_px);
    // The whole disc is inside the window.
    EXPECT_GE(s.centre_px.x() - s.radius_px, s.window_x);
    EXPECT_GE(s.centre_px.y() - s.radius_px, s.window_y);
    EXPECT_LE(s.centre_px.x() + s.radius_px, s.window_x + s.window_size - 1);
    EXPECT_LE(s.centre_px.y() + s.radius_px, s.window_y + s.window_size - 1);
  }
  // No crosstalk: the discs of any two eyes are apart.
  double closest = INFINITY;
  for (const NominalEye& a : layout.Eyes()) {
    for (const NominalEye& b : layout.Eyes()) {
      if (a.id < b.id) {
        closest = std::min(
            closest, (a.sub_image.centre_px - b.sub_image.centre_px).norm());
      }
    }
  }
  EXPECT_GE(closest, 2.0 * 190.0);
  EXPECT_NEAR(closest, 390.0, kGeometryTolerance);
}

TEST(ShellLayoutTest, SubImageCentresFollowTheEquidistantRelay) {
  const ShellLayout& layout = PaperLayout();
  const Eigen::Vector2d centre = layout.Eye(127).sub_image.centre_px;
  EXPECT_LT((centre - Eigen::Vector2d(2559.5, 2559.5)).norm(),
            kGeometryTolerance);
  // The eye looking toward +x rig is imaged at larger u.
  EXPECT_GT(layout.Eye(1).sub_image.centre_px.x(), centre.x() + 389.0);
  EXPECT_NEAR(layout.Eye(1).sub_image.centre_px.y(), centre.y(),
              kGeometryTolerance);
  for (const NominalEye& eye : layout.Eyes()) {
    if (eye.id == 127) continue;
    SCOPED_TRACE("eye " + std::to_string(eye.id));
    const Eigen::Vector2d offset = eye.sub_image.centre_px - centre;
    const Eigen::Vector2d direction(eye.axis.x(), eye.axis.y());
    EXPECT_LT((offset.normalized() - direction.normalized()).norm(),
              kGeometryTolerance);
    // 390 px per 7 deg of polar angle.
    EXPECT_NEAR(offset.norm(),
                390.0 * AngleDeg(eye.axis, Eigen::Vector3d::UnitZ()) / 7.0,
                1e-6);
  }
}

TEST(ShellLayoutTest, RawToUprightIsThePointReflectionOfTheWindow) {
  const ShellLayout& layout = PaperLayout();
  std::mt19937 rng(21);
  for (int id : {127, 1, 25, 71, 126}) {
    const SubImage& s = layout.Eye(id).sub_image;
    SCOPED_TRACE("eye " + std::to_string(id));
    const Eigen::Vector2d origin(s.window_x, s.window_y);
    // Window centre x0 in raw pixels; upright = window-local (2 x0 - raw).
    const Eigen::Vector2d x0 =
        origin + 0.5 * (s.window_size - 1) * Eigen::Vector2d::Ones();
    std::uniform_real_distribution<double> in_window(0.0, s.window_size - 1);
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector2d raw =
          origin + Eigen::Vector2d(in_window(rng), in_window(rng));
      const Eigen::Vector2d upright = s.RawToUpright(raw);
      EXPECT_LT((upright - (2.0 * x0 - raw - origin)).norm(), 1e-12);
      // Its own inverse.
      EXPECT_LT((s.UprightToRaw(upright) - raw).norm(), 1e-12);
      EXPECT_LT((s.RawToUpright(upright) - raw).norm(), 1e-12);
    }
    // Pixel centres map to pixel centres: the first raw pixel of the window
    // is the last upright pixel (cv::flip(window, -1)).
    EXPECT_EQ(s.RawToUpright(origin),
              Eigen::Vector2d(s.window_size - 1, s.window_size - 1));
    // The disc centre is near the middle of the window.
    EXPECT_LE((s.UprightCentre() -
               0.5 * (s.window_size - 1) * Eigen::Vector2d::Ones())
                  .cwiseAbs()
                  .maxCoeff(),
              0.5 + 1e-12);
    EXPECT_TRUE(s.ContainsUpright(s.UprightCentre()));
    EXPECT_TRUE(s.ContainsUpright(s.UprightCentre() +
                                  Eigen::Vector2d(s.radius_px - 0.01, 0.0)));
    EXPECT_FALSE(s.ContainsUpright(s.UprightCentre() +
                                   Eigen::Vector2d(0.0, s.radius_px + 0.01)));
  }
}

TEST(ShellLayoutTest, CompleteMeasurementUnitsAreTheInteriorRhombi) {
  const ShellLayout& layout = PaperLayout();
  // Interior edges are those not joining two outer-ring eyes: the outer
  // ring's 6K edges are the patch boundary.
  int interior_edges = 0;
  for (const auto& [a, b] : layout.AdjacentPairs()) {
    if (!(layout.Eye(a).ring == 6 && layout.Eye(b).ring == 6)) ++interior_edges;
  }
  EXPECT_EQ(interior_edges, 9 * 36 - 3 * 6);
  const std::vector<MeasurementUnit> units = layout.CompleteMeasurementUnits();
  EXPECT_EQ(static_cast<int>(units.size()), interior_edges);
  std::set<std::pair<int, int>> seen;
  for (const MeasurementUnit& unit : units) {
    SCOPED_TRACE("unit " + std::to_string(unit.n2) + "-" +
                 std::to_string(unit.n3));
    ASSERT_TRUE(unit.IsComplete());
    EXPECT_TRUE(seen.insert({unit.n2, unit.n3}).second);
    EXPECT_LT(unit.n2, unit.n3);
    EXPECT_TRUE(layout.AreAdjacent(unit.n2, unit.n3));
    const int n1 = unit.common[0];
    const int n4 = unit.common[1];
    EXPECT_LT(n1, n4);
    for (int n : {n1, n4}) {
      EXPECT_NE(n, unit.n2);
      EXPECT_NE(n, unit.n3);
      EXPECT_TRUE(layout.AreAdjacent(n, unit.n2));
      EXPECT_TRUE(layout.AreAdjacent(n, unit.n3));
    }
    // n1 and n4 are the rhombus' long diagonal, not neighbours.
    EXPECT_FALSE(layout.AreAdjacent(n1, n4));
    const double diagonal = AngleDeg(layout.Eye(n1).axis, layout.Eye(n4).axis);
    EXPECT_GE(diagonal, kMinDiagonalAngleDeg);
    EXPECT_LE(diagonal, kMaxDiagonalAngleDeg);
  }
  // Centre and eye 1 (+x): the rhombus closes with eyes 2 and 6.
  const MeasurementUnit centre_unit = layout.UnitFor(127, 1);
  EXPECT_EQ(centre_unit.n2, 127);
  EXPECT_EQ(centre_unit.n3, 1);
  EXPECT_EQ(centre_unit.common, (std::vector<int>{2, 6}));
  EXPECT_NEAR(AngleDeg(layout.Eye(2).axis, layout.Eye(6).axis),
              7.0 * std::sqrt(3.0), 0.01);  // the paper's 12.13 deg
}

TEST(ShellLayoutTest, UnitPairsAreTheEdgesAndTheRhombusDiagonals) {
  const ShellLayout& layout = PaperLayout();
  const std::vector<std::pair<int, int>> pairs = layout.UnitPairs();
  // Every long diagonal belongs to exactly one rhombus (its two common
  // neighbours are the short diagonal), so the counts add.
  EXPECT_EQ(pairs.size(), layout.AdjacentPairs().size() +
                              layout.CompleteMeasurementUnits().size());
  EXPECT_TRUE(std::is_sorted(pairs.begin(), pairs.end()));
  for (const auto& [a, b] : pairs) {
    ASSERT_LT(a, b);
    if (layout.AreAdjacent(a, b)) continue;
    EXPECT_EQ(layout.CommonNeighbours(a, b).size(), 2u) << a << "-" << b;
    const double angle = AngleDeg(layout.Eye(a).axis, layout.Eye(b).axis);
    EXPECT_GE(angle, kMinDiagonalAngleDeg);
    EXPECT_LE(angle, kMaxDiagonalAngleDeg);
  }
  // Every eye pair of every complete unit is listed.
  for (const MeasurementUnit& unit : layout.CompleteMeasurementUnits()) {
    const std::vector<int> eyes = {unit.n2, unit.n3, unit.common[0],
                                   unit.common[1]};
    for (int a : eyes) {
      for (int b : eyes) {
        if (a < b) {
          EXPECT_TRUE(
              std::binary_search(pairs.begin(), pairs.end(), std::pair{a, b}));
        }
      }
    }
  }
}

TEST(ShellLayoutTest, OuterRingEdgeGivesAnIncompleteUnit) {
  const ShellLayout& layout = PaperLayout();
  // Eyes 91 and 92: consecutive on ring 6, the patch boundary.
  ASSERT_TRUE(layout.AreAdjacent(91, 92));
  const MeasurementUnit unit = layout.UnitFor(91, 92);
  EXPECT_LT(unit.common.size(), 2u);
  EXPECT_EQ(unit.common.size(), 1u);
  EXPECT_FALSE(unit.IsComplete());
  EXPECT_THROW(layout.UnitFor(127, 7), std::invalid_argument);
}

TEST(ShellLayoutTest, ImpossibleConfigsThrow) {
  ShellConfig no_rings;
  no_rings.rings = 0;
  EXPECT_THROW(ShellLayout(no_rings, SensorConfig{}), std::invalid_argument);
  no_rings.rings = -2;
  EXPECT_THROW(ShellLayout(no_rings, SensorConfig{}), std::invalid_argument);

  SensorConfig huge_discs;
  huge_discs.subimage_radius_px = 3000.0;
  EXPECT_THROW(ShellLayout(ShellConfig{}, huge_discs), std::invalid_argument);

  SensorConfig small_sensor;
  small_sensor.width_px = 4000;
  EXPECT_THROW(ShellLayout(ShellConfig{}, small_sensor), std::invalid_argument);

  ShellConfig seven_rings;
  seven_rings.rings = 7;  // 7 x 390 px + 190 px leaves the 5120 px sensor
  EXPECT_THROW(ShellLayout(seven_rings, SensorConfig{}), std::invalid_argument);

  SensorConfig crowded;
  crowded.pixels_per_pitch = 370.0;  // discs of 190 px would touch
  EXPECT_THROW(ShellLayout(ShellConfig{}, crowded), std::invalid_argument);
}

}  // namespace
}  // namespace omma
