#include "model/statistics.h"

#include <gtest/gtest.h>

#include <vector>

namespace omma {
namespace {

TEST(StatisticsTest, MedianOfOddAndEvenCountsAndOfNothing) {
  EXPECT_EQ(Median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(Median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(Median({7.0}), 7.0);
  EXPECT_EQ(Median({}), 0.0);
}

TEST(StatisticsTest, PercentileIsTheNearestRank) {
  std::vector<double> values;
  for (int i = 10; i >= 1; --i) values.push_back(i);  // 10, 9, ..., 1
  EXPECT_EQ(Percentile(values, 0.9), 9.0);            // ceil(0.9 * 10) = 9th
  EXPECT_EQ(Percentile(values, 0.91), 10.0);          // ceil(9.1) = 10th
  EXPECT_EQ(Percentile(values, 0.0), 1.0);            // at least the smallest
  EXPECT_EQ(Percentile(values, 1.0), 10.0);
  EXPECT_EQ(Percentile({}, 0.5), 0.0);
}

}  // namespace
}  // namespace omma
