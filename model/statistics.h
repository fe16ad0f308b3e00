// Order statistics and robust spreads: the one module every layer takes
// its medians, percentiles and MAD sigmas from.
//
// Rank conventions, for n values sorted ascending x(0) <= ... <= x(n-1)
// (0-based ranks):
//   Median(v)            x(n/2) for odd n, (x(n/2-1) + x(n/2)) / 2 for even n
//   UpperMedian(v)       x(n/2) for every n: the upper of the two middle
//                        values of an even count, always one of the values
//   Percentile(v, p)     nearest rank: x(ceil(p n) - 1), at least x(0)
//   LowerQuantile(v, p)  x(floor(p (n - 1))) (numpy's "lower" quantile)
// Each is 0 for no values. They take the values by value and reorder their
// copy (std::nth_element), so pass std::move(v) when v is not needed after.
#ifndef OMMA_MODEL_STATISTICS_H_
#define OMMA_MODEL_STATISTICS_H_

#include <cstdint>
#include <vector>

namespace omma {

double Median(std::vector<double> values);
double UpperMedian(std::vector<double> values);
// p in [0, 1].
double Percentile(std::vector<double> values, double p);
double LowerQuantile(std::vector<double> values, double p);

// sigma = kMadToSigma * MAD for Gaussian samples (1 / Phi^-1(3/4)).
constexpr double kMadToSigma = 1.4826;

// The Gaussian sigma of residuals that are zero-mean by construction, from
// their median absolute deviation about 0: kMadToSigma * Median(|r|), or
// with UpperMedian(|r|). 0 for no residuals.
double MadSigmaAboutZero(const std::vector<double>& residuals);
double UpperMadSigmaAboutZero(const std::vector<double>& residuals);

// Histograms of the integers 0 .. counts.size() - 1 (counts[v] of value v),
// exact for integer pixel levels without sorting the pixels.

// The value of 0-based rank `rank` (the largest value when rank >= the
// total).
int HistogramValueAtRank(const std::vector<int64_t>& counts, int64_t rank);

// The UpperMedian of the counted values and, likewise of rank n/2, their
// MAD: the upper median of |value - median|. Zero when n = 0.
struct HistogramMedianMad {
  int64_t count = 0;
  int median = 0;
  int mad = 0;
};
HistogramMedianMad HistogramUpperMedianAndMad(
    const std::vector<int64_t>& counts);

}  // namespace omma

#endif  // OMMA_MODEL_STATISTICS_H_
