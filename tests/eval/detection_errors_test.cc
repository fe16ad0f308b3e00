#include "eval/detection_errors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace omma {
namespace {

Observation Corner(int exposure, int eye, int row, int col, double x,
                   double y) {
  Observation o;
  o.exposure = exposure;
  o.eye = eye;
  o.grid_row = row;
  o.grid_col = col;
  o.pixel = {x, y};
  return o;
}

TEST(DetectionErrorsTest, CountsRecallWrongIdsAndRms) {
  const std::vector<Observation> truth = {
      Corner(0, 1, 0, 0, 10, 10), Corner(0, 1, 0, 1, 40, 10),
      Corner(0, 1, 1, 0, 10, 40), Corner(1, 2, 3, 3, 100, 100)};
  // The last true corner has no decodable marker beside it.
  const std::vector<Observation> decodable(truth.begin(), truth.begin() + 3);
  const std::vector<Observation> detected = {
      Corner(0, 1, 0, 0, 10.3, 10.4),     // right, 0.5 px off
      Corner(0, 1, 0, 1, 10.0, 40.0),     // a true id at another's place
      Corner(0, 1, 5, 5, 70.0, 70.0),     // an id the view does not hold
      Corner(1, 2, 3, 3, 100.0, 100.0)};  // right, not decodable
  const DetectionErrors e = CompareDetections(detected, truth, decodable);
  EXPECT_EQ(e.true_corners, 4);
  EXPECT_EQ(e.decodable, 3);
  EXPECT_EQ(e.detected, 4);
  EXPECT_EQ(e.detected_decodable, 1);
  EXPECT_EQ(e.detected_other, 1);
  EXPECT_EQ(e.wrong, 2);
  EXPECT_NEAR(e.recall, 1.0 / 3.0, 1e-12);
  // Right detections: errors 0.5 and 0 px; per coordinate over 2 corners.
  EXPECT_NEAR(e.rms_px, std::sqrt(0.25 / 4.0), 1e-12);
  EXPECT_NEAR(e.max_error_px, 0.5, 1e-12);
  ASSERT_EQ(e.eyes.size(), 2u);
  EXPECT_EQ(e.eyes[0].eye, 1);
  EXPECT_EQ(e.eyes[0].wrong, 2);
  EXPECT_EQ(e.eyes[0].decodable, 3);
  EXPECT_EQ(DetectionErrorsToJson(e)["wrong_detections"].size(), 2u);
}

}  // namespace
}  // namespace omma
