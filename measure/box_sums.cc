#include "measure/box_sums.h"

namespace omma {

void BoxSums(const std::vector<float>& in, int width, int height, int h,
             std::vector<float>* scratch, std::vector<float>* out) {
  const size_t size = static_cast<size_t>(width) * height;
  GrowTo(scratch, size);
  GrowTo(out, size);
  const int n = 2 * h + 1;
  if (width < n || height < n) return;
  for (int y = 0; y < height; ++y) {
    const float* row = &in[static_cast<size_t>(y) * width];
    float* target = &(*scratch)[static_cast<size_t>(y) * width];
    float sum = 0.0f;
    for (int x = 0; x < n; ++x) sum += row[x];
    target[h] = sum;
    for (int x = h + 1; x < width - h; ++x) {
      sum += row[x + h] - row[x - h - 1];
      target[x] = sum;
    }
  }
  std::vector<float> column(static_cast<size_t>(width), 0.0f);
  for (int y = 0; y < n; ++y) {
    const float* row = &(*scratch)[static_cast<size_t>(y) * width];
    for (int x = h; x < width - h; ++x) column[x] += row[x];
  }
  for (int y = h; y < height - h; ++y) {
    if (y > h) {
      const float* add = &(*scratch)[static_cast<size_t>(y + h) * width];
      const float* sub = &(*scratch)[static_cast<size_t>(y - h - 1) * width];
      for (int x = h; x < width - h; ++x) column[x] += add[x] - sub[x];
    }
    float* target = &(*out)[static_cast<size_t>(y) * width];
    for (int x = h; x < width - h; ++x) target[x] = column[x];
  }
}

void BoxSums3(const float* a, const float* b, const float* c, int width,
              int height, int h, const std::vector<std::pair<int, int>>& spans,
              std::vector<float>* scratch, std::vector<float>* out) {
  const size_t size = static_cast<size_t>(width) * height;
  GrowTo(scratch, 3 * size);
  GrowTo(out, 3 * size);
  float* ha = scratch->data();
  float* hb = ha + size;
  float* hc = hb + size;
  for (int y = 0; y < height; ++y) {
    const auto [first, last] = spans[static_cast<size_t>(y)];
    if (last - first < 2 * h) continue;
    const size_t row = static_cast<size_t>(y) * width;
    float sa = 0.0f, sb = 0.0f, sc = 0.0f;
    for (int x = first; x <= first + 2 * h; ++x) {
      sa += a[row + x];
      sb += b[row + x];
      sc += c[row + x];
    }
    ha[row + first + h] = sa;
    hb[row + first + h] = sb;
    hc[row + first + h] = sc;
    for (int x = first + h + 1; x <= last - h; ++x) {
      sa += a[row + x + h] - a[row + x - h - 1];
      sb += b[row + x + h] - b[row + x - h - 1];
      sc += c[row + x + h] - c[row + x - h - 1];
      ha[row + x] = sa;
      hb[row + x] = sb;
      hc[row + x] = sc;
    }
  }
  const int n = 2 * h + 1;
  if (height < n) return;
  for (int channel = 0; channel < 3; ++channel) {
    const float* in = scratch->data() + channel * size;
    float* target = out->data() + channel * size;
    std::vector<float> column(static_cast<size_t>(width), 0.0f);
    for (int y = 0; y < n; ++y) {
      const float* row = in + static_cast<size_t>(y) * width;
      for (int x = 0; x < width; ++x) column[x] += row[x];
    }
    for (int y = h; y < height - h; ++y) {
      if (y > h) {
        const float* add = in + static_cast<size_t>(y + h) * width;
        const float* sub = in + static_cast<size_t>(y - h - 1) * width;
        for (int x = 0; x < width; ++x) column[x] += add[x] - sub[x];
      }
      float* row = target + static_cast<size_t>(y) * width;
      for (int x = 0; x < width; ++x) row[x] = column[x];
    }
  }
}

}  // namespace omma
