// Each rank convention of model/statistics.h on odd and even counts and on
// no values, the MAD sigmas, and the histogram statistics against the same
// convention on the sorted values.
#include "model/statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace omma {
namespace {

// 10, 9, ..., 1: unsorted, so that a convention that forgot to select
// would read the wrong element.
std::vector<double> TenToOne() {
  std::vector<double> values;
  for (int i = 10; i >= 1; --i) values.push_back(i);
  return values;
}

TEST(StatisticsTest, MedianIsTheMiddleOrTheMeanOfTheTwoMiddleValues) {
  EXPECT_EQ(Median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(Median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(Median({7.0}), 7.0);
  EXPECT_EQ(Median({}), 0.0);
}

TEST(StatisticsTest, UpperMedianIsTheValueOfRankHalfTheCount) {
  EXPECT_EQ(UpperMedian({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(UpperMedian({4.0, 1.0, 3.0, 2.0}), 3.0);  // not 2.5
  EXPECT_EQ(UpperMedian({7.0}), 7.0);
  EXPECT_EQ(UpperMedian({}), 0.0);
}

TEST(StatisticsTest, PercentileIsTheNearestRank) {
  const std::vector<double> values = TenToOne();
  EXPECT_EQ(Percentile(values, 0.9), 9.0);    // ceil(0.9 * 10) = 9th
  EXPECT_EQ(Percentile(values, 0.91), 10.0);  // ceil(9.1) = 10th
  EXPECT_EQ(Percentile(values, 0.0), 1.0);    // at least the smallest
  EXPECT_EQ(Percentile(values, 1.0), 10.0);
  EXPECT_EQ(Percentile({5.0, 1.0, 3.0}, 0.5), 3.0);  // ceil(1.5) = 2nd
  EXPECT_EQ(Percentile({}, 0.5), 0.0);
}

TEST(StatisticsTest, LowerQuantileIsRankFloorOfPTimesNMinusOne) {
  const std::vector<double> values = TenToOne();
  EXPECT_EQ(LowerQuantile(values, 0.5), 5.0);   // floor(4.5) = rank 4
  EXPECT_EQ(LowerQuantile(values, 0.99), 9.0);  // floor(8.91) = rank 8
  EXPECT_EQ(LowerQuantile(values, 0.0), 1.0);
  EXPECT_EQ(LowerQuantile(values, 1.0), 10.0);
  EXPECT_EQ(LowerQuantile({5.0, 1.0, 3.0}, 0.5), 3.0);  // rank 1 of 3
  EXPECT_EQ(LowerQuantile({}, 0.5), 0.0);
}

TEST(StatisticsTest, MadSigmasScaleTheMedianMagnitudeAboutZero) {
  // Magnitudes 1, 2, 3, 4: median 2.5, upper median 3.
  const std::vector<double> even = {-4.0, 1.0, -2.0, 3.0};
  EXPECT_DOUBLE_EQ(MadSigmaAboutZero(even), kMadToSigma * 2.5);
  EXPECT_DOUBLE_EQ(UpperMadSigmaAboutZero(even), kMadToSigma * 3.0);
  const std::vector<double> odd = {-4.0, 1.0, -2.0};
  EXPECT_DOUBLE_EQ(MadSigmaAboutZero(odd), kMadToSigma * 2.0);
  EXPECT_DOUBLE_EQ(UpperMadSigmaAboutZero(odd), kMadToSigma * 2.0);
  EXPECT_EQ(MadSigmaAboutZero({}), 0.0);
  EXPECT_EQ(UpperMadSigmaAboutZero({}), 0.0);
}

// Gaussian noise of sigma 5 about 0: kMadToSigma makes the MAD a sigma.
TEST(StatisticsTest, MadSigmaOfGaussianResidualsIsTheirSigma) {
  constexpr double kSigma = 5.0;
  constexpr int kCount = 100000;
  // The MAD's relative standard error is about 1.17 / sqrt(n): 0.4 %.
  constexpr double kRelativeTolerance = 0.015;
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, kSigma);
  std::vector<double> residuals(kCount);
  for (double& r : residuals) r = normal(rng);
  EXPECT_NEAR(UpperMadSigmaAboutZero(residuals), kSigma,
              kRelativeTolerance * kSigma);
}

TEST(StatisticsTest, HistogramValueAtRank) {
  const std::vector<int64_t> counts = {1, 0, 2, 1};  // values 0, 2, 2, 3
  EXPECT_EQ(HistogramValueAtRank(counts, 0), 0);
  EXPECT_EQ(HistogramValueAtRank(counts, 1), 2);
  EXPECT_EQ(HistogramValueAtRank(counts, 2), 2);
  EXPECT_EQ(HistogramValueAtRank(counts, 3), 3);
  EXPECT_EQ(HistogramValueAtRank(counts, 4), 3);  // beyond: the largest
}

// The histogram's median and MAD are UpperMedian of the values and of
// |value - median|, for odd and even counts.
TEST(StatisticsTest, HistogramMedianAndMadAgreeWithTheSortedValues) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> level(0, 255);
  for (int count : {1, 2, 5, 6, 999, 1000}) {
    std::vector<int64_t> counts(256, 0);
    std::vector<double> values;
    for (int i = 0; i < count; ++i) {
      const int v = level(rng);
      ++counts[v];
      values.push_back(v);
    }
    const HistogramMedianMad histogram = HistogramUpperMedianAndMad(counts);
    const double median = UpperMedian(values);
    std::vector<double> deviations;
    for (double v : values) deviations.push_back(std::abs(v - median));
    EXPECT_EQ(histogram.count, count);
    EXPECT_EQ(histogram.median, median) << count << " values";
    EXPECT_EQ(histogram.mad, UpperMedian(deviations)) << count << " values";
  }
  // Values 0, 1, 1, 2, 10: median 1 (rank 2), deviations 1, 0, 0, 1, 9 ->
  // MAD 1.
  std::vector<int64_t> counts(11, 0);
  counts[0] = 1;
  counts[1] = 2;
  counts[2] = 1;
  counts[10] = 1;
  const HistogramMedianMad statistics = HistogramUpperMedianAndMad(counts);
  EXPECT_EQ(statistics.count, 5);
  EXPECT_EQ(statistics.median, 1);
  EXPECT_EQ(statistics.mad, 1);
  EXPECT_EQ(HistogramUpperMedianAndMad(std::vector<int64_t>(4, 0)).count, 0);
}

}  // namespace
}  // namespace omma
