#include "measure/measurement_unit.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace omma {

std::vector<int> AddressedUnit::Partners() const {
  std::vector<int> partners = others;
  partners.push_back(n3);
  std::sort(partners.begin(), partners.end());
  return partners;
}

std::string AddressedUnit::Describe() const {
  std::string text = "eye " + std::to_string(n2) + ": unit (n2 " +
                     std::to_string(n2) + ", n3 " + std::to_string(n3);
  for (int e : others) text += ", " + std::to_string(e);
  text += ")";
  if (IsReduced()) {
    text += " reduced: " + std::to_string(others.size()) +
            " common neighbour(s), " + std::to_string(others.size() + 1) +
            " binoculars";
  }
  return text;
}

std::optional<int> EyeAtRawPixel(const CameraUnit& unit,
                                 const Eigen::Vector2d& raw_px) {
  for (const Eye& eye : unit.eyes()) {
    const SubImage& s = eye.sub_image;
    if ((raw_px - s.centre_px).squaredNorm() <= s.radius_px * s.radius_px) {
      return eye.id;
    }
  }
  return std::nullopt;
}

AddressedUnit AddressMeasurementUnit(const CameraUnit& unit,
                                     const Eigen::Vector2d& raw_px) {
  const std::optional<int> n2 = EyeAtRawPixel(unit, raw_px);
  if (!n2) {
    char text[128];
    std::snprintf(text, sizeof(text),
                  "raw pixel (%.1f, %.1f) lies in no sub-image disc",
                  raw_px.x(), raw_px.y());
    throw std::invalid_argument(text);
  }
  return AddressMeasurementUnitInEye(unit, *n2, raw_px);
}

AddressedUnit AddressMeasurementUnitInEye(const CameraUnit& unit, int n2,
                                          const Eigen::Vector2d& raw_px) {
  const Eye& eye = unit.eye(n2);
  AddressedUnit address;
  address.n2 = n2;
  address.raw_px = raw_px;
  const Eigen::Vector2d& centre = eye.sub_image.centre_px;
  address.flipped_px = 2.0 * centre - raw_px;  // eqs. 2 and 3
  address.upright_px = eye.sub_image.RawToUpright(raw_px);
  double nearest = std::numeric_limits<double>::infinity();
  const ShellLayout& layout = unit.Layout();
  for (int neighbour : layout.Eye(n2).neighbours) {  // eq. 4
    const double d =
        (address.flipped_px - unit.eye(neighbour).sub_image.centre_px).norm();
    if (d < nearest) {
      nearest = d;
      address.n3 = neighbour;
    }
  }
  if (address.n3 == 0) {
    throw std::invalid_argument("eye " + std::to_string(n2) +
                                " has no neighbours: no measurement unit");
  }
  address.others = layout.CommonNeighbours(n2, address.n3);
  return address;
}

}  // namespace omma
