#include "measure/depth_refinement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "measure/box_sums.h"

namespace omma {
namespace {

// The wide refinement window needs the start surface within this many
// coarse steps over it.
constexpr float kSmoothSteps = 1.0f;
// Fine offsets of the refinement, in coarse steps.
constexpr float kFineOffsets[] = {-0.5f, -0.25f, 0.0f, 0.25f, 0.5f};
constexpr int kFineCount = 5;
// 1 - ZNCC is floored here in the weights.
constexpr double kMinMismatch = 0.005;

using FineCurve = std::array<float, kFineCount>;

// Fills the NaN entries of each of `lines` lines of `length` entries
// (entry i of line l at l * line_step + i * entry_step): first from the
// nearest valid entry before them, then, for those still NaN, after them.
void FillGapsAlongLines(int lines, int length, int line_step, int entry_step,
                        std::vector<float>* field) {
  for (int l = 0; l < lines; ++l) {
    for (int pass = 0; pass < 2; ++pass) {
      float last = std::numeric_limits<float>::quiet_NaN();
      for (int i = 0; i < length; ++i) {
        const int along = pass == 0 ? i : length - 1 - i;
        float& f = (*field)[static_cast<size_t>(l) * line_step +
                            static_cast<size_t>(along) * entry_step];
        if (!std::isnan(f)) {
          last = f;
        } else if (!std::isnan(last)) {
          f = last;
        }
      }
    }
  }
}

// The smooth start surface b~ of partner `pi` over its region (file
// comment), 0 where no pixel keeps it; and per partner pixel the slot of
// its KeptPartners that holds this partner (-1: not kept). False when no
// pixel keeps the partner.
bool StartSurface(const SweepPartner& p, int pi, int h,
                  const std::vector<KeptPartners>& kept, SweepWorkspace* work,
                  std::vector<float>* field, std::vector<int>* kept_slot) {
  const cv::Rect& region = p.region;
  std::vector<float> start(static_cast<size_t>(region.area()), 0.0f);
  std::vector<float> valid(static_cast<size_t>(region.area()), 0.0f);
  kept_slot->assign(p.pixels.size(), -1);
  for (size_t i = 0; i < p.pixels.size(); ++i) {
    const KeptPartners& k = kept[static_cast<size_t>(p.pixels[i])];
    for (int s = 0; s < k.count; ++s) {
      if (k.partners[s].partner == pi) {
        (*kept_slot)[i] = s;
        const size_t q = static_cast<size_t>(p.at[i]);
        start[q] = static_cast<float>(k.partners[s].start);
        valid[q] = 1.0f;
      }
    }
  }
  std::vector<float> sum_start, sum_valid;
  BoxSums(start, region.width, region.height, h, &work->scratch, &sum_start);
  BoxSums(valid, region.width, region.height, h, &work->scratch, &sum_valid);
  field->assign(static_cast<size_t>(region.area()),
                std::numeric_limits<float>::quiet_NaN());
  for (int y = h; y < region.height - h; ++y) {
    for (int x = h; x < region.width - h; ++x) {
      const size_t q = static_cast<size_t>(y) * region.width + x;
      if (sum_valid[q] > 0.5f) (*field)[q] = sum_start[q] / sum_valid[q];
    }
  }
  FillGapsAlongLines(region.height, region.width, region.width, 1, field);
  FillGapsAlongLines(region.width, region.height, 1, region.width, field);
  bool any = false;
  for (float& f : *field) {
    if (std::isnan(f)) {
      f = 0.0f;
    } else {
      any = true;
    }
  }
  return any;
}

// The ZNCC of every partner pixel at the fine offsets about the start
// surface, over the sweep's window (fine) and the wide one (fine_wide).
void FineSweeps(const ReferenceCore& core, const SweepPartner& p,
                const InverseRangeHypotheses& hypotheses,
                const std::vector<float>& field, SweepWorkspace* work,
                std::vector<FineCurve>* fine,
                std::vector<FineCurve>* fine_wide) {
  std::vector<float> hypothesis(field.size()), zncc, zncc_wide;
  fine->resize(p.pixels.size());
  fine_wide->resize(p.pixels.size());
  for (int o = 0; o < kFineCount; ++o) {
    for (size_t q = 0; q < field.size(); ++q) {
      hypothesis[q] = hypotheses.W(field[q] + kFineOffsets[o]);
    }
    SweepZncc(core, p, &hypothesis, 0.0f, work, &zncc, &zncc_wide);
    for (size_t i = 0; i < p.pixels.size(); ++i) {
      (*fine)[i][o] = zncc[i];
      (*fine_wide)[i][o] = zncc_wide[i];
    }
  }
}

// The refined match from a fine curve whose best sample is bracketed:
// `base` the window's mean start, `samples` the window's pixel count.
RefinedMatch BracketedPeak(const FineCurve& curve, int best, double base,
                           float samples) {
  RefinedMatch r;
  const double spacing = kFineOffsets[1] - kFineOffsets[0];
  const double a = curve[best - 1], b = curve[best], d = curve[best + 1];
  r.index = base + kFineOffsets[best] + spacing * ParabolaVertex(a, b, d);
  r.zncc = b;
  const double curvature = -(a - 2.0 * b + d) / (spacing * spacing);
  const double mismatch = std::max(kMinMismatch, 1.0 - b);
  r.weight = samples * std::max(curvature, 1e-6) / mismatch;
  // ZNCC noise: var(index) ~ (1 - rho) / (n * curvature).
  r.sigma_index = std::sqrt(mismatch / (samples * std::max(curvature, 1e-6)));
  return r;
}

// The match of a peak the fine curve does not bracket: the coarse start,
// with the coarse curve's ZNCC at its nearest hypothesis.
RefinedMatch CoarsePeak(const SweepPartner& p, const KeptPartner& k,
                        int hypotheses, float samples) {
  RefinedMatch r;
  const int kc = static_cast<int>(std::lround(k.start));
  const float b = (*p.curve)[static_cast<size_t>(k.index) * hypotheses +
                             std::clamp(kc, 0, hypotheses - 1)];
  r.index = k.start;
  r.zncc = std::isnan(b) ? 0.0 : b;
  r.weight = samples / std::max(kMinMismatch, 1.0 - r.zncc);
  r.sigma_index = 0.5;
  return r;
}

// Partner `pi`'s refined matches (file comment) into `refined`.
void RefinePartner(const ReferenceCore& core,
                   const std::vector<SweepPartner>& partners, size_t pi,
                   const InverseRangeHypotheses& hypotheses,
                   const std::vector<KeptPartners>& kept, SweepWorkspace* work,
                   std::vector<RefinedMatches>* refined) {
  const SweepPartner& p = partners[pi];
  const cv::Rect& region = p.region;
  const int h = core.window.half, big = core.wide_window.half;
  std::vector<float> field;
  std::vector<int> kept_slot;
  if (!StartSurface(p, static_cast<int>(pi), h, kept, work, &field,
                    &kept_slot)) {
    return;
  }
  // Where the start surface is smooth over the wide window (its inverse
  // ranges within kSmoothSteps), the wide window refines; near a depth
  // edge the sweep's window does.
  cv::Mat field_image(region.height, region.width, CV_32FC1, field.data());
  cv::Mat field_max, field_min;
  const cv::Mat wide = cv::getStructuringElement(
      cv::MORPH_RECT, cv::Size(2 * big + 1, 2 * big + 1));
  cv::dilate(field_image, field_max, wide);
  cv::erode(field_image, field_min, wide);
  std::vector<float> mean_small, mean_big;
  BoxSums(field, region.width, region.height, h, &work->scratch, &mean_small);
  BoxSums(field, region.width, region.height, big, &work->scratch, &mean_big);
  std::vector<FineCurve> fine, fine_big;
  FineSweeps(core, p, hypotheses, field, work, &fine, &fine_big);
  const float n = static_cast<float>((2 * h + 1) * (2 * h + 1));
  const float n_big = static_cast<float>((2 * big + 1) * (2 * big + 1));
  for (size_t i = 0; i < p.pixels.size(); ++i) {
    if (kept_slot[i] < 0) continue;
    const int c = p.pixels[i];
    const int q = p.at[i];
    const bool smooth =
        field_max.at<float>(q / region.width, q % region.width) -
            field_min.at<float>(q / region.width, q % region.width) <=
        kSmoothSteps;
    bool wide_seen = smooth;
    for (int o = 0; o < kFineCount && wide_seen; ++o) {
      wide_seen = !std::isnan(fine_big[i][o]);
    }
    const FineCurve& curve = wide_seen ? fine_big[i] : fine[i];
    const float samples = wide_seen ? n_big : n;
    const double base = (wide_seen ? mean_big[q] : mean_small[q]) / samples;
    int best = -1;
    for (int o = 0; o < kFineCount; ++o) {
      if (!std::isnan(curve[o]) && (best < 0 || curve[o] > curve[best])) {
        best = o;
      }
    }
    const bool bracketed = best > 0 && best + 1 < kFineCount &&
                           !std::isnan(curve[best - 1]) &&
                           !std::isnan(curve[best + 1]);
    (*refined)[static_cast<size_t>(c)][kept_slot[i]] =
        bracketed
            ? BracketedPeak(curve, best, base, samples)
            : CoarsePeak(p, kept[static_cast<size_t>(c)].partners[kept_slot[i]],
                         hypotheses.count, n);
  }
}

}  // namespace

std::vector<RefinedMatches> RefineMatches(
    const ReferenceCore& core, const std::vector<SweepPartner>& partners,
    const InverseRangeHypotheses& hypotheses,
    const std::vector<KeptPartners>& kept, SweepWorkspace* work) {
  std::vector<RefinedMatches> refined(core.core.size());
  for (size_t pi = 0; pi < partners.size(); ++pi) {
    RefinePartner(core, partners, pi, hypotheses, kept, work, &refined);
  }
  return refined;
}

}  // namespace omma
