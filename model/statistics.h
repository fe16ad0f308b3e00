// Order statistics shared by the evaluations, the inspection and the
// planner.
#ifndef OMMA_MODEL_STATISTICS_H_
#define OMMA_MODEL_STATISTICS_H_

#include <vector>

namespace omma {

// The middle value, or the mean of the two middle values of an even count;
// 0 for no values.
double Median(std::vector<double> values);

// Nearest rank: the ceil(p n)-th smallest value (at least the smallest),
// p in [0, 1]; 0 for no values.
double Percentile(std::vector<double> values, double p);

}  // namespace omma

#endif  // OMMA_MODEL_STATISTICS_H_
