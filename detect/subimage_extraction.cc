#include "detect/subimage_extraction.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>

#include "detect/circle_fit.h"
#include "image/raw_image.h"
#include "model/file_io.h"
#include "model/parallel.h"
#include "model/statistics.h"

namespace omma {
namespace {

constexpr double kMinNoiseDn = 0.5;  // noise floor of a noise-free image
constexpr int kGridPx = 4;           // levels and blobs: every 4th pixel
constexpr size_t kMinDarkSamples = 1000;
// Without enough pixels away from every disc, the darkest share of all.
constexpr double kDarkestShare = 0.2;

// Edge rays (see the header). Profile sample spacing: pass 1 (with a
// quarter of the rays) and pass 2.
constexpr double kCoarseStepPx = 1.0;
constexpr double kFineStepPx = 0.5;
constexpr int kCoarseRayDivisor = 4;
constexpr double kInsideNearPx = 2.5;  // I_in: from 2.5 ...
constexpr double kInsideFarPx = 5.0;   // ... to 5 px inside the edge
constexpr int kHalfLevelIterations = 3;
// Rim uniformity: no sample from 5 to 0.5 px inside the edge above, and
// none from 5 to 2.5 px below, the inside level by more than 25 % of the
// edge contrast (or 6 noise sigmas).
constexpr double kRimPx = 0.5;
constexpr double kUniformity = 0.25;
constexpr double kNoiseSpreadSigmas = 6.0;
constexpr double kNeighbourGuardPx = 2.0;
constexpr double kCoarseBandExtraPx = 2.0;  // pass 1: w = max_offset + 2
constexpr double kFineBandPx = 6.0;         // pass 2: w = 6
constexpr double kCoarseInlierPx = 3.0;
// Circle candidates with edges beyond them cost 4 times more (circle_fit.h).
constexpr double kOutsideCost = 4.0;
// Pass 2 starts from the pass-1 centre when it is this far from the
// mounting's prediction (an eye off on its own).
constexpr double kFineGuessPx = 4.0;
constexpr double kMaxGapForFreeRadiusRad = 120.0 * M_PI / 180.0;
constexpr double kMinArcRad = 60.0 * M_PI / 180.0;
constexpr int kMinEdgeRays = 8;
constexpr int kMinRays = 16;

// Blobs: lit grid samples beyond every disc by 2 px (a blurred rim) plus
// a grid step (the grid discs' rasterisation).
constexpr double kBlobGuardPx = 2.0 + kGridPx;

std::string Number(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

std::string EyeList(const std::vector<int>& eyes) {
  std::string out;
  for (size_t i = 0; i < eyes.size(); ++i) {
    out += (i > 0 ? ", " : "") + std::to_string(eyes[i]);
  }
  return out;
}

std::string EyePrefix(int eye) { return "eye " + std::to_string(eye) + ": "; }

// What FindSubImages needs of a layout or unit: per eye (index id - 1) its
// sub-image window and nominal disc, and its neighbours.
struct NominalDiscs {
  std::vector<SubImage> windows;
  std::vector<std::vector<int>> neighbours;
  int width_px = 0;
  int height_px = 0;
  Eigen::Vector2d SensorCentre() const {
    return {0.5 * (width_px - 1), 0.5 * (height_px - 1)};
  }
};

// ------------------------------------------- grid samples and levels

// Every 4th pixel of every 4th row: grid pixel (i, j) is raw pixel
// (row 4 i, column 4 j). Enough for the levels and for blobs of 400 px.
template <typename T>
cv::Mat GridSample(const cv::Mat& raw) {
  cv::Mat grid((raw.rows + kGridPx - 1) / kGridPx,
               (raw.cols + kGridPx - 1) / kGridPx, raw.type());
  for (int i = 0; i < grid.rows; ++i) {
    const T* in = raw.ptr<T>(i * kGridPx);
    T* out = grid.ptr<T>(i);
    for (int j = 0; j < grid.cols; ++j) out[j] = in[j * kGridPx];
  }
  return grid;
}

// Fills the disc (raw pixels) into a mask over the grid.
void FillGridDisc(const Eigen::Vector2d& centre_px, double radius_px,
                  uchar value, cv::Mat* grid_mask) {
  constexpr int kShift = 4;  // cv::circle's fractional bits
  constexpr double kOne = 1 << kShift;
  const cv::Point centre(
      static_cast<int>(std::lround(centre_px.x() / kGridPx * kOne)),
      static_cast<int>(std::lround(centre_px.y() / kGridPx * kOne)));
  const int radius = static_cast<int>(std::ceil(radius_px / kGridPx * kOne));
  cv::circle(*grid_mask, centre, radius, cv::Scalar(value), cv::FILLED,
             cv::LINE_8, kShift);
}

struct Levels {
  double dark = 0.0;   // D
  double noise = 0.0;  // s
};

// Upper median and 1.4826 MAD, exact for integer DN.
Levels LevelsOf(const std::vector<int64_t>& counts) {
  const HistogramMedianMad statistics = HistogramUpperMedianAndMad(counts);
  Levels levels;
  levels.dark = statistics.median;
  levels.noise = std::max(kMinNoiseDn, kMadToSigma * statistics.mad);
  return levels;
}

template <typename T>
Levels EstimateLevels(const cv::Mat& grid, const NominalDiscs& nominal,
                      double exclusion_px) {
  cv::Mat excluded(grid.size(), CV_8UC1, cv::Scalar(0));
  for (const SubImage& sub : nominal.windows) {
    FillGridDisc(sub.centre_px, sub.radius_px + exclusion_px, 255, &excluded);
  }
  const size_t bins = size_t{1} << (8 * sizeof(T));
  std::vector<int64_t> dark(bins, 0);
  std::vector<int64_t> all(bins, 0);
  size_t dark_count = 0;
  for (int i = 0; i < grid.rows; ++i) {
    const uchar* out = excluded.ptr<uchar>(i);
    const T* row = grid.ptr<T>(i);
    for (int j = 0; j < grid.cols; ++j) {
      ++all[row[j]];
      if (out[j] == 0) {
        ++dark[row[j]];
        ++dark_count;
      }
    }
  }
  if (dark_count >= kMinDarkSamples) return LevelsOf(dark);
  const int cut = HistogramValueAtRank(
      all, static_cast<int64_t>(kDarkestShare * grid.total()));
  std::fill(all.begin() + cut + 1, all.end(), 0);
  return LevelsOf(all);
}

// ------------------------------------------------------------- edge rays

template <typename T>
double Bilinear(const cv::Mat& image, double x, double y) {
  const int x0 = static_cast<int>(x);
  const int y0 = static_cast<int>(y);
  const double fx = x - x0;
  const double fy = y - y0;
  const T* top = image.ptr<T>(y0);
  const T* bottom = image.ptr<T>(y0 + 1);
  return (1.0 - fy) * ((1.0 - fx) * top[x0] + fx * top[x0 + 1]) +
         fy * ((1.0 - fx) * bottom[x0] + fx * bottom[x0 + 1]);
}

// The interval of t for which c + t u lies where Bilinear may sample,
// [0, cols - 1) x [0, rows - 1).
std::pair<double, double> InsideInterval(const cv::Mat& image,
                                         const Eigen::Vector2d& c,
                                         const Eigen::Vector2d& u) {
  double low = -1e300;
  double high = 1e300;
  const double limits[2] = {image.cols - 1.0 - 1e-6, image.rows - 1.0 - 1e-6};
  for (int axis = 0; axis < 2; ++axis) {
    if (std::abs(u[axis]) < 1e-12) {
      if (c[axis] < 0.0 || c[axis] > limits[axis]) return {1.0, 0.0};
      continue;
    }
    const double a = (0.0 - c[axis]) / u[axis];
    const double b = (limits[axis] - c[axis]) / u[axis];
    low = std::max(low, std::min(a, b));
    high = std::min(high, std::max(a, b));
  }
  return {low, high};
}

struct RayBand {
  double low = 0.0;   // r - w
  double high = 0.0;  // r + w, or short of a neighbour's disc
};

struct EdgeThresholds {
  double dark = 0.0;
  double noise = 0.0;     // s
  double lit = 0.0;       // D + lit_sigmas s
  double contrast = 0.0;  // edge_contrast_sigmas s
};

double MedianOfRange(const std::vector<double>& p, int first, int last) {
  return UpperMedian(
      std::vector<double>(p.begin() + first, p.begin() + last + 1));
}

// The edge radius along one ray (header: "Edge rays"), or none; profile
// samples `step` px apart.
template <typename T>
std::optional<double> EdgeAlongRay(const cv::Mat& raw, const Eigen::Vector2d& c,
                                   const Eigen::Vector2d& u, RayBand band,
                                   double step,
                                   const EdgeThresholds& thresholds,
                                   std::vector<double>* profile) {
  const double start = band.low - kInsideFarPx;
  const auto [enter, exit] = InsideInterval(raw, c, u);
  band.high = std::min(band.high, exit);
  if (start < enter || band.high <= band.low) return std::nullopt;
  const int count = static_cast<int>((band.high - start) / step) + 1;
  profile->resize(count);
  for (int k = 0; k < count; ++k) {
    const Eigen::Vector2d q = c + (start + k * step) * u;
    (*profile)[k] = Bilinear<T>(raw, q.x(), q.y());
  }
  const std::vector<double>& p = *profile;
  const auto radius_at = [&](int k) { return start + k * step; };
  const auto index_at = [&](double t) {
    return static_cast<int>(std::floor((t - start) / step));
  };
  if (p[count - 1] >= thresholds.lit) return std::nullopt;
  const int band_first = std::max(0, index_at(band.low));
  int lit = count - 1;
  while (lit >= band_first && p[lit] < thresholds.lit) --lit;
  if (lit < band_first) return std::nullopt;

  double edge = radius_at(lit);
  double inside = 0.0;
  for (int iteration = 0; iteration < kHalfLevelIterations; ++iteration) {
    const int first = std::max(0, index_at(edge - kInsideFarPx) + 1);
    const int last = std::min(lit, index_at(edge - kInsideNearPx));
    if (last < first) return std::nullopt;
    inside = MedianOfRange(p, first, last);
    if (inside - thresholds.dark < thresholds.contrast) return std::nullopt;
    const double half = 0.5 * (inside + thresholds.dark);
    int k = lit;
    while (k >= 0 && p[k] < half) --k;
    if (k < 0) return std::nullopt;
    // p[k] >= half > p[k + 1]: everything beyond `lit` is below the lit
    // threshold, which is below half.
    edge = radius_at(k) + step * (p[k] - half) / (p[k] - p[k + 1]);
  }
  if (edge < band.low) return std::nullopt;
  // The rim must be uniform: a board edge within 7 px of the rim makes the
  // inside level that of another square and biases the half level.
  const double tolerance = std::max(kUniformity * (inside - thresholds.dark),
                                    kNoiseSpreadSigmas * thresholds.noise);
  const int first = std::max(0, index_at(edge - kInsideFarPx) + 1);
  const int near = index_at(edge - kInsideNearPx);
  const int rim = index_at(edge - kRimPx);
  double low = p[first];
  double high = p[first];
  for (int k = first; k <= rim; ++k) {
    if (k <= near) low = std::min(low, p[k]);
    high = std::max(high, p[k]);
  }
  if (high - inside > tolerance || inside - low > tolerance) {
    return std::nullopt;
  }
  return edge;
}

struct DiscGuess {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
};

// The radius at which a ray from c along u enters the disc `other`, or
// none: the smaller root of |c + t u - o|^2 = r^2.
std::optional<double> EntryRadius(const Eigen::Vector2d& c,
                                  const Eigen::Vector2d& u,
                                  const DiscGuess& other) {
  const Eigen::Vector2d d = other.centre - c;
  const double along = u.dot(d);
  const double q =
      along * along - d.squaredNorm() + other.radius * other.radius;
  if (along <= 0.0 || q <= 0.0) return std::nullopt;
  return along - std::sqrt(q);
}

struct RayEdges {
  int rays = 0;
  std::vector<Eigen::Vector2d> points;  // in angular order
};

struct RaySampling {
  int rays = 0;
  double step_px = 0.0;
  double band_px = 0.0;  // w
};

template <typename T>
RayEdges CastRays(const cv::Mat& raw, const DiscGuess& guess,
                  const std::vector<DiscGuess>& neighbours,
                  const RaySampling& sampling,
                  const EdgeThresholds& thresholds) {
  const int rays = sampling.rays;
  const double band_px = sampling.band_px;
  RayEdges edges;
  edges.rays = rays;
  // The rays sample a contiguous copy of the disc's square (cache-friendly:
  // rays cross rows, and the raw image is far larger than the cache).
  const double reach = guess.radius + band_px + 2.0;
  const cv::Point first(static_cast<int>(std::floor(guess.centre.x() - reach)),
                        static_cast<int>(std::floor(guess.centre.y() - reach)));
  const int side = static_cast<int>(std::ceil(2.0 * reach)) + 2;
  const cv::Rect rect = cv::Rect(first.x, first.y, side, side) &
                        cv::Rect(0, 0, raw.cols, raw.rows);
  if (rect.empty()) return edges;
  const cv::Mat local = raw(rect).clone();
  const Eigen::Vector2d origin(rect.x, rect.y);
  const Eigen::Vector2d centre = guess.centre - origin;
  std::vector<double> profile;
  for (int k = 0; k < rays; ++k) {
    const double angle = 2.0 * M_PI * k / rays;
    const Eigen::Vector2d u(std::cos(angle), std::sin(angle));
    RayBand band{guess.radius - band_px, guess.radius + band_px};
    for (const DiscGuess& other : neighbours) {
      const std::optional<double> entry = EntryRadius(guess.centre, u, other);
      if (entry) band.high = std::min(band.high, *entry - kNeighbourGuardPx);
    }
    const std::optional<double> edge = EdgeAlongRay<T>(
        local, centre, u, band, sampling.step_px, thresholds, &profile);
    if (edge) edges.points.push_back(guess.centre + *edge * u);
  }
  return edges;
}

// ------------------------------------------------------------ the passes

struct EyeSearch {
  DiscGuess guess;
  RayEdges edges;
  CircleFit fit;
  bool radius_fitted = false;
  bool found = false;
};

int MinInliers(const SubImageSearchOptions& options, int rays) {
  return std::max(
      kMinEdgeRays,
      static_cast<int>(std::ceil(options.min_edge_fraction * rays)));
}

// A fit is a found disc when it has enough inliers over a wide enough arc
// and stays within the band searched.
bool Accept(const CircleFit& fit, const DiscGuess& guess, double band_px,
            int min_inliers) {
  return fit.ok && fit.inliers >= min_inliers &&
         2.0 * M_PI - fit.largest_gap_rad >= kMinArcRad &&
         (fit.circle.centre - guess.centre).norm() <= band_px &&
         std::abs(fit.circle.radius - guess.radius) <= band_px;
}

std::vector<DiscGuess> NeighbourGuesses(const std::vector<DiscGuess>& guesses,
                                        const std::vector<int>& neighbours) {
  std::vector<DiscGuess> out;
  for (int id : neighbours) out.push_back(guesses[id - 1]);
  return out;
}

template <typename T>
std::vector<EyeSearch> CoarsePass(const cv::Mat& raw,
                                  const NominalDiscs& nominal,
                                  const EdgeThresholds& thresholds,
                                  const SubImageSearchOptions& options,
                                  int threads) {
  const size_t n = nominal.windows.size();
  std::vector<DiscGuess> guesses(n);
  for (size_t i = 0; i < n; ++i) {
    guesses[i] = {nominal.windows[i].centre_px, nominal.windows[i].radius_px};
  }
  const RaySampling sampling{
      std::max(kMinRays, options.rays / kCoarseRayDivisor), kCoarseStepPx,
      options.max_offset_px + kCoarseBandExtraPx};
  const int min_inliers = MinInliers(options, sampling.rays);
  std::vector<EyeSearch> searches(n);
  ParallelFor(n, threads, [&](size_t i) {
    EyeSearch& s = searches[i];
    s.guess = guesses[i];
    s.edges = CastRays<T>(raw, s.guess,
                          NeighbourGuesses(guesses, nominal.neighbours[i]),
                          sampling, thresholds);
    s.fit = FitCircleOfRadius(s.edges.points, s.guess.radius, s.guess.centre,
                              {kCoarseInlierPx, min_inliers, kOutsideCost});
    s.found = Accept(s.fit, s.guess, sampling.band_px, min_inliers);
  });
  return searches;
}

double MedianFreeRadius(const std::vector<EyeSearch>& searches,
                        double fallback) {
  std::vector<double> radii;
  for (const EyeSearch& s : searches) {
    if (s.found) radii.push_back(s.fit.circle.radius);
  }
  return radii.empty() ? fallback : UpperMedian(std::move(radii));
}

template <typename T>
std::vector<EyeSearch> FinePass(const cv::Mat& raw, const NominalDiscs& nominal,
                                const std::vector<EyeSearch>& coarse,
                                const SensorMounting& mounting,
                                const EdgeThresholds& thresholds,
                                const SubImageSearchOptions& options,
                                int threads) {
  const size_t n = nominal.windows.size();
  std::vector<DiscGuess> predicted(n);
  for (size_t i = 0; i < n; ++i) {
    predicted[i] = {mounting.Apply(nominal.windows[i].centre_px),
                    mounting.scale * nominal.windows[i].radius_px};
  }
  const RaySampling sampling{options.rays, kFineStepPx, kFineBandPx};
  const int min_inliers = MinInliers(options, sampling.rays);
  std::vector<EyeSearch> searches(n);
  ParallelFor(n, threads, [&](size_t i) {
    EyeSearch& s = searches[i];
    s.guess = predicted[i];
    const CircleFit& first = coarse[i].fit;
    if (coarse[i].found &&
        (first.circle.centre - s.guess.centre).norm() > kFineGuessPx) {
      s.guess.centre = first.circle.centre;
    }
    s.edges = CastRays<T>(raw, s.guess,
                          NeighbourGuesses(predicted, nominal.neighbours[i]),
                          sampling, thresholds);
    s.fit = FitCircle(s.edges.points,
                      {options.inlier_px, min_inliers, kOutsideCost});
    s.found = s.fit.ok && s.fit.largest_gap_rad <= kMaxGapForFreeRadiusRad &&
              Accept(s.fit, s.guess, kFineBandPx, min_inliers);
    s.radius_fitted = s.found;
  });
  // Discs with too short an arc for their own radius: the image's median.
  const double radius =
      MedianFreeRadius(searches, mounting.scale * nominal.windows[0].radius_px);
  ParallelFor(n, threads, [&](size_t i) {
    EyeSearch& s = searches[i];
    if (s.found) return;
    s.fit = FitCircleOfRadius(s.edges.points, radius, s.guess.centre,
                              {options.inlier_px, min_inliers, kOutsideCost});
    s.found = Accept(s.fit, s.guess, kFineBandPx, min_inliers);
  });
  return searches;
}

// -------------------------------------------------------------- mounting

// Least squares similarity over the used eyes: with q = n - p,
// f - p = (a q_x - b q_y + t_x, b q_x + a q_y + t_y), a = s cos(theta),
// b = s sin(theta); a shift only for one eye, the identity for none.
SensorMounting SolveMounting(const std::vector<Eigen::Vector2d>& nominal,
                             const std::vector<Eigen::Vector2d>& found,
                             const std::vector<bool>& used,
                             const Eigen::Vector2d& pivot) {
  SensorMounting mounting;
  mounting.pivot_px = pivot;
  mounting.eyes_used =
      static_cast<int>(std::count(used.begin(), used.end(), true));
  if (mounting.eyes_used == 0) return mounting;
  if (mounting.eyes_used == 1) {
    for (size_t i = 0; i < used.size(); ++i) {
      if (used[i]) mounting.shift_px = found[i] - nominal[i];
    }
    return mounting;
  }
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
  for (size_t i = 0; i < used.size(); ++i) {
    if (!used[i]) continue;
    const Eigen::Vector2d q = nominal[i] - pivot;
    const Eigen::Vector2d f = found[i] - pivot;
    Eigen::Matrix<double, 2, 4> jacobian;
    jacobian << q.x(), -q.y(), 1.0, 0.0, q.y(), q.x(), 0.0, 1.0;
    normal += jacobian.transpose() * jacobian;
    rhs += jacobian.transpose() * f;
  }
  const Eigen::Vector4d x = normal.ldlt().solve(rhs);
  mounting.scale = std::hypot(x(0), x(1));
  mounting.rotation_rad = std::atan2(x(1), x(0));
  mounting.shift_px = x.tail<2>();
  return mounting;
}

// Fits, then drops the worst eye while its residual exceeds reject_px.
SensorMounting FitMounting(const std::vector<Eigen::Vector2d>& nominal,
                           const std::vector<Eigen::Vector2d>& found,
                           std::vector<bool> used, const Eigen::Vector2d& pivot,
                           double reject_px) {
  while (true) {
    SensorMounting mounting = SolveMounting(nominal, found, used, pivot);
    double worst = -1.0;
    size_t worst_eye = 0;
    double squares = 0.0;
    for (size_t i = 0; i < used.size(); ++i) {
      if (!used[i]) continue;
      const double residual = (found[i] - mounting.Apply(nominal[i])).norm();
      squares += residual * residual;
      if (residual > worst) {
        worst = residual;
        worst_eye = i;
      }
    }
    if (worst <= reject_px) {
      if (mounting.eyes_used > 0) {
        mounting.rms_px = std::sqrt(squares / mounting.eyes_used);
      }
      return mounting;
    }
    used[worst_eye] = false;
  }
}

SensorMounting MountingOf(const std::vector<EyeSearch>& searches,
                          const NominalDiscs& nominal, double reject_px) {
  std::vector<Eigen::Vector2d> layout;
  std::vector<Eigen::Vector2d> found;
  std::vector<bool> used;
  for (size_t i = 0; i < searches.size(); ++i) {
    layout.push_back(nominal.windows[i].centre_px);
    found.push_back(searches[i].fit.circle.centre);
    used.push_back(searches[i].found);
  }
  return FitMounting(layout, found, used, nominal.SensorCentre(), reject_px);
}

// ------------------------------------------------------- discs and blobs

// How far the disc (c, r) reaches beyond the window's pixel centres.
double WindowClip(const SubImage& window, const Eigen::Vector2d& c, double r) {
  const double first_x = window.window_x;
  const double first_y = window.window_y;
  const double last_x = first_x + window.window_size - 1;
  const double last_y = first_y + window.window_size - 1;
  return std::max({0.0, first_x - (c.x() - r), (c.x() + r) - last_x,
                   first_y - (c.y() - r), (c.y() + r) - last_y});
}

FoundDisc DescribeDisc(int eye, const EyeSearch& search, const SubImage& window,
                       const SensorMounting& mounting, double median_radius,
                       const SubImageSearchOptions& options) {
  FoundDisc disc;
  disc.eye = eye;
  disc.rays = search.edges.rays;
  disc.edge_rays = static_cast<int>(search.edges.points.size());
  disc.inlier_rays = search.fit.ok ? search.fit.inliers : 0;
  const Eigen::Vector2d predicted = mounting.Apply(window.centre_px);
  if (search.found) {
    disc.centre_px = search.fit.circle.centre;
    disc.radius_px = search.fit.circle.radius;
    disc.radius_fitted = search.radius_fitted;
    disc.centre_sigma_px = search.fit.centre_sigma_px;
    disc.edge_rms_px = search.fit.rms_px;
  } else {
    disc.centre_px = predicted;
    disc.radius_px = median_radius;
  }
  disc.mask_radius_px = std::max(0.0, disc.radius_px - options.mask_margin_px);
  disc.offset_px = disc.centre_px - window.centre_px;
  disc.residual_px = (disc.centre_px - predicted).norm();
  disc.window_clip_px = WindowClip(window, disc.centre_px, disc.mask_radius_px);

  if (!search.found) {
    disc.status = DiscStatus::kNotFound;
    disc.message =
        EyePrefix(eye) + "no disc found (" + std::to_string(disc.edge_rays) +
        " of " + std::to_string(disc.rays) +
        " rays gave an edge; the disc is dark, blacked out, or "
        "more than " +
        Number(options.max_offset_px, 0) + " px from its layout place)";
    return disc;
  }
  if (disc.residual_px > options.misplaced_px) {
    disc.status = DiscStatus::kMisplaced;
    disc.message = EyePrefix(eye) + "disc found " +
                   Number(disc.residual_px, 1) +
                   " px from where the layout and the sensor mounting put it "
                   "(over " +
                   Number(options.misplaced_px, 1) +
                   " px): not this eye's disc, or a broken fit";
  } else {
    disc.status = DiscStatus::kFound;
  }
  if (disc.offset_px.norm() > options.offset_warning_px) {
    disc.warning =
        EyePrefix(eye) + "disc centre " + Number(disc.offset_px.norm(), 1) +
        " px from the layout's (offset " + Number(disc.offset_px.x(), 2) +
        ", " + Number(disc.offset_px.y(), 2) + " px)";
    if (disc.window_clip_px > 0.0) {
      disc.warning += "; the layout window cuts " +
                      Number(disc.window_clip_px, 1) +
                      " px off its masked disc";
    }
  }
  return disc;
}

std::vector<UnmatchedBlob> FindUnmatchedBlobs(
    const cv::Mat& grid, const std::vector<FoundDisc>& discs, double lit_dn,
    double min_area_px) {
  cv::Mat lit = grid > lit_dn;
  for (const FoundDisc& disc : discs) {
    FillGridDisc(disc.centre_px, disc.radius_px + kBlobGuardPx, 0, &lit);
  }
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(lit, labels, stats,
                                                     centroids, 8, CV_32S);
  std::vector<UnmatchedBlob> blobs;
  constexpr double kSampleArea = kGridPx * kGridPx;
  for (int label = 1; label < count; ++label) {
    const double area = stats.at<int>(label, cv::CC_STAT_AREA) * kSampleArea;
    if (area < min_area_px) continue;
    UnmatchedBlob blob;
    blob.area_px = area;
    blob.centroid_px = {centroids.at<double>(label, 0) * kGridPx,
                        centroids.at<double>(label, 1) * kGridPx};
    blob.bounding_box =
        cv::Rect(stats.at<int>(label, cv::CC_STAT_LEFT) * kGridPx,
                 stats.at<int>(label, cv::CC_STAT_TOP) * kGridPx,
                 stats.at<int>(label, cv::CC_STAT_WIDTH) * kGridPx,
                 stats.at<int>(label, cv::CC_STAT_HEIGHT) * kGridPx);
    blobs.push_back(blob);
  }
  std::sort(blobs.begin(), blobs.end(),
            [](const UnmatchedBlob& a, const UnmatchedBlob& b) {
              return a.area_px > b.area_px;
            });
  return blobs;
}

template <typename T>
SubImageMap FindTyped(const cv::Mat& raw, const NominalDiscs& nominal,
                      const SubImageSearchOptions& options) {
  const int threads = options.threads > 0 ? options.threads : HardwareThreads();
  const cv::Mat grid = GridSample<T>(raw);
  const Levels levels = EstimateLevels<T>(
      grid, nominal, options.max_offset_px + kCoarseBandExtraPx);
  const EdgeThresholds thresholds{
      levels.dark, levels.noise,
      levels.dark + options.lit_sigmas * levels.noise,
      options.edge_contrast_sigmas * levels.noise};

  const std::vector<EyeSearch> coarse =
      CoarsePass<T>(raw, nominal, thresholds, options, threads);
  const SensorMounting first =
      MountingOf(coarse, nominal, options.misplaced_px);
  const std::vector<EyeSearch> fine =
      FinePass<T>(raw, nominal, coarse, first, thresholds, options, threads);

  SubImageMap map;
  map.dark_dn = levels.dark;
  map.noise_dn = levels.noise;
  map.mounting = MountingOf(fine, nominal, options.misplaced_px);
  const double median_radius =
      MedianFreeRadius(fine, map.mounting.scale * nominal.windows[0].radius_px);
  for (size_t i = 0; i < fine.size(); ++i) {
    const int eye = static_cast<int>(i) + 1;
    map.discs.push_back(DescribeDisc(eye, fine[i], nominal.windows[i],
                                     map.mounting, median_radius, options));
    if (map.discs.back().status == DiscStatus::kNotFound) {
      map.missing_eyes.push_back(eye);
    } else if (map.discs.back().status == DiscStatus::kMisplaced) {
      map.misplaced_eyes.push_back(eye);
    }
  }
  map.unmatched_blobs = FindUnmatchedBlobs(grid, map.discs, thresholds.lit,
                                           options.min_blob_area_px);
  return map;
}

// The columns x in [0, columns) of row y with (x - c_x)^2 + (y - c_y)^2 <=
// r^2 (first > last when none): the span from the square root, then moved
// to the exact test's boundary.
std::pair<int, int> DiscSpan(const Eigen::Vector2d& c, double r, int y,
                             int columns) {
  const double dy = y - c.y();
  const auto inside = [&](int x) {
    const double dx = x - c.x();
    return dx * dx + dy * dy <= r * r;
  };
  const double half = r * r - dy * dy;
  if (half < 0.0) return {1, 0};
  const double reach = std::sqrt(half);
  int first = std::max(0, static_cast<int>(std::ceil(c.x() - reach)));
  int last = std::min(columns - 1, static_cast<int>(std::floor(c.x() + reach)));
  while (first > 0 && inside(first - 1)) --first;
  while (first <= last && !inside(first)) ++first;
  while (last < columns - 1 && inside(last + 1)) ++last;
  while (last >= first && !inside(last)) --last;
  return {first, last};
}

SubImageMap Find(const cv::Mat& raw, const NominalDiscs& nominal,
                 const SubImageSearchOptions& options,
                 const std::string& image_name) {
  options.Check();
  CheckRawImage(raw, nominal.width_px, nominal.height_px, image_name,
                "the layout's sensor");
  const double radius = nominal.windows.front().radius_px;
  if (options.max_offset_px >= 0.25 * radius) {
    throw std::invalid_argument(
        "sub-image search options: max_offset_px " +
        Number(options.max_offset_px, 1) +
        ": expected under a quarter of the disc radius (" +
        Number(0.25 * radius, 1) + " px)");
  }
  return raw.depth() == CV_16U ? FindTyped<uint16_t>(raw, nominal, options)
                               : FindTyped<uint8_t>(raw, nominal, options);
}

std::vector<std::vector<int>> Neighbours(const ShellLayout& layout) {
  std::vector<std::vector<int>> neighbours;
  for (const NominalEye& eye : layout.Eyes()) {
    neighbours.push_back(eye.neighbours);
  }
  return neighbours;
}

}  // namespace

void SubImageSearchOptions::Check() const {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("sub-image search options: " + what);
  };
  const auto positive = [&](double value, const char* name) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      fail(std::string(name) + ": expected a finite number > 0");
    }
  };
  positive(max_offset_px, "max_offset_px");
  if (rays < 16) fail("rays: expected at least 16");
  positive(lit_sigmas, "lit_sigmas");
  if (!(edge_contrast_sigmas >= 2.0 * lit_sigmas) ||
      !std::isfinite(edge_contrast_sigmas)) {
    fail("edge_contrast_sigmas: expected a finite number >= 2 lit_sigmas");
  }
  if (!(min_edge_fraction > 0.0 && min_edge_fraction <= 1.0)) {
    fail("min_edge_fraction: expected a number in (0, 1]");
  }
  positive(inlier_px, "inlier_px");
  positive(misplaced_px, "misplaced_px");
  positive(offset_warning_px, "offset_warning_px");
  if (!(mask_margin_px >= 0.0) || !std::isfinite(mask_margin_px)) {
    fail("mask_margin_px: expected a finite number >= 0");
  }
  if (!(min_blob_area_px >= 0.0) || !std::isfinite(min_blob_area_px)) {
    fail("min_blob_area_px: expected a finite number >= 0");
  }
  if (threads < 0) fail("threads: expected >= 0 (0 = all hardware threads)");
}

Eigen::Vector2d SensorMounting::Apply(const Eigen::Vector2d& nominal_px) const {
  const Eigen::Rotation2Dd rotation(rotation_rad);
  return pivot_px + scale * (rotation * (nominal_px - pivot_px)) + shift_px;
}

const FoundDisc& SubImageMap::disc(int eye) const {
  if (eye < 1 || eye > static_cast<int>(discs.size())) {
    throw std::out_of_range("eye " + std::to_string(eye) +
                            " does not exist (eyes are 1.." +
                            std::to_string(discs.size()) + ")");
  }
  return discs[eye - 1];
}

bool SubImageMap::AllFound() const {
  return missing_eyes.empty() && misplaced_eyes.empty() &&
         unmatched_blobs.empty();
}

std::string SubImageMap::Summary() const {
  const size_t found = discs.size() - missing_eyes.size();
  std::string out =
      std::to_string(found) + " of " + std::to_string(discs.size()) +
      " discs found (" + std::to_string(missing_eyes.size()) + " missing, " +
      std::to_string(misplaced_eyes.size()) + " misplaced), " +
      std::to_string(unmatched_blobs.size()) + " unmatched blobs; dark " +
      Number(dark_dn, 1) + " DN, noise " + Number(noise_dn, 2) + " DN\n";
  out += "sensor mounting over " + std::to_string(mounting.eyes_used) +
         " eyes: shift (" + Number(mounting.shift_px.x(), 2) + ", " +
         Number(mounting.shift_px.y(), 2) + ") px, rotation " +
         Number(mounting.rotation_rad * 180.0 / M_PI, 4) + " deg, scale " +
         Number(mounting.scale, 6) + ", rms " + Number(mounting.rms_px, 3) +
         " px\n";
  std::vector<int> off;
  std::vector<int> clipped;
  double largest_offset = 0.0;
  double largest_clip = 0.0;
  for (const FoundDisc& disc : discs) {
    if (!disc.message.empty()) out += disc.message + "\n";
    if (!disc.warning.empty()) {
      off.push_back(disc.eye);
      largest_offset = std::max(largest_offset, disc.offset_px.norm());
    }
    if (disc.status != DiscStatus::kNotFound && disc.window_clip_px > 0.0) {
      clipped.push_back(disc.eye);
      largest_clip = std::max(largest_clip, disc.window_clip_px);
    }
  }
  for (const UnmatchedBlob& blob : unmatched_blobs) {
    out += "unmatched lit blob of " + Number(blob.area_px, 0) + " px at (" +
           Number(blob.centroid_px.x(), 1) + ", " +
           Number(blob.centroid_px.y(), 1) + ")\n";
  }
  if (!off.empty()) {
    out += "warning: " + std::to_string(off.size()) +
           " discs off their layout places (up to " +
           Number(largest_offset, 1) + " px): eyes " + EyeList(off) + "\n";
  }
  if (!clipped.empty()) {
    out += "warning: the layout windows cut up to " + Number(largest_clip, 1) +
           " px off " + std::to_string(clipped.size()) +
           " masked discs: eyes " + EyeList(clipped) + "\n";
  }
  return out;
}

SubImageMap FindSubImages(const cv::Mat& raw, const ShellLayout& layout,
                          const SubImageSearchOptions& options,
                          const std::string& image_name) {
  NominalDiscs nominal;
  for (const NominalEye& eye : layout.Eyes()) {
    nominal.windows.push_back(eye.sub_image);
  }
  nominal.neighbours = Neighbours(layout);
  nominal.width_px = layout.sensor().width_px;
  nominal.height_px = layout.sensor().height_px;
  return Find(raw, nominal, options, image_name);
}

SubImageMap FindSubImages(const cv::Mat& raw, const CameraUnit& unit,
                          const SubImageSearchOptions& options,
                          const std::string& image_name) {
  NominalDiscs nominal;
  for (const Eye& eye : unit.eyes()) nominal.windows.push_back(eye.sub_image);
  nominal.neighbours = Neighbours(unit.Layout());
  nominal.width_px = unit.sensor().width_px;
  nominal.height_px = unit.sensor().height_px;
  return Find(raw, nominal, options, image_name);
}

UprightSubImage CutUpright(const cv::Mat& raw, const SubImage& window,
                           const FoundDisc& disc) {
  if (raw.empty() || raw.channels() != 1 ||
      (raw.depth() != CV_8U && raw.depth() != CV_16U)) {
    throw std::invalid_argument(
        "CutUpright: expected a single-channel 8- or 16-bit raw image, got " +
        (raw.empty() ? std::string("an empty image")
                     : cv::typeToString(raw.type())));
  }
  const cv::Rect rect(window.window_x, window.window_y, window.window_size,
                      window.window_size);
  if (window.window_size < 1 ||
      (rect & cv::Rect(0, 0, raw.cols, raw.rows)) != rect) {
    throw std::invalid_argument("CutUpright: eye " + std::to_string(disc.eye) +
                                ": window (" + std::to_string(rect.x) + ", " +
                                std::to_string(rect.y) + ", size " +
                                std::to_string(rect.width) + ") leaves the " +
                                std::to_string(raw.cols) + " x " +
                                std::to_string(raw.rows) + " raw image");
  }
  UprightSubImage out;
  out.window = window;
  // Flipping both axes is the point reflection x' = window_x + S - 1 - x.
  cv::flip(raw(rect), out.image, -1);
  out.disc_centre_px = window.RawToUpright(disc.centre_px);
  out.mask_radius_px = disc.mask_radius_px;
  out.mask = cv::Mat(rect.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < out.mask.rows; ++y) {
    const auto [first, last] =
        DiscSpan(out.disc_centre_px, out.mask_radius_px, y, out.mask.cols);
    if (first <= last) {
      std::fill(out.mask.ptr<uchar>(y) + first,
                out.mask.ptr<uchar>(y) + last + 1, uchar{255});
    }
  }
  return out;
}

}  // namespace omma
