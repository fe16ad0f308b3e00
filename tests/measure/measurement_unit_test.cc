#include "measure/measurement_unit.h"

#include <gtest/gtest.h>

#include <cmath>

#include "model/camera_unit.h"

namespace omma {
namespace {

CameraUnit PaperUnit() {
  return CameraUnit::Nominal(ShellConfig{}, SensorConfig{}, 1550.0);
}

// The raw pixel whose flipped image lies `radius` px from n2's centre in
// the direction `angle` (radians, raw image axes).
Eigen::Vector2d RawPixelAt(const CameraUnit& unit, int n2, double angle,
                           double radius) {
  const Eigen::Vector2d& centre = unit.eye(n2).sub_image.centre_px;
  const Eigen::Vector2d flipped =
      centre + radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  return 2.0 * centre - flipped;  // the inversion x = 2 x0 - x'
}

double AngleTo(const CameraUnit& unit, int from, int to) {
  const Eigen::Vector2d d =
      unit.eye(to).sub_image.centre_px - unit.eye(from).sub_image.centre_px;
  return std::atan2(d.y(), d.x());
}

TEST(MeasurementUnitTest, PixelsEitherSideOfABorderPickTheirRhombus) {
  const CameraUnit unit = PaperUnit();
  const ShellLayout& layout = unit.Layout();
  for (int n2 : {127, 25, 71}) {
    const std::vector<int>& neighbours = layout.Eye(n2).neighbours;
    ASSERT_EQ(neighbours.size(), 6u) << n2;
    for (size_t j = 0; j < 6; ++j) {
      const int a = neighbours[j];
      const int b = neighbours[(j + 1) % 6];
      // The border between the areas nearest a and b bisects their
      // directions; 1 degree either side picks a or b.
      double mid_a = AngleTo(unit, n2, a);
      double mid_b = AngleTo(unit, n2, b);
      if (mid_b < mid_a) mid_b += 2 * M_PI;
      const double border = 0.5 * (mid_a + mid_b);
      constexpr double kEpsilon = M_PI / 180.0;
      const AddressedUnit near_a = AddressMeasurementUnit(
          unit, RawPixelAt(unit, n2, border - kEpsilon, 120.0));
      const AddressedUnit near_b = AddressMeasurementUnit(
          unit, RawPixelAt(unit, n2, border + kEpsilon, 120.0));
      EXPECT_EQ(near_a.n2, n2);
      EXPECT_EQ(near_a.n3, a) << "eye " << n2 << " border " << a << "/" << b;
      EXPECT_EQ(near_b.n3, b) << "eye " << n2 << " border " << a << "/" << b;
      // The rhombus: the two eyes adjacent to both n2 and n3.
      ASSERT_FALSE(near_a.IsReduced());
      for (int other : near_a.others) {
        EXPECT_TRUE(layout.AreAdjacent(other, n2));
        EXPECT_TRUE(layout.AreAdjacent(other, a));
      }
      // b is adjacent to both n2 and a, so it is one of a's rhombus.
      EXPECT_NE(std::find(near_a.others.begin(), near_a.others.end(), b),
                near_a.others.end());
    }
  }
}

TEST(MeasurementUnitTest, AnOuterRingPixelGivesTheReducedUnit) {
  const CameraUnit unit = PaperUnit();
  // Eye 91 is the ring-6 corner on +x: three neighbours, two on the ring.
  const int n2 = 91;
  const std::vector<int>& neighbours = unit.Layout().Eye(n2).neighbours;
  ASSERT_EQ(neighbours.size(), 3u);
  int reduced = 0;
  for (int n3 : neighbours) {
    const AddressedUnit address = AddressMeasurementUnit(
        unit, RawPixelAt(unit, n2, AngleTo(unit, n2, n3), 120.0));
    EXPECT_EQ(address.n3, n3);
    if (address.IsReduced()) {
      ++reduced;
      EXPECT_EQ(address.Partners().size(), 2u);
      EXPECT_NE(address.Describe().find("reduced"), std::string::npos);
    }
  }
  EXPECT_EQ(reduced, 2);  // towards its two ring neighbours
}

TEST(MeasurementUnitTest, APixelInTheGapsBelongsToNoEye) {
  const CameraUnit unit = PaperUnit();
  const Eigen::Vector2d gap(2.0, 2.0);  // sensor corner
  EXPECT_FALSE(EyeAtRawPixel(unit, gap).has_value());
  EXPECT_THROW(AddressMeasurementUnit(unit, gap), std::invalid_argument);
}

TEST(MeasurementUnitTest, TheFlipIsAboutTheSubImageCentre) {
  const CameraUnit unit = PaperUnit();
  const Eye& eye = unit.eye(25);
  const Eigen::Vector2d raw = eye.sub_image.centre_px + Eigen::Vector2d(30, -7);
  const AddressedUnit address = AddressMeasurementUnit(unit, raw);
  EXPECT_NEAR(
      (address.flipped_px - (eye.sub_image.centre_px - Eigen::Vector2d(30, -7)))
          .norm(),
      0.0, 1e-12);
}

}  // namespace
}  // namespace omma
