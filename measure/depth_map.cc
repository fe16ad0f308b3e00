#include "measure/depth_map.h"

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>

#include "image/raw_image.h"
#include "measure/measurement_unit.h"
#include "model/eye_camera.h"
#include "model/file_io.h"
#include "model/parallel.h"
#include "model/statistics.h"

namespace omma {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// The core grows this far (px) beyond the cell, so that every panorama
// pixel's bilinear look-up finds matched neighbours.
constexpr int kCoreGrowPx = 2;
// A partner's pixel must lie this far (px) inside its disc beyond the
// window's half-width.
constexpr double kPartnerMarginPx = 1.0;
// The wide refinement window needs the start surface within this many
// coarse steps over it.
constexpr float kSmoothSteps = 1.0f;
// Fine offsets of the refinement, in coarse steps.
constexpr float kFineOffsets[] = {-0.5f, -0.25f, 0.0f, 0.25f, 0.5f};
constexpr int kFineCount = 5;
// Bilinear fusion needs its four neighbours within this relative spread.
constexpr float kBilinearAgreement = 0.05f;
// A partner's own peak may lie this many coarse steps from the unit's.
constexpr int kConsistencySteps = 1;
// 1 - ZNCC is floored here in the n-view weights.
constexpr double kMinMismatch = 0.005;
constexpr int kMaxPartners = 3;
// Inverse ranges within one window may differ by this fraction.
constexpr float kMaxWindowJump = 0.2f;
// An outlier differs by more than this fraction from the median of the
// pixels kOutlierRingPx around it. It is removed before the window test,
// which would otherwise drop every window holding it: on paper-default's
// far scene (truth calibration) 0.2 here left 84.7 % completeness at
// 0.86 % wrong, 0.08 gives 91.9 % at 0.91 %.
constexpr float kMaxOutlierJump = 0.08f;
constexpr int kOutlierRingPx = 2;
// A pixel's own 3 x 3 neighbourhood needs at least this share of the
// window's mean 3 x 3 variance: a window whose texture lies on one side (a
// surface's border against a flat background) matches that surface, and
// without this test its depth would spread h px into the background.
// (0.05 on paper-default: the depths given where no surface is fall from
// 1.6 % of the pixels with a depth to 0.7 %, at 0.5 % of completeness.)
constexpr float kMinCentreTextureShare = 0.05f;
// Flat-field pixels at or below this level (8-bit DN) are outside the
// discs.
constexpr double kMinFlatDn = 8.0;
// Smoothing of the flat field (px, Gaussian sigma).
constexpr double kFlatSmoothingPx = 3.0;

// Fills the NaN entries of each of `lines` lines of `length` entries
// (entry i of line l at l * line_step + i * entry_step): first from the
// nearest valid entry before them, then, for those still NaN, after them.
void FillGapsAlongLines(int lines, int length, int line_step, int entry_step,
                        std::vector<float>* field) {
  for (int l = 0; l < lines; ++l) {
    for (int pass = 0; pass < 2; ++pass) {
      float last = kNaN;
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

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since)
      .count();
}

// Grows `v` to at least n elements, new ones zero.
template <typename T>
void Reserve(std::vector<T>* v, size_t n) {
  if (v->size() < n) v->resize(n, T(0));
}

// Box sums of half-width h of a planar width x height array; only entries
// at least h from every border are written (the rest of `out` is left).
void BoxSums(const std::vector<float>& in, int width, int height, int h,
             std::vector<float>* scratch, std::vector<float>* out) {
  const size_t size = static_cast<size_t>(width) * height;
  Reserve(scratch, size);
  Reserve(out, size);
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

// Box sums of half-width h of three planar width x height arrays at once.
// Only the columns [first + h, last - h] of each row's span are summed
// across (the windows of the pixels a sweep reads lie there); the vertical
// pass runs over every column (cheap, vectorised) and its entries outside
// those columns are meaningless but finite.
void BoxSums3(const float* a, const float* b, const float* c, int width,
              int height, int h, const std::vector<std::pair<int, int>>& spans,
              std::vector<float>* scratch, std::vector<float>* out) {
  const size_t size = static_cast<size_t>(width) * height;
  Reserve(scratch, 3 * size);
  Reserve(out, 3 * size);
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

// The vertex of the parabola through (-1, a), (0, b), (1, c), clamped to
// [-1, 1]; 0 when it opens upwards.
double ParabolaVertex(double a, double b, double c) {
  const double curvature = a - 2.0 * b + c;
  if (!(curvature < 0.0)) return 0.0;
  return std::clamp(0.5 * (a - c) / curvature, -1.0, 1.0);
}

// Buffers reused from eye to eye by each worker thread (large arrays
// freed and allocated again would page-fault on every eye).
struct Workspace {
  std::vector<float> px, py, j, jj, ij, sums, scratch;
  std::vector<float> distance2;            // partner pixel to its disc centre
  std::vector<std::vector<float>> curves;  // one per partner
};

struct Partner {
  int eye = 0;
  const EyeGeometry* geometry = nullptr;
  const cv::Mat* image = nullptr;  // upright, centred DN
  Pose pose;                       // j_from_n2
  Eigen::Vector3f translation;
  cv::Rect region;          // window pixels
  std::vector<int> pixels;  // core indices needing this partner
  std::vector<int> at;      // their region indices
  // Per region pixel: R r (structure of arrays) and the reference level.
  std::vector<float> ax, ay, az, reference;
  // Per region row: the columns [first, last] some needed window covers,
  // for the sweep's windows and for the refinement's wide ones.
  std::vector<std::pair<int, int>> spans, fine_spans;
  std::vector<float>* curve = nullptr;  // pixels x hypotheses
};

// Per panorama pixel results of one reference eye, over its ROI.
struct EyeResult {
  cv::Rect roi;
  std::vector<float> inverse_range;  // per method x roi pixel, NaN
  std::vector<float> confidence;
  std::vector<int16_t> n3;
  std::vector<uint8_t> eyes_used;
};

class EyeMatcher {
 public:
  EyeMatcher(const Calibration& calibration, const Panorama& panorama,
             const Triangulator& triangulator,
             const std::vector<cv::Mat>& images, double dn_scale,
             const DepthMapOptions& options, int id, Workspace* work)
      : calibration_(calibration),
        panorama_(panorama),
        triangulator_(triangulator),
        images_(images),
        options_(options),
        id_(id),
        eye_(panorama.eye(id)),
        h_(options.window_half),
        big_(std::max(options.window_half, options.fine_window_half)),
        min_variance_(std::pow(options.min_texture_dn * dn_scale, 2)),
        work_(*work) {}

  // Runs steps 1-5; false when the eye has nothing to match.
  bool Run(EyeResult* result, std::vector<PixelCorrespondence>* kept);

 private:
  size_t RoiIndex(int x, int y) const {
    return static_cast<size_t>(y - roi_.y) * roi_.width + (x - roi_.x);
  }
  void FindCore();
  void AddressUnits();
  void PreparePartners();
  void ReferenceSums();
  // ZNCC of every pixel of `partner` with the hypotheses w(q) (per region
  // pixel, or the constant `w` when `field` is null) into out[i] for
  // partner.pixels[i] over the (2h+1)^2 window, and into big[i] over the
  // (2 big_ + 1)^2 window when `big` is not null (then the fine spans are
  // sampled); NaN where the partner does not see it.
  void Sweep(const Partner& partner, const std::vector<float>* field, float w,
             std::vector<float>* out, std::vector<float>* big = nullptr);
  float W(double index) const {
    return static_cast<float>(w_min_ + index * w_step_);
  }

  const Calibration& calibration_;
  const Panorama& panorama_;
  const Triangulator& triangulator_;
  const std::vector<cv::Mat>& images_;
  const DepthMapOptions& options_;
  const int id_;
  const EyeGeometry& eye_;
  const int h_;
  const int big_;  // the refinement's wide window, half-width
  const double min_variance_;

  cv::Rect roi_;
  std::vector<Eigen::Vector3f> rays_;  // per roi pixel
  std::vector<float> reference_;       // per roi pixel, centred DN
  std::vector<int> core_;              // roi indices
  std::vector<std::array<int, kMaxPartners>> unit_partners_;  // per core, 0
  std::vector<int16_t> unit_n3_;
  std::vector<float> sum_i_, var_i_;          // per core pixel, (2h+1)^2
  std::vector<float> sum_i_big_, var_i_big_;  // (2 big_ + 1)^2
  // Per core pixel: the variance of its 3 x 3 neighbourhood, and the mean
  // of that over its window.
  std::vector<float> centre_variance_, window_local_variance_;
  std::vector<Partner> partners_;
  double w_min_ = 0.0, w_step_ = 0.0;
  int hypotheses_ = 0;
  Workspace& work_;
};

void EyeMatcher::FindCore() {
  const int size = eye_.window_size;
  cv::Mat cell = cv::Mat::zeros(size, size, CV_8UC1);
  const double inner = eye_.disc_radius - h_ - 1.0;
  const EyeRayGrid& rays = panorama_.rays(id_);
  const Eigen::Matrix3d& rotation = eye_.rig_from_eye;
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const Eigen::Vector2d p(x, y);
      if ((p - eye_.disc_centre).squaredNorm() > inner * inner) continue;
      const Eigen::Vector3d d = rotation * rays.Ray(x, y).cast<double>();
      if (panorama_.InCell(id_, d)) cell.at<uint8_t>(y, x) = 1;
    }
  }
  cv::Mat grown;
  cv::dilate(cell, grown,
             cv::getStructuringElement(
                 cv::MORPH_ELLIPSE,
                 cv::Size(2 * kCoreGrowPx + 1, 2 * kCoreGrowPx + 1)));
  cv::Rect box = cv::boundingRect(grown);
  if (box.area() == 0) return;
  // Keep the core inside the disc's inner part.
  const int margin = big_ + 1;
  roi_ = cv::Rect(box.x - margin, box.y - margin, box.width + 2 * margin,
                  box.height + 2 * margin) &
         cv::Rect(0, 0, size, size);
  rays_.resize(static_cast<size_t>(roi_.area()));
  reference_.resize(static_cast<size_t>(roi_.area()));
  const cv::Mat& image = images_[static_cast<size_t>(id_ - 1)];
  for (int y = roi_.y; y < roi_.br().y; ++y) {
    for (int x = roi_.x; x < roi_.br().x; ++x) {
      const size_t i = RoiIndex(x, y);
      rays_[i] = rays.Ray(x, y);
      reference_[i] = image.at<float>(y, x);
      const bool interior = x >= roi_.x + big_ && y >= roi_.y + big_ &&
                            x < roi_.br().x - big_ && y < roi_.br().y - big_;
      if (interior && grown.at<uint8_t>(y, x) &&
          (Eigen::Vector2d(x, y) - eye_.disc_centre).squaredNorm() <=
              inner * inner) {
        core_.push_back(static_cast<int>(i));
      }
    }
  }
}

void EyeMatcher::AddressUnits() {
  const CameraUnit& unit = calibration_.unit;
  const SubImage& sub = unit.eye(id_).sub_image;
  unit_partners_.assign(core_.size(), {0, 0, 0});
  unit_n3_.assign(core_.size(), 0);
  const auto address = [&](size_t c) {
    const int x = roi_.x + core_[c] % roi_.width;
    const int y = roi_.y + core_[c] / roi_.width;
    return AddressMeasurementUnitInEye(unit, id_,
                                       sub.UprightToRaw(Eigen::Vector2d(x, y)));
  };
  const auto store = [&](size_t c, const AddressedUnit& a) {
    unit_n3_[c] = static_cast<int16_t>(a.n3);
    const std::vector<int> partners = a.Partners();
    for (size_t k = 0; k < partners.size() && k < kMaxPartners; ++k) {
      unit_partners_[c][k] = partners[k];
    }
  };
  // Runs of consecutive core pixels in a row; each eye's units are the
  // nearest-centre (Voronoi) regions of its neighbours' sub-image centres,
  // convex, so a run whose ends share a unit lies in it: bisection.
  std::function<void(size_t, size_t, const AddressedUnit&,
                     const AddressedUnit&)>
      resolve = [&](size_t a, size_t b, const AddressedUnit& ua,
                    const AddressedUnit& ub) {
        if (ua.n3 == ub.n3) {
          for (size_t c = a; c <= b; ++c) store(c, ua);
          return;
        }
        if (b - a <= 1) {
          store(a, ua);
          store(b, ub);
          return;
        }
        const size_t mid = (a + b) / 2;
        const AddressedUnit um = address(mid);
        resolve(a, mid, ua, um);
        resolve(mid, b, um, ub);
      };
  size_t start = 0;
  while (start < core_.size()) {
    size_t end = start;
    while (end + 1 < core_.size() && core_[end + 1] == core_[end] + 1 &&
           core_[end + 1] / roi_.width == core_[start] / roi_.width) {
      ++end;
    }
    resolve(start, end, address(start), address(end));
    start = end + 1;
  }
}

void EyeMatcher::PreparePartners() {
  const int size = eye_.window_size;
  double fastest = 0.0;
  for (int j : panorama_.neighbours(id_)) {
    const EyeGeometry& g = panorama_.eye(j);
    if (!g.calibrated) continue;
    Partner p;
    p.eye = j;
    p.geometry = &g;
    p.image = &images_[static_cast<size_t>(j - 1)];
    try {
      p.pose = triangulator_.EyeFromReference(j, id_);
    } catch (const std::invalid_argument&) {
      continue;  // an uncalibrated pair: this partner cannot help
    }
    const Eigen::Matrix3f rotation = p.pose.RotationMatrix().cast<float>();
    p.translation = p.pose.translation().cast<float>();
    int x0 = size, y0 = size, x1 = -1, y1 = -1;
    for (size_t c = 0; c < core_.size(); ++c) {
      const auto& list = unit_partners_[c];
      if (std::find(list.begin(), list.end(), j) == list.end()) continue;
      p.pixels.push_back(static_cast<int>(c));
      const int x = roi_.x + core_[c] % roi_.width;
      const int y = roi_.y + core_[c] / roi_.width;
      x0 = std::min(x0, x);
      y0 = std::min(y0, y);
      x1 = std::max(x1, x);
      y1 = std::max(y1, y);
    }
    if (p.pixels.empty()) continue;
    p.region = cv::Rect(x0 - big_, y0 - big_, x1 - x0 + 1 + 2 * big_,
                        y1 - y0 + 1 + 2 * big_) &
               roi_;
    const size_t area = static_cast<size_t>(p.region.area());
    p.ax.resize(area);
    p.ay.resize(area);
    p.az.resize(area);
    p.reference.resize(area);
    for (int y = p.region.y; y < p.region.br().y; ++y) {
      for (int x = p.region.x; x < p.region.br().x; ++x) {
        const size_t q = static_cast<size_t>(y - p.region.y) * p.region.width +
                         (x - p.region.x);
        const size_t i = RoiIndex(x, y);
        const Eigen::Vector3f a = rotation * rays_[i];
        p.ax[q] = a.x();
        p.ay[q] = a.y();
        p.az[q] = a.z();
        p.reference[q] = reference_[i];
      }
    }
    // The needed pixels' region indices and the rows' spans.
    std::vector<int> row_lo(static_cast<size_t>(p.region.height),
                            p.region.width);
    std::vector<int> row_hi(static_cast<size_t>(p.region.height), -1);
    for (int c : p.pixels) {
      const int x =
          roi_.x + core_[static_cast<size_t>(c)] % roi_.width - p.region.x;
      const int y =
          roi_.y + core_[static_cast<size_t>(c)] / roi_.width - p.region.y;
      p.at.push_back(y * p.region.width + x);
      row_lo[static_cast<size_t>(y)] =
          std::min(row_lo[static_cast<size_t>(y)], x);
      row_hi[static_cast<size_t>(y)] =
          std::max(row_hi[static_cast<size_t>(y)], x);
    }
    const auto spans = [&](int half) {
      std::vector<std::pair<int, int>> out(static_cast<size_t>(p.region.height),
                                           {0, -1});
      for (int r = 0; r < p.region.height; ++r) {
        int lo = p.region.width, hi = -1;
        for (int y = std::max(0, r - half);
             y <= std::min(p.region.height - 1, r + half); ++y) {
          lo = std::min(lo, row_lo[static_cast<size_t>(y)]);
          hi = std::max(hi, row_hi[static_cast<size_t>(y)]);
        }
        if (hi >= lo) {
          out[static_cast<size_t>(r)] = {
              std::max(0, lo - half), std::min(p.region.width - 1, hi + half)};
        }
      }
      return out;
    };
    p.spans = spans(h_);
    p.fine_spans = spans(big_);
    // |dp/dw| <= f |t|: the image shift per unit inverse range.
    fastest = std::max(fastest, std::max(g.intrinsics[0], g.intrinsics[1]) *
                                    p.pose.translation().norm());
    partners_.push_back(std::move(p));
  }
  w_step_ = fastest > 0.0 ? options_.sweep_step_px / fastest : 1.0;
  // One step beyond each end of the range, so that a peak at an end is
  // bracketed by its neighbours for the parabola (on paper-default a
  // 10-30 m scene lies within one step of 1 / max_range).
  w_min_ = 1.0 / options_.max_range_mm - w_step_;
  const double w_max = 1.0 / options_.min_range_mm + w_step_;
  hypotheses_ = static_cast<int>(std::ceil((w_max - w_min_) / w_step_)) + 1;
}

void EyeMatcher::ReferenceSums() {
  std::vector<float> squares(reference_.size());
  for (size_t i = 0; i < reference_.size(); ++i) {
    squares[i] = reference_[i] * reference_[i];
  }
  std::vector<float> sums, sum_squares, scratch;
  for (int pass = 0; pass < 2; ++pass) {
    const int half = pass == 0 ? h_ : big_;
    BoxSums(reference_, roi_.width, roi_.height, half, &scratch, &sums);
    BoxSums(squares, roi_.width, roi_.height, half, &scratch, &sum_squares);
    const float n = static_cast<float>((2 * half + 1) * (2 * half + 1));
    std::vector<float>& sum = pass == 0 ? sum_i_ : sum_i_big_;
    std::vector<float>& var = pass == 0 ? var_i_ : var_i_big_;
    sum.resize(core_.size());
    var.resize(core_.size());
    for (size_t c = 0; c < core_.size(); ++c) {
      const size_t i = static_cast<size_t>(core_[c]);
      sum[c] = sums[i];
      var[c] = sum_squares[i] - sums[i] * sums[i] / n;
    }
  }
  // The local variance v(q) over each 3 x 3 neighbourhood, and its mean
  // over the window's inner (2h - 1)^2 pixels (the 3 x 3 sums reach the
  // window's edge).
  BoxSums(reference_, roi_.width, roi_.height, 1, &scratch, &sums);
  BoxSums(squares, roi_.width, roi_.height, 1, &scratch, &sum_squares);
  std::vector<float> local(reference_.size(), 0.0f);
  for (size_t i = 0; i < local.size(); ++i) {
    local[i] = std::max(0.0f, sum_squares[i] - sums[i] * sums[i] / 9.0f) / 9.0f;
  }
  BoxSums(local, roi_.width, roi_.height, h_ - 1, &scratch, &sums);
  const float inner = static_cast<float>((2 * h_ - 1) * (2 * h_ - 1));
  centre_variance_.resize(core_.size());
  window_local_variance_.resize(core_.size());
  for (size_t c = 0; c < core_.size(); ++c) {
    const size_t i = static_cast<size_t>(core_[c]);
    centre_variance_[c] = local[i];
    window_local_variance_[c] = sums[i] / inner;
  }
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

void EyeMatcher::Sweep(const Partner& partner, const std::vector<float>* field,
                       float w, std::vector<float>* out,
                       std::vector<float>* big) {
  const std::vector<std::pair<int, int>>& spans =
      big != nullptr ? partner.fine_spans : partner.spans;
  const cv::Rect& region = partner.region;
  const size_t count = static_cast<size_t>(region.area());
  Workspace& ws = work_;
  Reserve(&ws.j, count);
  Reserve(&ws.jj, count);
  Reserve(&ws.ij, count);
  Reserve(&ws.distance2, count);
  Reserve(&ws.px, static_cast<size_t>(region.width));
  Reserve(&ws.py, static_cast<size_t>(region.width));
  const EyeGeometry& g = *partner.geometry;
  const float* intrinsics = g.intrinsics_f.data();
  const float limit = static_cast<float>(g.window_size - 1) - 1e-3f;
  const float cx = static_cast<float>(g.disc_centre.x());
  const float cy = static_cast<float>(g.disc_centre.y());
  const float tx = partner.translation.x(), ty = partner.translation.y(),
              tz = partner.translation.z();
  const float* image = partner.image->ptr<float>(0);
  const size_t stride = partner.image->step1();
  float* px = ws.px.data();
  float* py = ws.py.data();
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
    float* j = &ws.j[base];
    float* jj = &ws.jj[base];
    float* ij = &ws.ij[base];
    float* distance2 = &ws.distance2[base];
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
  // The ZNCC over each window size asked for.
  for (int pass = 0; pass < (big != nullptr ? 2 : 1); ++pass) {
    const int half = pass == 0 ? h_ : big_;
    std::vector<float>* target = pass == 0 ? out : big;
    const std::vector<float>& sum_i = pass == 0 ? sum_i_ : sum_i_big_;
    const std::vector<float>& var_i = pass == 0 ? var_i_ : var_i_big_;
    BoxSums3(ws.j.data(), ws.jj.data(), ws.ij.data(), region.width,
             region.height, half, spans, &ws.scratch, &ws.sums);
    const float* s_j = ws.sums.data();
    const float* s_jj = s_j + count;
    const float* s_ij = s_jj + count;
    const float inner =
        static_cast<float>(g.disc_radius - half - kPartnerMarginPx);
    const float inner2 = inner * inner;
    const float nf = static_cast<float>((2 * half + 1) * (2 * half + 1));
    target->resize(partner.pixels.size());
    for (size_t i = 0; i < partner.pixels.size(); ++i) {
      const int c = partner.pixels[i];
      const size_t q = static_cast<size_t>(partner.at[i]);
      if (!(ws.distance2[q] <= inner2)) {
        (*target)[i] = kNaN;
        continue;
      }
      const float var_j = s_jj[q] - s_j[q] * s_j[q] / nf;
      const float cross = s_ij[q] - sum_i[c] * s_j[q] / nf;
      const float denominator = var_i[c] * var_j;
      (*target)[i] = denominator > 0.0f ? cross / std::sqrt(denominator) : 0.0f;
    }
  }
}

bool EyeMatcher::Run(EyeResult* result,
                     std::vector<PixelCorrespondence>* correspondences) {
  if (!eye_.calibrated) return false;
  FindCore();
  if (core_.empty()) return false;
  AddressUnits();
  ReferenceSums();
  PreparePartners();
  if (partners_.empty()) return false;

  // 2. The coarse sweep.
  std::vector<float> zncc;
  if (work_.curves.size() < partners_.size())
    work_.curves.resize(partners_.size());
  for (size_t pi = 0; pi < partners_.size(); ++pi) {
    Partner& p = partners_[pi];
    p.curve = &work_.curves[pi];
    Reserve(p.curve, p.pixels.size() * hypotheses_);
    for (int k = 0; k < hypotheses_; ++k) {
      Sweep(p, nullptr, W(k), &zncc);
      float* curve = p.curve->data();
      for (size_t i = 0; i < p.pixels.size(); ++i) {
        curve[i * hypotheses_ + k] = zncc[i];
      }
    }
  }

  // Where each core pixel's partners keep their curves: (partner, index).
  const size_t cores = core_.size();
  std::vector<std::array<std::pair<int, int>, kMaxPartners>> slots(
      cores,
      {std::make_pair(-1, -1), std::make_pair(-1, -1), std::make_pair(-1, -1)});
  for (size_t pi = 0; pi < partners_.size(); ++pi) {
    const Partner& p = partners_[pi];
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

  // 3. Selection and consistency; the coarse start b per kept partner.
  const float n = static_cast<float>((2 * h_ + 1) * (2 * h_ + 1));
  struct Kept {
    int partner = -1;
    int index = -1;
    double start = 0.0;  // b, hypothesis index
  };
  std::vector<std::array<Kept, kMaxPartners>> kept(cores);
  std::vector<int> kept_count(cores, 0);
  std::vector<double> combined(static_cast<size_t>(hypotheses_));
  for (size_t c = 0; c < cores; ++c) {
    if (var_i_[c] < min_variance_ * n ||
        centre_variance_[c] <
            kMinCentreTextureShare * window_local_variance_[c]) {
      continue;
    }
    // The partners' curves, and each one's own peak.
    std::array<const float*, kMaxPartners> curve{};
    std::array<int, kMaxPartners> own{};
    std::array<bool, kMaxPartners> use{};
    for (int s = 0; s < kMaxPartners; ++s) {
      if (slots[c][s].first < 0) continue;
      const Partner& p = partners_[static_cast<size_t>(slots[c][s].first)];
      curve[s] = p.curve->data() +
                 static_cast<size_t>(slots[c][s].second) * hypotheses_;
      own[s] = -1;
      float own_best = -2.0f;
      for (int k = 0; k < hypotheses_; ++k) {
        if (curve[s][k] > own_best) {  // false for NaN
          own_best = curve[s][k];
          own[s] = k;
        }
      }
      use[s] = own[s] >= 0;
    }
    int k_star = -1;
    for (int pass = 0; pass < kMaxPartners; ++pass) {
      // C(k): the mean over the partners in use that see k.
      k_star = -1;
      double best = -2.0;
      for (int k = 0; k < hypotheses_; ++k) {
        double sum = 0.0;
        int seen = 0;
        for (int s = 0; s < kMaxPartners; ++s) {
          if (!use[s] || std::isnan(curve[s][k])) continue;
          sum += curve[s][k];
          ++seen;
        }
        combined[k] = seen > 0 ? sum / seen : -2.0;
        if (combined[k] > best) {
          best = combined[k];
          k_star = k;
        }
      }
      if (k_star < 0) break;
      bool dropped = false;
      for (int s = 0; s < kMaxPartners; ++s) {
        if (!use[s]) continue;
        const float at_star = curve[s][k_star];
        if (!(at_star >= options_.min_zncc) ||
            std::abs(own[s] - k_star) > kConsistencySteps) {
          use[s] = false;
          dropped = true;
        }
      }
      if (!dropped) break;
    }
    if (k_star < 0) continue;
    int count = 0;
    for (int s = 0; s < kMaxPartners; ++s) count += use[s];
    if (count == 0 || combined[k_star] < options_.min_zncc ||
        (count == 1 && combined[k_star] < options_.min_zncc_single)) {
      continue;
    }
    for (int s = 0; s < kMaxPartners; ++s) {
      if (!use[s]) continue;
      // The partner's own peak next to k*, and the parabola through it.
      const float* f = curve[s];
      int k = k_star;
      for (int dk = -kConsistencySteps; dk <= kConsistencySteps; ++dk) {
        const int kk = k_star + dk;
        if (kk >= 0 && kk < hypotheses_ && f[kk] > f[k]) k = kk;
      }
      double vertex = 0.0;
      if (k > 0 && k + 1 < hypotheses_ && !std::isnan(f[k - 1]) &&
          !std::isnan(f[k + 1])) {
        vertex = ParabolaVertex(f[k - 1], f[k], f[k + 1]);
      }
      kept[c][kept_count[c]++] = {slots[c][s].first, slots[c][s].second,
                                  k + vertex};
    }
  }

  // 4. Refinement per partner around its smooth start surface.
  struct Refined {
    double index = 0.0;  // hypothesis index of w_j
    double weight = 0.0;
    double zncc = 0.0;
    double sigma_index = 0.0;
  };
  std::vector<std::array<Refined, kMaxPartners>> refined(cores);
  for (size_t pi = 0; pi < partners_.size(); ++pi) {
    Partner& p = partners_[pi];
    const cv::Rect& region = p.region;
    // b at the pixels where this partner is kept.
    std::vector<float> start(static_cast<size_t>(region.area()), 0.0f);
    std::vector<float> valid(static_cast<size_t>(region.area()), 0.0f);
    std::vector<int> kept_slot(p.pixels.size(), -1);
    const auto region_index = [&](int c) {
      const int roi_index = core_[static_cast<size_t>(c)];
      return static_cast<size_t>(roi_.y + roi_index / roi_.width - region.y) *
                 region.width +
             (roi_.x + roi_index % roi_.width - region.x);
    };
    for (size_t i = 0; i < p.pixels.size(); ++i) {
      const int c = p.pixels[i];
      for (int s = 0; s < kept_count[static_cast<size_t>(c)]; ++s) {
        if (kept[static_cast<size_t>(c)][s].partner == static_cast<int>(pi)) {
          kept_slot[i] = s;
          const size_t q = region_index(c);
          start[q] = static_cast<float>(kept[static_cast<size_t>(c)][s].start);
          valid[q] = 1.0f;
        }
      }
    }
    // The smooth start: the window mean of b over kept pixels; pixels
    // without one take the nearest mean (grown row by row).
    std::vector<float> sum_start, sum_valid;
    BoxSums(start, region.width, region.height, h_, &work_.scratch, &sum_start);
    BoxSums(valid, region.width, region.height, h_, &work_.scratch, &sum_valid);
    std::vector<float> field(static_cast<size_t>(region.area()), kNaN);
    for (int y = h_; y < region.height - h_; ++y) {
      for (int x = h_; x < region.width - h_; ++x) {
        const size_t q = static_cast<size_t>(y) * region.width + x;
        if (sum_valid[q] > 0.5f) field[q] = sum_start[q] / sum_valid[q];
      }
    }
    FillGapsAlongLines(region.height, region.width, region.width, 1, &field);
    FillGapsAlongLines(region.width, region.height, 1, region.width, &field);
    bool any = false;
    for (float& f : field) {
      if (std::isnan(f)) {
        f = 0.0f;
      } else {
        any = true;
      }
    }
    if (!any) continue;
    // Where the start surface is smooth over the wide window (its inverse
    // ranges within kSmoothSteps), the wide window refines; near a depth
    // edge the sweep's window does.
    cv::Mat field_image(region.height, region.width, CV_32FC1, field.data());
    cv::Mat field_max, field_min;
    const cv::Mat wide = cv::getStructuringElement(
        cv::MORPH_RECT, cv::Size(2 * big_ + 1, 2 * big_ + 1));
    cv::dilate(field_image, field_max, wide);
    cv::erode(field_image, field_min, wide);
    // The offset f* aligns the start surface over the window with the
    // true one, so the estimate is the window's mean start plus f*: the
    // start's own noise at the pixel does not leak in.
    std::vector<float> mean_small, mean_big;
    BoxSums(field, region.width, region.height, h_, &work_.scratch,
            &mean_small);
    BoxSums(field, region.width, region.height, big_, &work_.scratch,
            &mean_big);
    std::vector<float> hypothesis(field.size());
    std::vector<std::array<float, kFineCount>> fine(p.pixels.size());
    std::vector<std::array<float, kFineCount>> fine_big(p.pixels.size());
    std::vector<float> zncc_big;
    for (int o = 0; o < kFineCount; ++o) {
      for (size_t q = 0; q < field.size(); ++q) {
        hypothesis[q] = W(field[q] + kFineOffsets[o]);
      }
      Sweep(p, &hypothesis, 0.0f, &zncc, &zncc_big);
      for (size_t i = 0; i < p.pixels.size(); ++i) {
        fine[i][o] = zncc[i];
        fine_big[i][o] = zncc_big[i];
      }
    }
    const float n_big = static_cast<float>((2 * big_ + 1) * (2 * big_ + 1));
    for (size_t i = 0; i < p.pixels.size(); ++i) {
      if (kept_slot[i] < 0) continue;
      const int c = p.pixels[i];
      const Kept& k = kept[static_cast<size_t>(c)][kept_slot[i]];
      const size_t q = region_index(c);
      const bool smooth =
          field_max.at<float>(static_cast<int>(q) / region.width,
                              static_cast<int>(q) % region.width) -
              field_min.at<float>(static_cast<int>(q) / region.width,
                                  static_cast<int>(q) % region.width) <=
          kSmoothSteps;
      bool wide_seen = smooth;
      for (int o = 0; o < kFineCount && wide_seen; ++o) {
        wide_seen = !std::isnan(fine_big[i][o]);
      }
      const std::array<float, kFineCount>& curve =
          wide_seen ? fine_big[i] : fine[i];
      const float samples = wide_seen ? n_big : n;
      const double base = (wide_seen ? mean_big[q] : mean_small[q]) / samples;
      int best = -1;
      for (int o = 0; o < kFineCount; ++o) {
        if (!std::isnan(curve[o]) && (best < 0 || curve[o] > curve[best])) {
          best = o;
        }
      }
      Refined r;
      const double spacing = kFineOffsets[1] - kFineOffsets[0];
      if (best > 0 && best + 1 < kFineCount && !std::isnan(curve[best - 1]) &&
          !std::isnan(curve[best + 1])) {
        const double a = curve[best - 1], b = curve[best], d = curve[best + 1];
        r.index = base + kFineOffsets[best] + spacing * ParabolaVertex(a, b, d);
        r.zncc = b;
        const double curvature = -(a - 2.0 * b + d) / (spacing * spacing);
        const double mismatch = std::max(kMinMismatch, 1.0 - b);
        r.weight = samples * std::max(curvature, 1e-6) / mismatch;
        // ZNCC noise: var(index) ~ (1 - rho) / (n * curvature).
        r.sigma_index =
            std::sqrt(mismatch / (samples * std::max(curvature, 1e-6)));
      } else {
        // The peak is not bracketed: keep the coarse start.
        const Partner& partner = partners_[static_cast<size_t>(k.partner)];
        const int kc = static_cast<int>(std::lround(k.start));
        const float b =
            (*partner.curve)[static_cast<size_t>(k.index) * hypotheses_ +
                             std::clamp(kc, 0, hypotheses_ - 1)];
        r.index = k.start;
        r.zncc = std::isnan(b) ? 0.0 : b;
        r.weight = n / std::max(kMinMismatch, 1.0 - r.zncc);
        r.sigma_index = 0.5;
      }
      refined[static_cast<size_t>(c)][kept_slot[i]] = r;
    }
  }

  // Outliers and depth edges. An isolated wrong match differs from the
  // median of the eight pixels kOutlierRingPx around it by more than
  // kMaxOutlierJump: it has no depth. Then a window that straddles a depth
  // edge holds two surfaces and its match takes the more textured one's
  // depth (the edge "fattens"), so a pixel whose window holds inverse
  // ranges more than kMaxWindowJump apart has no depth either.
  {
    cv::Mat inverse(roi_.size(), CV_32FC1, cv::Scalar(kNaN));
    for (size_t c = 0; c < cores; ++c) {
      if (kept_count[c] == 0) continue;
      double w = 0.0;
      for (int s = 0; s < kept_count[c]; ++s) w += W(refined[c][s].index);
      const int i = core_[c];
      inverse.at<float>(i / roi_.width, i % roi_.width) =
          static_cast<float>(w / kept_count[c]);
    }
    cv::Mat high(roi_.size(), CV_32FC1, cv::Scalar(-FLT_MAX));
    cv::Mat low(roi_.size(), CV_32FC1, cv::Scalar(FLT_MAX));
    const int d = kOutlierRingPx;
    for (size_t c = 0; c < cores; ++c) {
      if (kept_count[c] == 0) continue;
      const int i = core_[c];
      const int y = i / roi_.width, x = i % roi_.width;
      const float w = inverse.at<float>(y, x);
      std::vector<double> ring;
      ring.reserve(8);
      for (const auto& [dx, dy] : {std::pair<int, int>{-d, -d},
                                   {0, -d},
                                   {d, -d},
                                   {-d, 0},
                                   {d, 0},
                                   {-d, d},
                                   {0, d},
                                   {d, d}}) {
        const int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= roi_.width || yy >= roi_.height) continue;
        const float v = inverse.at<float>(yy, xx);
        if (!std::isnan(v)) ring.push_back(v);
      }
      if (ring.size() >= 3) {
        // In float, as the inverse ranges are.
        const auto median = static_cast<float>(UpperMedian(std::move(ring)));
        if (std::abs(w - median) > kMaxOutlierJump * w) {
          kept_count[c] = 0;
          continue;
        }
      }
      high.at<float>(y, x) = w;
      low.at<float>(y, x) = w;
    }
    const cv::Mat window = cv::getStructuringElement(
        cv::MORPH_RECT, cv::Size(2 * h_ + 1, 2 * h_ + 1));
    cv::Mat window_max, window_min;
    cv::dilate(high, window_max, window);
    cv::erode(low, window_min, window);
    for (size_t c = 0; c < cores; ++c) {
      if (kept_count[c] == 0) continue;
      const int i = core_[c];
      const int y = i / roi_.width, x = i % roi_.width;
      if (window_max.at<float>(y, x) - window_min.at<float>(y, x) >
          kMaxWindowJump * high.at<float>(y, x)) {
        kept_count[c] = 0;
      }
    }
  }

  // 5. Triangulation, per core pixel, into the ROI maps.
  const size_t methods = options_.methods.size();
  result->roi = roi_;
  const size_t area = static_cast<size_t>(roi_.area());
  result->inverse_range.assign(methods * area, kNaN);
  result->confidence.assign(area, 0.0f);
  result->n3.assign(area, 0);
  result->eyes_used.assign(area, 0);
  int matched = 0;
  for (size_t c = 0; c < cores; ++c) {
    const size_t i = static_cast<size_t>(core_[c]);
    result->n3[i] = unit_n3_[c];
    if (kept_count[c] == 0) continue;
    double mean_range = 0.0, weighted_w = 0.0, weights = 0.0, zncc_sum = 0.0;
    bool finite = true;
    for (int s = 0; s < kept_count[c]; ++s) {
      const Refined& r = refined[c][s];
      const double w = W(r.index);
      if (!(w > 0.0)) finite = false;
      mean_range += 1.0 / w;
      weighted_w += r.weight * w;
      weights += r.weight;
      zncc_sum += r.zncc;
    }
    if (!finite) continue;
    mean_range /= kept_count[c];
    std::vector<double> ranges;
    for (size_t m = 0; m < methods; ++m) {
      const double range = options_.methods[m] == TriangulationMethod::kNView
                               ? weights / weighted_w
                               : mean_range;
      result->inverse_range[m * area + i] = static_cast<float>(1.0 / range);
      ranges.push_back(range);
    }
    result->confidence[i] = static_cast<float>(zncc_sum / kept_count[c]);
    result->eyes_used[i] = static_cast<uint8_t>(1 + kept_count[c]);
    ++matched;
    if (options_.keep_correspondences_every > 0 &&
        matched % options_.keep_correspondences_every == 0) {
      PixelCorrespondence pc;
      pc.reference_eye = id_;
      pc.upright_px = Eigen::Vector2d(roi_.x + core_[c] % roi_.width,
                                      roi_.y + core_[c] / roi_.width);
      pc.views.push_back({id_, pc.upright_px, 0.01});
      const Eigen::Vector3d ray = rays_[i].cast<double>();
      for (int s = 0; s < kept_count[c]; ++s) {
        const Partner& p = partners_[static_cast<size_t>(kept[c][s].partner)];
        const Refined& r = refined[c][s];
        const double w = W(r.index);
        const Eigen::Vector3d in_partner = p.pose * (ray / w);
        const std::optional<Eigen::Vector2d> pixel =
            calibration_.unit.eye(p.eye).intrinsics.Project(in_partner);
        const std::optional<Eigen::Vector2d> next =
            calibration_.unit.eye(p.eye).intrinsics.Project(
                p.pose * (ray / (w + w_step_)));
        if (!pixel || !next) continue;
        const double sigma =
            std::max(1e-4, r.sigma_index * (*next - *pixel).norm());
        pc.views.push_back({p.eye, *pixel, sigma});
      }
      pc.ranges_mm = ranges;
      correspondences->push_back(pc);
    }
  }
  return matched > 0;
}

// Samples one eye's ROI maps at every panorama pixel it owns.
void Fuse(const Panorama& panorama, int id, const EyeResult& r, size_t methods,
          DepthMap* out) {
  const cv::Rect& roi = r.roi;
  const size_t area = static_cast<size_t>(roi.area());
  const int size = panorama.geometry().size;
  const auto at = [&](int x, int y) -> std::optional<size_t> {
    if (x < roi.x || y < roi.y || x >= roi.br().x || y >= roi.br().y) {
      return std::nullopt;
    }
    return static_cast<size_t>(y - roi.y) * roi.width + (x - roi.x);
  };
  for (int index : panorama.PixelsOf(id)) {
    const int u = index % size, v = index / size;
    const cv::Vec2f x2 = panorama.upright().at<cv::Vec2f>(v, u);
    const int x0 = static_cast<int>(std::floor(x2[0]));
    const int y0 = static_cast<int>(std::floor(x2[1]));
    const float fx = x2[0] - x0, fy = x2[1] - y0;
    const int nearest_x = static_cast<int>(std::lround(x2[0]));
    const int nearest_y = static_cast<int>(std::lround(x2[1]));
    const std::optional<size_t> nearest = at(nearest_x, nearest_y);
    if (nearest) {
      out->unit_n3.at<int16_t>(v, u) = r.n3[*nearest];
    }
    const std::optional<size_t> corners[4] = {
        at(x0, y0), at(x0 + 1, y0), at(x0, y0 + 1), at(x0 + 1, y0 + 1)};
    for (size_t m = 0; m < methods; ++m) {
      const float* inverse = &r.inverse_range[m * area];
      float value = kNaN;
      bool bilinear = true;
      float lo = std::numeric_limits<float>::infinity(), hi = 0.0f;
      float corner_values[4];
      for (int k = 0; k < 4; ++k) {
        if (!corners[k] || std::isnan(inverse[*corners[k]])) {
          bilinear = false;
          break;
        }
        corner_values[k] = inverse[*corners[k]];
        lo = std::min(lo, corner_values[k]);
        hi = std::max(hi, corner_values[k]);
      }
      if (bilinear && hi - lo <= kBilinearAgreement * lo) {
        const float top =
            corner_values[0] + fx * (corner_values[1] - corner_values[0]);
        const float bottom =
            corner_values[2] + fx * (corner_values[3] - corner_values[2]);
        value = top + fy * (bottom - top);
      } else if (nearest && !std::isnan(inverse[*nearest])) {
        value = inverse[*nearest];
      }
      if (!std::isnan(value)) out->range_mm[m].at<float>(v, u) = 1.0f / value;
    }
    if (nearest && r.eyes_used[*nearest] > 0 &&
        !std::isnan(out->range_mm[0].at<float>(v, u))) {
      out->confidence.at<float>(v, u) = r.confidence[*nearest];
      out->eyes_used.at<uint8_t>(v, u) = r.eyes_used[*nearest];
    }
  }
}

// The flat field (as CV_32F) smoothed inside the discs: the vignetting is
// smooth, the flat's photon noise is not (0.7 % per pixel at 20000 e-), so
// a Gaussian of kFlatSmoothingPx normalised by the smoothed disc mask
// (the field stop's edge stays sharp) divides out the one without adding
// the other.
cv::Mat SmoothFlatField(const cv::Mat& flat, double threshold) {
  if (flat.empty()) return cv::Mat();
  cv::Mat level, mask, smooth_level, smooth_mask;
  flat.convertTo(level, CV_32F);
  cv::Mat lit = level > threshold;
  lit.convertTo(mask, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(level.mul(mask), smooth_level, cv::Size(), kFlatSmoothingPx);
  cv::GaussianBlur(mask, smooth_mask, cv::Size(), kFlatSmoothingPx);
  cv::Mat out = cv::Mat::zeros(level.size(), CV_32F);
  cv::Mat ratio = smooth_level / cv::max(smooth_mask, 1e-6);
  ratio.copyTo(out, lit);
  return out;
}

}  // namespace

void DepthMapOptions::Check() const {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("depth map options: " + what);
  };
  if (!(min_range_mm > 0.0) || !(max_range_mm > min_range_mm)) {
    fail("expected 0 < min_range_mm < max_range_mm");
  }
  if (!(sweep_step_px > 0.0) || sweep_step_px > 4.0) {
    fail("sweep_step_px: expected (0, 4]");
  }
  if (window_half < 1 || window_half > 10) fail("window_half: expected 1..10");
  if (fine_window_half < window_half || fine_window_half > 15) {
    fail("fine_window_half: expected window_half..15");
  }
  if (!(min_zncc > -1.0 && min_zncc < 1.0)) fail("min_zncc: expected (-1, 1)");
  if (!(min_zncc_single >= min_zncc && min_zncc_single < 1.0)) {
    fail("min_zncc_single: expected [min_zncc, 1)");
  }
  if (!(min_texture_dn >= 0.0)) fail("min_texture_dn: expected >= 0");
  if (methods.empty()) fail("methods: expected at least one");
  for (TriangulationMethod m : methods) {
    if (m == TriangulationMethod::kBinocular) {
      fail(
          "methods: binocular is not a depth-map method (avg-binocular, "
          "nview)");
    }
  }
}

void CheckSubImagesMatch(const cv::Mat& raw, const CameraUnit& unit,
                         const std::string& image_name) {
  constexpr int kSamples = 48;
  constexpr double kInsidePx = 3.0, kOutsidePx = 4.0;
  const double dn_scale = raw.depth() == CV_16U ? 257.0 : 1.0;
  const auto level = [&](const Eigen::Vector2d& p) {
    const int x = static_cast<int>(std::lround(p.x()));
    const int y = static_cast<int>(std::lround(p.y()));
    return raw.depth() == CV_16U ? static_cast<double>(raw.at<uint16_t>(y, x))
                                 : static_cast<double>(raw.at<uint8_t>(y, x));
  };
  int eyes = 0, showing = 0;
  for (const Eye& eye : unit.eyes()) {
    const Eigen::Vector2d& c = eye.sub_image.centre_px;
    const double r = eye.sub_image.radius_px;
    double inside = 0.0, outside = 0.0, outside2 = 0.0;
    int samples = 0;
    for (int k = 0; k < kSamples; ++k) {
      const double a = 2.0 * M_PI * k / kSamples;
      const Eigen::Vector2d dir(std::cos(a), std::sin(a));
      const Eigen::Vector2d pin = c + (r - kInsidePx) * dir;
      const Eigen::Vector2d pout = c + (r + kOutsidePx) * dir;
      if (pout.x() < 0 || pout.y() < 0 || pout.x() > raw.cols - 1 ||
          pout.y() > raw.rows - 1 || pin.x() < 0 || pin.y() < 0 ||
          pin.x() > raw.cols - 1 || pin.y() > raw.rows - 1) {
        continue;
      }
      inside += level(pin);
      const double o = level(pout);
      outside += o;
      outside2 += o * o;
      ++samples;
    }
    if (samples < kSamples / 2) continue;
    ++eyes;
    inside /= samples;
    outside /= samples;
    const double spread =
        std::sqrt(std::max(0.0, outside2 / samples - outside * outside));
    if (inside - outside > std::max(2.0 * dn_scale, 3.0 * spread)) ++showing;
  }
  if (eyes == 0 || 2 * showing < eyes) {
    throw FormatError(
        image_name + ": only " + std::to_string(showing) + " of " +
        std::to_string(eyes) +
        " sub-image discs show their edge where the calibration puts them "
        "(expected a raw image of the calibrated unit; is the calibration "
        "of another unit?)");
  }
}

std::vector<cv::Mat> FlatCorrectedSubImages(
    const CameraUnit& unit, const cv::Mat& raw, const std::string& image_name,
    const cv::Mat& flat, const std::string& flat_name, int threads) {
  CheckRawImage(raw, unit.sensor().width_px, unit.sensor().height_px,
                image_name, "the calibration's sensor");
  if (!flat.empty()) {
    CheckRawImage(flat, unit.sensor().width_px, unit.sensor().height_px,
                  flat_name, "the calibration's sensor");
  }
  CheckSubImagesMatch(raw, unit, image_name);
  const double dn_scale = raw.depth() == CV_16U ? 257.0 : 1.0;
  std::vector<cv::Mat> levels(static_cast<size_t>(unit.EyeCount()));
  ParallelFor(levels.size(), threads, [&](size_t i) {
    const SubImage& sub = unit.eyes()[i].sub_image;
    const cv::Mat window = UprightWindow(raw, sub);
    levels[i] = flat.empty() ? window
                             : FlatDarkCorrection(
                                   SmoothFlatField(UprightWindow(flat, sub),
                                                   kMinFlatDn * dn_scale),
                                   cv::Mat(), flat_name, "")
                                   .ApplyFloat(window, image_name);
  });
  return levels;
}

DepthMap ComputeDepthMap(const Calibration& calibration, const cv::Mat& raw,
                         const std::string& image_name, const cv::Mat& flat,
                         const std::string& flat_name,
                         const DepthMapOptions& options,
                         const DepthProgress& progress) {
  options.Check();
  const CameraUnit& unit = calibration.unit;
  const auto say = [&](const std::string& message) {
    if (progress) progress(message);
  };

  DepthMap out;
  out.methods = options.methods;
  auto start = std::chrono::steady_clock::now();
  const std::vector<cv::Mat> levels = FlatCorrectedSubImages(
      unit, raw, image_name, flat, flat_name, options.threads);
  out.panorama = Panorama(calibration, options.threads);
  const int count = unit.EyeCount();
  const double dn_scale = raw.depth() == CV_16U ? 257.0 : 1.0;
  // Centred on each eye's mean level: the ZNCC sums keep their precision.
  std::vector<cv::Mat> images(static_cast<size_t>(count));
  for (size_t i = 0; i < images.size(); ++i) {
    images[i] = levels[i] - cv::mean(levels[i])[0];
  }
  out.stats.seconds_cells = Seconds(start);
  const int size = out.panorama.geometry().size;
  say("panorama " + std::to_string(size) + " x " + std::to_string(size) +
      " px; matching " + std::to_string(count) + " eyes");

  start = std::chrono::steady_clock::now();
  for (size_t m = 0; m < options.methods.size(); ++m) {
    out.range_mm.push_back(cv::Mat(size, size, CV_32FC1, cv::Scalar(kNaN)));
  }
  out.confidence = cv::Mat::zeros(size, size, CV_32FC1);
  out.unit_n3 = cv::Mat::zeros(size, size, CV_16SC1);
  out.eyes_used = cv::Mat::zeros(size, size, CV_8UC1);
  const Triangulator triangulator(calibration);
  std::atomic<int> done{0}, matched_eyes{0};
  std::mutex mutex;
  std::vector<std::vector<PixelCorrespondence>> kept(
      static_cast<size_t>(count));
  const int report_every = std::max(1, count / 8);
  ParallelFor(static_cast<size_t>(count), options.threads, [&](size_t i) {
    const int id = static_cast<int>(i) + 1;
    EyeResult result;
    thread_local Workspace work;
    EyeMatcher matcher(calibration, out.panorama, triangulator, images,
                       dn_scale, options, id, &work);
    if (matcher.Run(&result, &kept[i])) {
      Fuse(out.panorama, id, result, options.methods.size(), &out);
      ++matched_eyes;
    }
    const int finished = ++done;
    if (finished % report_every == 0 || finished == count) {
      std::lock_guard<std::mutex> lock(mutex);
      say("matched " + std::to_string(finished) + "/" + std::to_string(count) +
          " eyes");
    }
  });
  for (auto& list : kept) {
    out.correspondences.insert(out.correspondences.end(), list.begin(),
                               list.end());
  }
  out.stats.seconds_matching = Seconds(start);
  out.stats.eyes_matched = matched_eyes;
  for (int id = 1; id <= count; ++id) {
    out.stats.panorama_pixels +=
        static_cast<int>(out.panorama.PixelsOf(id).size());
  }
  out.stats.matched_pixels = cv::countNonZero(out.eyes_used);

  start = std::chrono::steady_clock::now();
  // The blend reads the levels, not the centred ones.
  const size_t primary = 0;
  out.reconstructed = ReconstructImage(out.panorama, levels,
                                       out.range_mm[primary], options.threads);
  out.stats.seconds_image = Seconds(start);
  return out;
}

}  // namespace omma
