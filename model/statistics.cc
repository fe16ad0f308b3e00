#include "model/statistics.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>

namespace omma {
namespace {

// x(rank) of the values (reordered), rank < values->size().
double ValueOfRank(std::vector<double>* values, size_t rank) {
  std::nth_element(values->begin(), values->begin() + rank, values->end());
  return (*values)[rank];
}

std::vector<double> Magnitudes(const std::vector<double>& residuals) {
  std::vector<double> magnitudes(residuals.size());
  std::transform(residuals.begin(), residuals.end(), magnitudes.begin(),
                 [](double r) { return std::abs(r); });
  return magnitudes;
}

}  // namespace

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t middle = values.size() / 2;
  const double upper = ValueOfRank(&values, middle);
  if (values.size() % 2 == 1) return upper;
  // nth_element leaves the values below x(n/2) in front of it.
  return 0.5 *
         (upper + *std::max_element(values.begin(), values.begin() + middle));
}

double UpperMedian(std::vector<double> values) {
  if (values.empty()) return 0.0;
  return ValueOfRank(&values, values.size() / 2);
}

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  const size_t rank = std::clamp<size_t>(
      static_cast<size_t>(std::ceil(p * static_cast<double>(values.size()))), 1,
      values.size());
  return ValueOfRank(&values, rank - 1);
}

double LowerQuantile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  const size_t rank =
      std::min(static_cast<size_t>(p * static_cast<double>(values.size() - 1)),
               values.size() - 1);
  return ValueOfRank(&values, rank);
}

double MadSigmaAboutZero(const std::vector<double>& residuals) {
  return kMadToSigma * Median(Magnitudes(residuals));
}

double UpperMadSigmaAboutZero(const std::vector<double>& residuals) {
  return kMadToSigma * UpperMedian(Magnitudes(residuals));
}

int HistogramValueAtRank(const std::vector<int64_t>& counts, int64_t rank) {
  int64_t below = 0;
  for (size_t value = 0; value < counts.size(); ++value) {
    below += counts[value];
    if (below > rank) return static_cast<int>(value);
  }
  return static_cast<int>(counts.size()) - 1;
}

HistogramMedianMad HistogramUpperMedianAndMad(
    const std::vector<int64_t>& counts) {
  HistogramMedianMad out;
  for (int64_t c : counts) out.count += c;
  if (out.count == 0) return out;
  const int64_t rank = out.count / 2;
  out.median = HistogramValueAtRank(counts, rank);
  std::vector<int64_t> deviations(counts.size(), 0);
  for (size_t value = 0; value < counts.size(); ++value) {
    deviations[std::abs(static_cast<int>(value) - out.median)] += counts[value];
  }
  out.mad = HistogramValueAtRank(deviations, rank);
  return out;
}

}  // namespace omma
