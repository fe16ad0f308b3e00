#include "image/robust_statistics.h"

#include <algorithm>
#include <cstdlib>

namespace omma {

int ValueAtRank(const std::vector<int64_t>& counts, int64_t rank) {
  int64_t below = 0;
  for (size_t value = 0; value < counts.size(); ++value) {
    below += counts[value];
    if (below > rank) return static_cast<int>(value);
  }
  return static_cast<int>(counts.size()) - 1;
}

HistogramMedianMad MedianAndMad(const std::vector<int64_t>& counts) {
  HistogramMedianMad out;
  for (int64_t c : counts) out.count += c;
  if (out.count == 0) return out;
  const int64_t rank = out.count / 2;
  out.median = ValueAtRank(counts, rank);
  std::vector<int64_t> deviations(counts.size(), 0);
  for (size_t value = 0; value < counts.size(); ++value) {
    deviations[std::abs(static_cast<int>(value) - out.median)] += counts[value];
  }
  out.mad = ValueAtRank(deviations, rank);
  return out;
}

double UpperMedian(std::vector<double>* values) {
  if (values->empty()) return 0.0;
  const auto middle = values->begin() + values->size() / 2;
  std::nth_element(values->begin(), middle, values->end());
  return *middle;
}

}  // namespace omma
