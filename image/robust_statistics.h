// Robust statistics shared by detection and measurement: the median and
// the median absolute deviation (MAD), exact for integer pixel values from
// their histogram, and the MAD's Gaussian scale.
#ifndef OMMA_IMAGE_ROBUST_STATISTICS_H_
#define OMMA_IMAGE_ROBUST_STATISTICS_H_

#include <cstdint>
#include <vector>

namespace omma {

// sigma = kMadToSigma * MAD for Gaussian samples (1 / Phi^-1(3/4)).
constexpr double kMadToSigma = 1.4826;

// The value of 0-based rank `rank` in a histogram of the integer values
// 0 .. counts.size() - 1 (the largest value when rank >= the total).
int ValueAtRank(const std::vector<int64_t>& counts, int64_t rank);

// Median and MAD of the values a histogram counts: the median is the
// value of rank n/2 (0-based; the upper middle one for even n), the MAD
// likewise the value of rank n/2 of |value - median|. Zero when n = 0.
struct HistogramMedianMad {
  int64_t count = 0;
  int median = 0;
  int mad = 0;
};
HistogramMedianMad MedianAndMad(const std::vector<int64_t>& counts);

// The value of rank n/2 (0-based) of `values`, reordering them; 0 for none.
double UpperMedian(std::vector<double>* values);

}  // namespace omma

#endif  // OMMA_IMAGE_ROBUST_STATISTICS_H_
