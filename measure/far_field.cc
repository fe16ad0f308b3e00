#include "measure/far_field.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "measure/panorama.h"
#include "measure/sub_image_levels.h"
#include "model/parallel.h"
#include "model/statistics.h"

namespace omma {
namespace {

constexpr double kStepTolerancePx = 1e-4;
constexpr double kMaxRefinementDriftPx = 1.0;
// The integer search and the refinement sample b this far inside its disc.
constexpr double kDiscMarginPx = 2.0;

// The calibration's map from a's upright pixels to b's at infinity.
class InfinityMap {
 public:
  InfinityMap(const Eye& a, const Eye& b)
      : a_(a),
        b_(b),
        b_from_a_(b.eye_from_rig.RotationMatrix() *
                  a.eye_from_rig.RotationMatrix().transpose()) {}

  std::optional<Eigen::Vector2d> operator()(const Eigen::Vector2d& u) const {
    const std::optional<Eigen::Vector3d> ray = a_.intrinsics.Unproject(u);
    if (!ray) return std::nullopt;
    return b_.intrinsics.Project(b_from_a_ * *ray);
  }

  // The map at u and its Jacobian (central differences of 1 px).
  bool Linearise(const Eigen::Vector2d& u, Eigen::Vector2d* p,
                 Eigen::Matrix2d* jacobian) const {
    const auto at = (*this)(u);
    const auto xp = (*this)(u + Eigen::Vector2d(1, 0));
    const auto xm = (*this)(u - Eigen::Vector2d(1, 0));
    const auto yp = (*this)(u + Eigen::Vector2d(0, 1));
    const auto ym = (*this)(u - Eigen::Vector2d(0, 1));
    if (!at || !xp || !xm || !yp || !ym) return false;
    *p = *at;
    jacobian->col(0) = 0.5 * (*xp - *xm);
    jacobian->col(1) = 0.5 * (*yp - *ym);
    return true;
  }

 private:
  const Eye& a_;
  const Eye& b_;
  Eigen::Matrix3d b_from_a_;
};

// a's window at an integer pixel, its mean and its standard deviation.
struct Template {
  std::vector<float> values;
  std::vector<Eigen::Vector2d> offsets;  // x of each value
  double mean = 0.0;
  double sd = 0.0;
};

Template TemplateAt(const cv::Mat& image, int cx, int cy, int h) {
  Template t;
  for (int dy = -h; dy <= h; ++dy) {
    const float* row = image.ptr<float>(cy + dy);
    for (int dx = -h; dx <= h; ++dx) {
      t.values.push_back(row[cx + dx]);
      t.offsets.emplace_back(dx, dy);
    }
  }
  double sum = 0.0, sum2 = 0.0;
  for (float v : t.values) {
    sum += v;
    sum2 += static_cast<double>(v) * v;
  }
  const double n = static_cast<double>(t.values.size());
  t.mean = sum / n;
  t.sd = std::sqrt(std::max(0.0, sum2 / n - t.mean * t.mean));
  return t;
}

// ZNCC of the template against b sampled at p + o + A x.
double ZnccAt(const Template& t, const cv::Mat& b, const Eigen::Vector2d& p,
              const Eigen::Matrix2d& a, const Eigen::Vector2d& o) {
  double sum = 0.0, sum2 = 0.0, cross = 0.0;
  const size_t n = t.values.size();
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d q = p + o + a * t.offsets[k];
    const double s =
        SampleBilinear(b, static_cast<float>(q.x()), static_cast<float>(q.y()));
    sum += s;
    sum2 += s * s;
    cross += s * (t.values[k] - t.mean);
  }
  const double mean = sum / n;
  const double var = sum2 / n - mean * mean;
  if (!(var > 0.0) || !(t.sd > 0.0)) return -1.0;
  return cross / n / (std::sqrt(var) * t.sd);
}

struct Refinement {
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  double sigma_px = 0.0;
  bool converged = false;
};

// Gauss-Newton on theta = (o, g, c, g_x, g_y) of
//   sum_x (I_b(p + o + A x) - (g + g_x x_1 / h + g_y x_2 / h) T(x) - c)^2:
// the gain may change linearly across the window, as what the flat field
// leaves of the vignetting does.
Refinement RefineOffset(const Template& t, const cv::Mat& b,
                        const Eigen::Vector2d& p, const Eigen::Matrix2d& a,
                        const Eigen::Vector2d& start, int max_iterations) {
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  Refinement out;
  Vector6d theta = Vector6d::Zero();
  theta.head<2>() = start;
  const size_t n = t.values.size();
  const double half = std::max(1.0, t.offsets.back().x());
  const auto sample = [&](const Eigen::Vector2d& q) {
    return static_cast<double>(SampleBilinear(b, static_cast<float>(q.x()),
                                              static_cast<float>(q.y())));
  };
  // Gain and offset from the start's window.
  {
    double sum = 0.0, cross = 0.0;
    for (size_t k = 0; k < n; ++k) {
      const double s = sample(p + start + a * t.offsets[k]);
      sum += s;
      cross += s * (t.values[k] - t.mean);
    }
    const double var_t = t.sd * t.sd * n;
    theta[2] = var_t > 0.0 ? cross / var_t : 1.0;
    theta[3] = sum / n - theta[2] * t.mean;
  }
  Matrix6d normal;
  double squares = 0.0;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    normal.setZero();
    Vector6d gradient = Vector6d::Zero();
    squares = 0.0;
    const Eigen::Vector2d o = theta.head<2>();
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector2d q = p + o + a * t.offsets[k];
      const double s = sample(q);
      const double gx = sample(q + Eigen::Vector2d(0.5, 0.0)) -
                        sample(q - Eigen::Vector2d(0.5, 0.0));
      const double gy = sample(q + Eigen::Vector2d(0.0, 0.5)) -
                        sample(q - Eigen::Vector2d(0.0, 0.5));
      const double u = t.offsets[k].x() / half, v = t.offsets[k].y() / half;
      const double value = t.values[k];
      const double gain = theta[2] + theta[4] * u + theta[5] * v;
      const double r = s - gain * value - theta[3];
      Vector6d j;
      j << gx, gy, -value, -1.0, -u * value, -v * value;
      normal += j * j.transpose();
      gradient += j * r;
      squares += r * r;
    }
    const Vector6d step = normal.ldlt().solve(-gradient);
    if (!step.allFinite()) return out;
    theta += step;
    if (step.head<2>().norm() < kStepTolerancePx) {
      out.converged = true;
      break;
    }
  }
  if (!out.converged) return out;
  const Matrix6d covariance =
      squares / static_cast<double>(n - 6) * normal.inverse();
  out.offset = theta.head<2>();
  out.sigma_px =
      std::max(kMinFarFieldSigmaPx,
               std::sqrt(0.5 * (covariance(0, 0) + covariance(1, 1))));
  return out;
}

struct EyeMatches {
  std::vector<FarFieldTrack> tracks;
  FarFieldStats stats;
  std::vector<double> sigmas;
};

// The integer offset o in [-search_px, search_px]^2 of the largest ZNCC
// of the template against b at p + o + A x.
Eigen::Vector2d BestIntegerOffset(const Template& t, const cv::Mat& image_b,
                                  const Eigen::Vector2d& p,
                                  const Eigen::Matrix2d& jacobian,
                                  int search_px) {
  double best = -2.0;
  Eigen::Vector2d best_offset = Eigen::Vector2d::Zero();
  for (int oy = -search_px; oy <= search_px; ++oy) {
    for (int ox = -search_px; ox <= search_px; ++ox) {
      const Eigen::Vector2d o(ox, oy);
      const double z = ZnccAt(t, image_b, p, jacobian, o);
      if (z > best) {
        best = z;
        best_offset = o;
      }
    }
  }
  return best_offset;
}

// Grid point u of eye a (template t) in neighbour b: about the infinity
// map's p, the best integer offset, refined (RefineOffset). Nothing where
// the search would leave b's disc; nothing, counted in `stats`, where the
// best offset lies on the search's border or the refinement diverges,
// drifts more than kMaxRefinementDriftPx or ends below min_zncc.
std::optional<FarFieldView> MatchInNeighbour(const Eye& a, const Eye& b,
                                             const cv::Mat& image_b,
                                             const Template& t,
                                             const Eigen::Vector2d& u,
                                             const FarFieldOptions& options,
                                             FarFieldStats* stats) {
  const int h = options.window_half;
  Eigen::Vector2d p;
  Eigen::Matrix2d jacobian;
  if (!InfinityMap(a, b).Linearise(u, &p, &jacobian)) return std::nullopt;
  const double spread = jacobian.norm() * std::sqrt(2.0) * h;
  if ((p - b.sub_image.UprightCentre()).norm() + spread + options.search_px +
          kMaxRefinementDriftPx + kDiscMarginPx >
      b.sub_image.radius_px) {
    return std::nullopt;
  }
  ++stats->candidates;
  const Eigen::Vector2d best_offset =
      BestIntegerOffset(t, image_b, p, jacobian, options.search_px);
  if (best_offset.cwiseAbs().maxCoeff() >= options.search_px) {
    ++stats->rejected_border;
    return std::nullopt;
  }
  const Refinement r = RefineOffset(t, image_b, p, jacobian, best_offset,
                                    options.max_iterations);
  if (!r.converged ||
      (r.offset - best_offset).cwiseAbs().maxCoeff() > kMaxRefinementDriftPx ||
      ZnccAt(t, image_b, p, jacobian, r.offset) < options.min_zncc) {
    ++stats->rejected_zncc;
    return std::nullopt;
  }
  ++stats->matched;
  return FarFieldView{b.id, p + r.offset, r.sigma_px};
}

EyeMatches MatchEye(const Calibration& calibration,
                    const std::vector<cv::Mat>& images, double dn_scale,
                    const FarFieldOptions& options, int id) {
  EyeMatches out;
  const CameraUnit& unit = calibration.unit;
  const Eye& a = unit.eye(id);
  const int h = options.window_half;
  const Eigen::Vector2d centre_a = a.sub_image.UprightCentre();
  const double reach_a = a.sub_image.radius_px - std::sqrt(2.0) * h - 1.0;
  std::vector<int> partners;
  for (int b : unit.Layout().Eye(id).neighbours) {
    if (calibration.HasRigPose(b)) partners.push_back(b);
  }
  const cv::Mat& image_a = images[static_cast<size_t>(id - 1)];
  const double step = options.grid_step_px;
  const int cells = static_cast<int>(std::floor(reach_a / step));
  for (int gy = -cells; gy <= cells; ++gy) {
    for (int gx = -cells; gx <= cells; ++gx) {
      const int cx = static_cast<int>(std::lround(centre_a.x() + gx * step));
      const int cy = static_cast<int>(std::lround(centre_a.y() + gy * step));
      const Eigen::Vector2d u(cx, cy);
      if ((u - centre_a).norm() > reach_a || cx - h < 0 || cy - h < 0 ||
          cx + h >= image_a.cols || cy + h >= image_a.rows) {
        continue;
      }
      const Template t = TemplateAt(image_a, cx, cy, h);
      if (t.sd < options.min_texture_dn * dn_scale) continue;
      ++out.stats.grid_points;
      FarFieldTrack track;
      std::vector<double> sigmas;
      for (int b_id : partners) {
        const std::optional<FarFieldView> view = MatchInNeighbour(
            a, unit.eye(b_id), images[static_cast<size_t>(b_id - 1)], t, u,
            options, &out.stats);
        if (!view) continue;
        track.views.push_back(*view);
        sigmas.push_back(view->sigma_px);
      }
      if (track.views.empty()) continue;
      track.views.insert(track.views.begin(), {id, u, Median(sigmas)});
      out.sigmas.insert(out.sigmas.end(), sigmas.begin(), sigmas.end());
      out.tracks.push_back(std::move(track));
    }
  }
  return out;
}

}  // namespace

std::vector<FarFieldTrack> MatchFarField(const Calibration& calibration,
                                         const cv::Mat& raw,
                                         const std::string& image_name,
                                         const cv::Mat& flat,
                                         const std::string& flat_name,
                                         const FarFieldOptions& options,
                                         FarFieldStats* stats) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const CameraUnit& unit = calibration.unit;
  const std::vector<cv::Mat> images = FlatCorrectedSubImages(
      unit, raw, image_name, flat, flat_name, options.threads);
  const double dn_scale = raw.depth() == CV_16U ? 257.0 : 1.0;
  std::vector<EyeMatches> per_eye(static_cast<size_t>(unit.EyeCount()));
  ParallelFor(per_eye.size(), options.threads, [&](size_t i) {
    const int id = static_cast<int>(i) + 1;
    if (calibration.HasRigPose(id)) {
      per_eye[i] = MatchEye(calibration, images, dn_scale, options, id);
    }
  });
  std::vector<FarFieldTrack> tracks;
  FarFieldStats total;
  std::vector<double> sigmas;
  for (EyeMatches& eye : per_eye) {
    total.grid_points += eye.stats.grid_points;
    total.candidates += eye.stats.candidates;
    total.matched += eye.stats.matched;
    total.rejected_border += eye.stats.rejected_border;
    total.rejected_zncc += eye.stats.rejected_zncc;
    sigmas.insert(sigmas.end(), eye.sigmas.begin(), eye.sigmas.end());
    for (FarFieldTrack& t : eye.tracks) tracks.push_back(std::move(t));
  }
  total.tracks = static_cast<int>(tracks.size());
  total.median_sigma_px = sigmas.empty() ? 0.0 : Median(sigmas);
  total.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  if (stats) *stats = total;
  return tracks;
}

}  // namespace omma
