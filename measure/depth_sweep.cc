#include "measure/depth_sweep.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "measure/box_sums.h"
#include "model/lens_models.h"

namespace omma {
namespace {

// A partner's pixel must lie this far (px) inside its disc beyond the
// window's half-width.
constexpr double kPartnerMarginPx = 1.0;

// The core pixels whose unit holds partner j (into partner->pixels) and
// their bounding box in upright pixels; false when there is none.
bool FindPartnerPixels(const ReferenceCore& core, int j, cv::Rect* box,
                       SweepPartner* partner) {
  int x0 = std::numeric_limits<int>::max(), y0 = x0, x1 = -1, y1 = -1;
  for (size_t c = 0; c < core.core.size(); ++c) {
    const auto& list = core.unit_partners[c];
    if (std::find(list.begin(), list.end(), j) == list.end()) continue;
    partner->pixels.push_back(static_cast<int>(c));
    const int x = core.X(c);
    const int y = core.Y(c);
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  }
  *box = cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
  return !partner->pixels.empty();
}

// R r and the reference level of every region pixel.
void RotateRays(const ReferenceCore& core, SweepPartner* p) {
  const Eigen::Matrix3f rotation = p->pose.RotationMatrix().cast<float>();
  const size_t area = static_cast<size_t>(p->region.area());
  p->ax.resize(area);
  p->ay.resize(area);
  p->az.resize(area);
  p->reference.resize(area);
  for (int y = p->region.y; y < p->region.br().y; ++y) {
    for (int x = p->region.x; x < p->region.br().x; ++x) {
      const size_t q = static_cast<size_t>(y - p->region.y) * p->region.width +
                       (x - p->region.x);
      const size_t i = core.RoiIndex(x, y);
      const Eigen::Vector3f a = rotation * core.rays[i];
      p->ax[q] = a.x();
      p->ay[q] = a.y();
      p->az[q] = a.z();
      p->reference[q] = core.reference[i];
    }
  }
}

// Per region row r: the columns the windows of half-width `half` of the
// needed pixels in rows r - half .. r + half cover, from each row's first
// and last needed column.
std::vector<std::pair<int, int>> WindowSpans(const cv::Rect& region,
                                             const std::vector<int>& row_lo,
                                             const std::vector<int>& row_hi,
                                             int half) {
  std::vector<std::pair<int, int>> out(static_cast<size_t>(region.height),
                                       {0, -1});
  for (int r = 0; r < region.height; ++r) {
    int lo = region.width, hi = -1;
    for (int y = std::max(0, r - half);
         y <= std::min(region.height - 1, r + half); ++y) {
      lo = std::min(lo, row_lo[static_cast<size_t>(y)]);
      hi = std::max(hi, row_hi[static_cast<size_t>(y)]);
    }
    if (hi >= lo) {
      out[static_cast<size_t>(r)] = {std::max(0, lo - half),
                                     std::min(region.width - 1, hi + half)};
    }
  }
  return out;
}

// The needed pixels' region indices and the rows' spans.
void FindSpans(const ReferenceCore& core, SweepPartner* p) {
  const cv::Rect& region = p->region;
  std::vector<int> row_lo(static_cast<size_t>(region.height), region.width);
  std::vector<int> row_hi(static_cast<size_t>(region.height), -1);
  for (int c : p->pixels) {
    const int x = core.X(static_cast<size_t>(c)) - region.x;
    const int y = core.Y(static_cast<size_t>(c)) - region.y;
    p->at.push_back(y * region.width + x);
    row_lo[static_cast<size_t>(y)] =
        std::min(row_lo[static_cast<size_t>(y)], x);
    row_hi[static_cast<size_t>(y)] =
        std::max(row_hi[static_cast<size_t>(y)], x);
  }
  p->spans = WindowSpans(region, row_lo, row_hi, core.window.half);
  p->fine_spans = WindowSpans(region, row_lo, row_hi, core.wide_window.half);
}

// Pixels of the points a + w t, w per point (kField: w[i]) or one w[0].
// flatten: the lens model is inlined, so the loop vectorises (for the
// branch-free models; a failed projection adds NaN, as GCC 12 would not
// vectorise a select). A pixel the model cannot give is NaN.
template <typename Model, bool kField>
__attribute__((flatten)) void ProjectRow(
    const float* intrinsics, const float* __restrict ax,
    const float* __restrict ay, const float* __restrict az,
    const float* __restrict w, float tx, float ty, float tz, int n,
    float* __restrict px, float* __restrict py) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < n; ++i) {
    const float wq = kField ? w[i] : w[0];
    const float point[3] = {ax[i] + wq * tx, ay[i] + wq * ty, az[i] + wq * tz};
    float pixel[2] = {0.0f, 0.0f};
    const float invalid =
        Model::Project(intrinsics, point, pixel) ? 0.0f : kNaN;
    px[i] = pixel[0] + invalid;
    py[i] = pixel[1] + invalid;
  }
}

// J, J^2 and I J at every span pixel of the region for the hypotheses
// (`field` per region pixel, else the constant w), and the squared
// distance of J's pixel from the partner's disc centre (FLT_MAX, and
// J = 0, where the pixel lies outside the partner's window).
void SampleHypotheses(const SweepPartner& partner,
                      const std::vector<std::pair<int, int>>& spans,
                      const std::vector<float>* field, float w,
                      SweepWorkspace* ws) {
  const cv::Rect& region = partner.region;
  const EyeGeometry& g = *partner.geometry;
  const float* intrinsics = g.intrinsics_f.data();
  const float limit = static_cast<float>(g.window_size - 1) - 1e-3f;
  const float cx = static_cast<float>(g.disc_centre.x());
  const float cy = static_cast<float>(g.disc_centre.y());
  const float tx = partner.translation.x(), ty = partner.translation.y(),
              tz = partner.translation.z();
  const float* image = partner.image->ptr<float>(0);
  const size_t stride = partner.image->step1();
  float* px = ws->px.data();
  float* py = ws->py.data();
  for (int ry = 0; ry < region.height; ++ry) {
    const auto [first, last] = spans[static_cast<size_t>(ry)];
    if (first > last) continue;
    const size_t base = static_cast<size_t>(ry) * region.width + first;
    const int n = last - first + 1;
    const float* ax = &partner.ax[base];
    const float* ay = &partner.ay[base];
    const float* az = &partner.az[base];
    const float* wf = field != nullptr ? &(*field)[base] : nullptr;
    // The partner's pixel of every hypothesis point: R r + w t projected
    // (the hypotheses lie in front of the partner: z > 0.9).
    VisitLensModel(g.lens_model, [&](auto model) {
      using Model = decltype(model);
      if (wf != nullptr) {
        ProjectRow<Model, true>(intrinsics, ax, ay, az, wf, tx, ty, tz, n, px,
                                py);
      } else {
        ProjectRow<Model, false>(intrinsics, ax, ay, az, &w, tx, ty, tz, n, px,
                                 py);
      }
    });
    float* j = &ws->j[base];
    float* jj = &ws->jj[base];
    float* ij = &ws->ij[base];
    float* distance2 = &ws->distance2[base];
    const float* reference = &partner.reference[base];
    for (int i = 0; i < n; ++i) {
      const float x = px[i], y = py[i];
      if (!(x >= 0.0f && y >= 0.0f && x < limit && y < limit)) {
        j[i] = jj[i] = ij[i] = 0.0f;
        distance2[i] = FLT_MAX;
        continue;
      }
      const float dx = x - cx, dy = y - cy;
      distance2[i] = dx * dx + dy * dy;
      const float value = SampleBilinear(image, stride, x, y);
      j[i] = value;
      jj[i] = value * value;
      ij[i] = value * reference[i];
    }
  }
}

// The ZNCC (file comment) over the window `moments` describes, from the
// sampled J, J^2 and I J, at every pixel of the partner into `target`.
void WindowZncc(const SweepPartner& partner,
                const std::vector<std::pair<int, int>>& spans,
                const WindowMoments& moments, SweepWorkspace* ws,
                std::vector<float>* target) {
  const cv::Rect& region = partner.region;
  const size_t count = static_cast<size_t>(region.area());
  const int half = moments.half;
  BoxSums3(ws->j.data(), ws->jj.data(), ws->ij.data(), region.width,
           region.height, half, spans, &ws->scratch, &ws->sums);
  const float* s_j = ws->sums.data();
  const float* s_jj = s_j + count;
  const float* s_ij = s_jj + count;
  const float inner = static_cast<float>(partner.geometry->disc_radius - half -
                                         kPartnerMarginPx);
  const float inner2 = inner * inner;
  const float nf = static_cast<float>((2 * half + 1) * (2 * half + 1));
  target->resize(partner.pixels.size());
  for (size_t i = 0; i < partner.pixels.size(); ++i) {
    const int c = partner.pixels[i];
    const size_t q = static_cast<size_t>(partner.at[i]);
    if (!(ws->distance2[q] <= inner2)) {
      (*target)[i] = std::numeric_limits<float>::quiet_NaN();
      continue;
    }
    const float var_j = s_jj[q] - s_j[q] * s_j[q] / nf;
    const float cross = s_ij[q] - moments.sum[c] * s_j[q] / nf;
    const float denominator = moments.variance[c] * var_j;
    (*target)[i] = denominator > 0.0f ? cross / std::sqrt(denominator) : 0.0f;
  }
}

}  // namespace

std::vector<SweepPartner> PrepareSweepPartners(
    const ReferenceCore& core, const Panorama& panorama,
    const Triangulator& triangulator, const std::vector<cv::Mat>& images) {
  const int wide_half = core.wide_window.half;
  std::vector<SweepPartner> partners;
  for (int j : panorama.neighbours(core.eye)) {
    const EyeGeometry& g = panorama.eye(j);
    if (!g.calibrated) continue;
    SweepPartner p;
    p.eye = j;
    p.geometry = &g;
    p.image = &images[static_cast<size_t>(j - 1)];
    try {
      p.pose = triangulator.EyeFromReference(j, core.eye);
    } catch (const std::invalid_argument&) {
      continue;  // an uncalibrated pair: this partner cannot help
    }
    p.translation = p.pose.translation().cast<float>();
    cv::Rect box;
    if (!FindPartnerPixels(core, j, &box, &p)) continue;
    p.region = cv::Rect(box.x - wide_half, box.y - wide_half,
                        box.width + 2 * wide_half, box.height + 2 * wide_half) &
               core.roi;
    RotateRays(core, &p);
    FindSpans(core, &p);
    partners.push_back(std::move(p));
  }
  return partners;
}

InverseRangeHypotheses SpaceHypotheses(
    const std::vector<SweepPartner>& partners, const DepthMapOptions& options) {
  double fastest = 0.0;
  for (const SweepPartner& p : partners) {
    // |dp/dw| <= f |t|: the image shift per unit inverse range.
    const EyeGeometry& g = *p.geometry;
    fastest = std::max(fastest, std::max(g.intrinsics[0], g.intrinsics[1]) *
                                    p.pose.translation().norm());
  }
  InverseRangeHypotheses out;
  out.w_step = fastest > 0.0 ? options.sweep_step_px / fastest : 1.0;
  // One step beyond each end of the range, so that a peak at an end is
  // bracketed by its neighbours for the parabola (on paper-default a
  // 10-30 m scene lies within one step of 1 / max_range).
  out.w_min = 1.0 / options.max_range_mm - out.w_step;
  const double w_max = 1.0 / options.min_range_mm + out.w_step;
  out.count = static_cast<int>(std::ceil((w_max - out.w_min) / out.w_step)) + 1;
  return out;
}

void SweepZncc(const ReferenceCore& core, const SweepPartner& partner,
               const std::vector<float>* field, float w, SweepWorkspace* work,
               std::vector<float>* out, std::vector<float>* wide) {
  const std::vector<std::pair<int, int>>& spans =
      wide != nullptr ? partner.fine_spans : partner.spans;
  const cv::Rect& region = partner.region;
  const size_t count = static_cast<size_t>(region.area());
  GrowTo(&work->j, count);
  GrowTo(&work->jj, count);
  GrowTo(&work->ij, count);
  GrowTo(&work->distance2, count);
  GrowTo(&work->px, static_cast<size_t>(region.width));
  GrowTo(&work->py, static_cast<size_t>(region.width));
  SampleHypotheses(partner, spans, field, w, work);
  WindowZncc(partner, spans, core.window, work, out);
  if (wide != nullptr) WindowZncc(partner, spans, core.wide_window, work, wide);
}

void CoarseSweep(const ReferenceCore& core,
                 const InverseRangeHypotheses& hypotheses, SweepWorkspace* work,
                 std::vector<SweepPartner>* partners) {
  const int count = hypotheses.count;
  std::vector<float> zncc;
  if (work->curves.size() < partners->size()) {
    work->curves.resize(partners->size());
  }
  for (size_t pi = 0; pi < partners->size(); ++pi) {
    SweepPartner& p = (*partners)[pi];
    p.curve = &work->curves[pi];
    GrowTo(p.curve, p.pixels.size() * count);
    for (int k = 0; k < count; ++k) {
      SweepZncc(core, p, nullptr, hypotheses.W(k), work, &zncc);
      float* curve = p.curve->data();
      for (size_t i = 0; i < p.pixels.size(); ++i) {
        curve[i * count + k] = zncc[i];
      }
    }
  }
}

}  // namespace omma
