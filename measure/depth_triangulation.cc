#include "measure/depth_triangulation.h"

#include <algorithm>
#include <limits>
#include <optional>

namespace omma {
namespace {

// The reference eye's own pixel sigma in a kept correspondence (px).
constexpr double kReferenceSigmaPx = 0.01;
// A partner's sigma in a kept correspondence is at least this (px).
constexpr double kMinPartnerSigmaPx = 1e-4;

// A matched pixel's ranges (mm, per method) and confidence; false when a
// partner's refined w is not positive.
bool PixelRanges(const KeptPartners& kept, const RefinedMatches& refined,
                 const InverseRangeHypotheses& hypotheses,
                 const std::vector<TriangulationMethod>& methods,
                 std::vector<double>* ranges, double* confidence) {
  double mean_range = 0.0, weighted_w = 0.0, weights = 0.0, zncc_sum = 0.0;
  bool finite = true;
  for (int s = 0; s < kept.count; ++s) {
    const RefinedMatch& r = refined[s];
    const double w = hypotheses.W(r.index);
    if (!(w > 0.0)) finite = false;
    mean_range += 1.0 / w;
    weighted_w += r.weight * w;
    weights += r.weight;
    zncc_sum += r.zncc;
  }
  if (!finite) return false;
  mean_range /= kept.count;
  ranges->clear();
  for (TriangulationMethod method : methods) {
    ranges->push_back(method == TriangulationMethod::kNView
                          ? weights / weighted_w
                          : mean_range);
  }
  *confidence = zncc_sum / kept.count;
  return true;
}

// Core pixel c's correspondences (depth_triangulation.h's
// TriangulateCore).
PixelCorrespondence Correspondence(const Calibration& calibration,
                                   const ReferenceCore& core, size_t c,
                                   const std::vector<SweepPartner>& partners,
                                   const InverseRangeHypotheses& hypotheses,
                                   const KeptPartners& kept,
                                   const RefinedMatches& refined) {
  PixelCorrespondence pc;
  pc.reference_eye = core.eye;
  pc.upright_px = Eigen::Vector2d(core.X(c), core.Y(c));
  pc.views.push_back({core.eye, pc.upright_px, kReferenceSigmaPx});
  const Eigen::Vector3d ray =
      core.rays[static_cast<size_t>(core.core[c])].cast<double>();
  for (int s = 0; s < kept.count; ++s) {
    const SweepPartner& p =
        partners[static_cast<size_t>(kept.partners[s].partner)];
    const RefinedMatch& r = refined[s];
    const double w = hypotheses.W(r.index);
    const EyeIntrinsics& intrinsics = calibration.unit.eye(p.eye).intrinsics;
    const std::optional<Eigen::Vector2d> pixel =
        intrinsics.Project(p.pose * (ray / w));
    const std::optional<Eigen::Vector2d> next =
        intrinsics.Project(p.pose * (ray / (w + hypotheses.w_step)));
    if (!pixel || !next) continue;
    const double sigma =
        std::max(kMinPartnerSigmaPx, r.sigma_index * (*next - *pixel).norm());
    pc.views.push_back({p.eye, *pixel, sigma});
  }
  return pc;
}

}  // namespace

int TriangulateCore(const Calibration& calibration, const ReferenceCore& core,
                    const std::vector<SweepPartner>& partners,
                    const InverseRangeHypotheses& hypotheses,
                    const std::vector<KeptPartners>& kept,
                    const std::vector<RefinedMatches>& refined,
                    const DepthMapOptions& options, EyeDepths* out,
                    std::vector<PixelCorrespondence>* correspondences) {
  const size_t methods = options.methods.size();
  out->roi = core.roi;
  const size_t area = static_cast<size_t>(core.roi.area());
  out->inverse_range.assign(methods * area,
                            std::numeric_limits<float>::quiet_NaN());
  out->confidence.assign(area, 0.0f);
  out->n3.assign(area, 0);
  out->eyes_used.assign(area, 0);
  int matched = 0;
  std::vector<double> ranges;
  for (size_t c = 0; c < core.core.size(); ++c) {
    const size_t i = static_cast<size_t>(core.core[c]);
    out->n3[i] = core.unit_n3[c];
    double confidence = 0.0;
    if (kept[c].count == 0 ||
        !PixelRanges(kept[c], refined[c], hypotheses, options.methods, &ranges,
                     &confidence)) {
      continue;
    }
    for (size_t m = 0; m < methods; ++m) {
      out->inverse_range[m * area + i] = static_cast<float>(1.0 / ranges[m]);
    }
    out->confidence[i] = static_cast<float>(confidence);
    out->eyes_used[i] = static_cast<uint8_t>(1 + kept[c].count);
    ++matched;
    if (options.keep_correspondences_every > 0 &&
        matched % options.keep_correspondences_every == 0) {
      correspondences->push_back(Correspondence(
          calibration, core, c, partners, hypotheses, kept[c], refined[c]));
      correspondences->back().ranges_mm = ranges;
    }
  }
  return matched;
}

}  // namespace omma
