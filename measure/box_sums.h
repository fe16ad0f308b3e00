// Box sums (moving-window sums) of planar float arrays, the depth map's
// window statistics (depth_map.h): the sum over the (2h + 1)^2 window
// centred on every entry, by one horizontal and one vertical running sum
// (O(1) per entry whatever h). Arrays are row-major, width x height,
// entry (x, y) at y * width + x.
#ifndef OMMA_MEASURE_BOX_SUMS_H_
#define OMMA_MEASURE_BOX_SUMS_H_

#include <cstddef>
#include <utility>
#include <vector>

namespace omma {

// Grows `v` to at least n elements, the new ones zero (never shrinks: the
// depth map's workspaces keep their memory from eye to eye).
template <typename T>
void GrowTo(std::vector<T>* v, size_t n) {
  if (v->size() < n) v->resize(n, T(0));
}

// Box sums of half-width h of `in` into `out` (grown to width x height);
// only entries at least h from every border are written, the rest of `out`
// is left as it was. `scratch` holds the horizontal pass.
void BoxSums(const std::vector<float>& in, int width, int height, int h,
             std::vector<float>* scratch, std::vector<float>* out);

// Box sums of half-width h of three arrays a, b, c at once, into `out` as
// three planes (a's, b's, c's; grown to 3 x width x height). Only the
// columns [first + h, last - h] of each row's span spans[y] = (first,
// last) are summed across (the windows of the pixels a sweep reads lie
// there); the vertical pass runs over every column (cheap, vectorised)
// and its entries outside those columns are meaningless but finite. An
// entry is valid where every row of its window has it inside its span.
void BoxSums3(const float* a, const float* b, const float* c, int width,
              int height, int h, const std::vector<std::pair<int, int>>& spans,
              std::vector<float>* scratch, std::vector<float>* out);

}  // namespace omma

#endif  // OMMA_MEASURE_BOX_SUMS_H_
