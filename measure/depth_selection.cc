#include "measure/depth_selection.h"

#include <cmath>
#include <cstdlib>
#include <utility>

namespace omma {
namespace {

// A partner's own peak may lie this many coarse steps from the unit's.
constexpr int kConsistencySteps = 1;
// A pixel's own 3 x 3 neighbourhood needs at least this share of the
// window's mean 3 x 3 variance: a window whose texture lies on one side (a
// surface's border against a flat background) matches that surface, and
// without this test its depth would spread h px into the background.
// (0.05 on paper-default: the depths given where no surface is fall from
// 1.6 % of the pixels with a depth to 0.7 %, at 0.5 % of completeness.)
constexpr float kMinCentreTextureShare = 0.05f;

// Per core pixel, where its partners keep their curves: (partner, index),
// (-1, -1) for none, in the order of the partners.
using CurveSlots = std::array<std::pair<int, int>, kMaxPartners>;

std::vector<CurveSlots> FindCurveSlots(
    size_t cores, const std::vector<SweepPartner>& partners) {
  std::vector<CurveSlots> slots(
      cores,
      {std::make_pair(-1, -1), std::make_pair(-1, -1), std::make_pair(-1, -1)});
  for (size_t pi = 0; pi < partners.size(); ++pi) {
    const SweepPartner& p = partners[pi];
    for (size_t i = 0; i < p.pixels.size(); ++i) {
      auto& s = slots[static_cast<size_t>(p.pixels[i])];
      for (auto& slot : s) {
        if (slot.first < 0) {
          slot = {static_cast<int>(pi), static_cast<int>(i)};
          break;
        }
      }
    }
  }
  return slots;
}

// One pixel's partners' curves, each one's own peak (-1 where it sees no
// hypothesis) and whether it is still in use.
struct PixelCurves {
  std::array<const float*, kMaxPartners> curve{};
  std::array<int, kMaxPartners> own{};
  std::array<bool, kMaxPartners> use{};
};

PixelCurves CurvesOf(const CurveSlots& slots,
                     const std::vector<SweepPartner>& partners,
                     int hypotheses) {
  PixelCurves out;
  for (int s = 0; s < kMaxPartners; ++s) {
    if (slots[s].first < 0) continue;
    const SweepPartner& p = partners[static_cast<size_t>(slots[s].first)];
    out.curve[s] =
        p.curve->data() + static_cast<size_t>(slots[s].second) * hypotheses;
    out.own[s] = -1;
    float own_best = -2.0f;
    for (int k = 0; k < hypotheses; ++k) {
      if (out.curve[s][k] > own_best) {  // false for NaN
        own_best = out.curve[s][k];
        out.own[s] = k;
      }
    }
    out.use[s] = out.own[s] >= 0;
  }
  return out;
}

// k*, the maximum of C(k) over the partners in use, after dropping the
// inconsistent ones (file comment); -1 when no partner sees any
// hypothesis. C(k) is left in `combined`.
int UnitPeak(int hypotheses, double min_zncc, PixelCurves* pixel,
             std::vector<double>* combined) {
  int k_star = -1;
  for (int pass = 0; pass < kMaxPartners; ++pass) {
    k_star = -1;
    double best = -2.0;
    for (int k = 0; k < hypotheses; ++k) {
      double sum = 0.0;
      int seen = 0;
      for (int s = 0; s < kMaxPartners; ++s) {
        if (!pixel->use[s] || std::isnan(pixel->curve[s][k])) continue;
        sum += pixel->curve[s][k];
        ++seen;
      }
      (*combined)[k] = seen > 0 ? sum / seen : -2.0;
      if ((*combined)[k] > best) {
        best = (*combined)[k];
        k_star = k;
      }
    }
    if (k_star < 0) break;
    bool dropped = false;
    for (int s = 0; s < kMaxPartners; ++s) {
      if (!pixel->use[s]) continue;
      const float at_star = pixel->curve[s][k_star];
      if (!(at_star >= min_zncc) ||
          std::abs(pixel->own[s] - k_star) > kConsistencySteps) {
        pixel->use[s] = false;
        dropped = true;
      }
    }
    if (!dropped) break;
  }
  return k_star;
}

// The start b of a kept partner with curve f: its own peak within
// kConsistencySteps of k*, moved to the vertex of the parabola through
// its neighbours (where both see it).
double PartnerStart(const float* f, int k_star, int hypotheses) {
  int k = k_star;
  for (int dk = -kConsistencySteps; dk <= kConsistencySteps; ++dk) {
    const int kk = k_star + dk;
    if (kk >= 0 && kk < hypotheses && f[kk] > f[k]) k = kk;
  }
  double vertex = 0.0;
  if (k > 0 && k + 1 < hypotheses && !std::isnan(f[k - 1]) &&
      !std::isnan(f[k + 1])) {
    vertex = ParabolaVertex(f[k - 1], f[k], f[k + 1]);
  }
  return k + vertex;
}

// The reference window of core pixel c has texture, and not only to one
// side of it (file comment).
bool HasTexture(const ReferenceCore& core, size_t c, double min_variance) {
  const int h = core.window.half;
  const float n = static_cast<float>((2 * h + 1) * (2 * h + 1));
  return !(core.window.variance[c] < min_variance * n ||
           core.centre_variance[c] <
               kMinCentreTextureShare * core.window_local_variance[c]);
}

}  // namespace

std::vector<KeptPartners> SelectPartners(
    const ReferenceCore& core, const std::vector<SweepPartner>& partners,
    int hypotheses, const DepthMapOptions& options, double min_variance) {
  const size_t cores = core.core.size();
  const std::vector<CurveSlots> slots = FindCurveSlots(cores, partners);
  std::vector<KeptPartners> kept(cores);
  std::vector<double> combined(static_cast<size_t>(hypotheses));
  for (size_t c = 0; c < cores; ++c) {
    if (!HasTexture(core, c, min_variance)) continue;
    PixelCurves pixel = CurvesOf(slots[c], partners, hypotheses);
    const int k_star =
        UnitPeak(hypotheses, options.min_zncc, &pixel, &combined);
    if (k_star < 0) continue;
    int count = 0;
    for (int s = 0; s < kMaxPartners; ++s) count += pixel.use[s];
    if (count == 0 || combined[k_star] < options.min_zncc ||
        (count == 1 && combined[k_star] < options.min_zncc_single)) {
      continue;
    }
    for (int s = 0; s < kMaxPartners; ++s) {
      if (!pixel.use[s]) continue;
      kept[c].partners[kept[c].count++] = {
          slots[c][s].first, slots[c][s].second,
          PartnerStart(pixel.curve[s], k_star, hypotheses)};
    }
  }
  return kept;
}

}  // namespace omma
