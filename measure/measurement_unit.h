// The paper's measurement-unit addressing (section 2.3, eqs. 2-4): from a
// raw-image pixel to the four eyes that measure it.
//
//  1. n2 is the eye whose sub-image disc holds the raw pixel (x, y).
//  2. The sub-images are inverted, so the pixel is flipped about n2's
//     sub-image centre (x0, y0):  x' = 2 x0 - x,  y' = 2 y0 - y.
//  3. d_j = |(x', y') - O_j| to the centres O_j of n2's neighbours'
//     sub-images; the nearest is n3.
//  4. n1 and n4 are the eyes adjacent to both n2 and n3. On the patch's
//     edge only one such eye may exist: the unit is reduced, and gives two
//     binoculars instead of three.
#ifndef OMMA_MEASURE_MEASUREMENT_UNIT_H_
#define OMMA_MEASURE_MEASUREMENT_UNIT_H_

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "model/camera_unit.h"

namespace omma {

struct AddressedUnit {
  int n2 = 0;
  int n3 = 0;
  std::vector<int> others;  // n1, n4 (ascending), fewer on the edge
  Eigen::Vector2d raw_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d flipped_px = Eigen::Vector2d::Zero();  // (x', y')
  Eigen::Vector2d upright_px = Eigen::Vector2d::Zero();  // in n2's window
  bool IsReduced() const { return others.size() < 2; }
  // The binocular partners of n2: n1, n3, n4 (those that exist).
  std::vector<int> Partners() const;
  // "eye 25: unit (25, 26 | 9, 44)" or "... reduced: only 1 common
  // neighbour, 2 binoculars".
  std::string Describe() const;
};

// The eye whose sub-image disc holds the raw pixel, if any.
std::optional<int> EyeAtRawPixel(const CameraUnit& unit,
                                 const Eigen::Vector2d& raw_px);

// Throws std::invalid_argument naming the pixel when no disc holds it.
AddressedUnit AddressMeasurementUnit(const CameraUnit& unit,
                                     const Eigen::Vector2d& raw_px);
// The same with n2 given (the pixel must lie in n2's disc).
AddressedUnit AddressMeasurementUnitInEye(const CameraUnit& unit, int n2,
                                          const Eigen::Vector2d& raw_px);

}  // namespace omma

#endif  // OMMA_MEASURE_MEASUREMENT_UNIT_H_
