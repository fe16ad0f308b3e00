#include "measure/panorama.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "model/parallel.h"
#include "model/statistics.h"

namespace omma {
namespace {

// Disc-edge points whose rays bound an eye's view radius.
constexpr int kEdgeSamples = 64;
// Side (px) of the coarse grid that lists each cell's candidate owners.
constexpr int kCandidateGrid = 32;
// Blend weights and sampling keep this far (px) inside a disc.
constexpr double kBlendMarginPx = 1.5;
// The brightest covered pixels (this percentile) read kWhiteLevel.
constexpr double kWhitePercentile = 0.995;
constexpr double kWhiteLevel = 250.0;
// The direction of a point 0.4 m away seen from an eye 68 mm off the
// rig's centre differs from the panorama's by under this much.
constexpr double kParallaxMarginRad = 0.03;

double Angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// The side (cells) of the coarse candidate grid over a panorama of `size`.
int CandidateGridSide(int size) {
  return (size + kCandidateGrid - 1) / kCandidateGrid;
}

// Eye `eye`'s geometry into `g`; the view centre (the rig direction of the
// disc centre) and the view radius (the largest angle from it to
// kEdgeSamples points of the disc's edge). False, and g->calibrated
// false, when the disc centre has no ray.
bool FillEyeGeometry(const Eye& eye, bool calibrated, EyeGeometry* out) {
  EyeGeometry& g = *out;
  g.id = eye.id;
  g.calibrated = calibrated;
  const Pose rig_from_eye = eye.eye_from_rig.Inverse();
  g.rig_from_eye = rig_from_eye.RotationMatrix();
  g.centre = rig_from_eye.translation();
  g.lens_model = eye.intrinsics.model();
  g.intrinsics.assign(eye.intrinsics.parameters().begin(),
                      eye.intrinsics.parameters().end());
  g.intrinsics_f.assign(g.intrinsics.begin(), g.intrinsics.end());
  g.disc_centre = eye.sub_image.UprightCentre();
  g.disc_radius = eye.sub_image.radius_px;
  g.window_size = eye.sub_image.window_size;
  const std::optional<Eigen::Vector3d> centre_ray =
      eye.intrinsics.Unproject(g.disc_centre);
  if (!centre_ray) {
    g.calibrated = false;
    return false;
  }
  g.view_centre = g.rig_from_eye * centre_ray->normalized();
  for (int k = 0; k < kEdgeSamples; ++k) {
    const double a = 2.0 * M_PI * k / kEdgeSamples;
    const std::optional<Eigen::Vector3d> edge = eye.intrinsics.Unproject(
        g.disc_centre +
        g.disc_radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
    if (!edge) continue;
    g.view_radius_rad = std::max(g.view_radius_rad,
                                 Angle(g.view_centre, g.rig_from_eye * *edge));
  }
  return true;
}

// The panorama's scale and size: pixel_angle = 1 / (the calibrated eyes'
// mean focal length, px), and a square reaching the largest view angle
// from +z (view centre plus view radius) with 2 px to spare on each side.
PanoramaGeometry FitGeometry(const CameraUnit& unit,
                             const std::vector<EyeGeometry>& eyes) {
  double focal_sum = 0.0, theta_max = 0.0;
  int calibrated = 0;
  for (const Eye& eye : unit.eyes()) {
    const EyeGeometry& g = eyes[static_cast<size_t>(eye.id - 1)];
    if (!g.calibrated) continue;
    focal_sum += 0.5 * (eye.intrinsics.fx() + eye.intrinsics.fy());
    ++calibrated;
    theta_max =
        std::max(theta_max, Angle(g.view_centre, Eigen::Vector3d::UnitZ()) +
                                g.view_radius_rad);
  }
  if (calibrated == 0) {
    throw std::invalid_argument("the calibration has no calibrated eye");
  }
  PanoramaGeometry out;
  out.pixel_angle_rad = calibrated / focal_sum;
  out.size =
      2 * static_cast<int>(std::ceil(theta_max / out.pixel_angle_rad)) + 5;
  return out;
}

// Candidate owners per coarse grid cell (kCandidateGrid px square,
// row-major): the eye nearest the cell's centre at angle a0 and every eye
// within a0 + 2 * half diagonal, so that the cell's nearest eye at any of
// its pixels is among them.
std::vector<std::vector<int>> CandidateOwners(
    const PanoramaGeometry& geometry, const std::vector<EyeGeometry>& eyes,
    int threads) {
  const int grid = CandidateGridSide(geometry.size);
  // The equidistant projection stretches azimuths by theta / sin theta,
  // at most 1.2 within 60 degrees.
  const double half_diagonal =
      std::sqrt(0.5) * kCandidateGrid * geometry.pixel_angle_rad * 1.2;
  std::vector<std::vector<int>> candidates(static_cast<size_t>(grid) * grid);
  ParallelFor(candidates.size(), threads, [&](size_t cell) {
    const int gx = static_cast<int>(cell) % grid,
              gy = static_cast<int>(cell) / grid;
    const Eigen::Vector3d d = geometry.Direction(
        (gx + 0.5) * kCandidateGrid - 0.5, (gy + 0.5) * kCandidateGrid - 0.5);
    double nearest = std::numeric_limits<double>::infinity();
    for (const EyeGeometry& g : eyes) {
      if (g.calibrated) nearest = std::min(nearest, Angle(d, g.view_centre));
    }
    for (const EyeGeometry& g : eyes) {
      if (g.calibrated &&
          Angle(d, g.view_centre) <= nearest + 2.0 * half_diagonal) {
        candidates[cell].push_back(g.id);
      }
    }
  });
  return candidates;
}

}  // namespace

std::optional<Eigen::Vector2d> ProjectInEye(const EyeGeometry& eye,
                                            const Eigen::Vector3d& d_eye) {
  double pixel[2];
  const bool projected = VisitLensModel(eye.lens_model, [&](auto model) {
    return decltype(model)::Project(eye.intrinsics.data(), d_eye.data(), pixel);
  });
  if (!projected) return std::nullopt;
  return Eigen::Vector2d(pixel[0], pixel[1]);
}

bool InsideDisc(const EyeGeometry& eye, const Eigen::Vector2d& upright,
                double margin_px) {
  const double r = eye.disc_radius - margin_px;
  return (upright - eye.disc_centre).squaredNorm() <= r * r;
}

Eigen::Vector3d PanoramaGeometry::Direction(double u, double v) const {
  const double c = Centre();
  const double dx = u - c, dy = v - c;
  const double r = std::sqrt(dx * dx + dy * dy);
  const double theta = pixel_angle_rad * r;
  if (r < 1e-12) return Eigen::Vector3d::UnitZ();
  const double s = std::sin(theta) / r;
  return Eigen::Vector3d(s * dx, s * dy, std::cos(theta));
}

Eigen::Vector2d PanoramaGeometry::Pixel(
    const Eigen::Vector3d& direction) const {
  const Eigen::Vector3d d = direction.normalized();
  const double lateral = std::hypot(d.x(), d.y());
  const double theta = std::atan2(lateral, d.z());
  const double c = Centre();
  if (lateral < 1e-15) return Eigen::Vector2d(c, c);
  const double r = theta / pixel_angle_rad / lateral;
  return Eigen::Vector2d(c + r * d.x(), c + r * d.y());
}

EyeRayGrid::EyeRayGrid(const EyeIntrinsics& intrinsics, int window_size,
                       int step)
    : step_(step) {
  nodes_ = (window_size - 1) / step + 2;
  nodes_rays_.resize(static_cast<size_t>(nodes_) * nodes_);
  for (int j = 0; j < nodes_; ++j) {
    for (int i = 0; i < nodes_; ++i) {
      const std::optional<Eigen::Vector3d> ray =
          intrinsics.Unproject(Eigen::Vector2d(static_cast<double>(i) * step,
                                               static_cast<double>(j) * step));
      // Outside the model's range (far beyond the disc): straight ahead,
      // never used for a pixel in the disc.
      nodes_rays_[static_cast<size_t>(j) * nodes_ + i] =
          ray ? Eigen::Vector3f(ray->normalized().cast<float>())
              : Eigen::Vector3f::UnitZ();
    }
  }
}

Eigen::Vector3f EyeRayGrid::Ray(double x, double y) const {
  const double gx = std::clamp(x / step_, 0.0, nodes_ - 1.000001);
  const double gy = std::clamp(y / step_, 0.0, nodes_ - 1.000001);
  const int i = static_cast<int>(gx), j = static_cast<int>(gy);
  const float fx = static_cast<float>(gx - i), fy = static_cast<float>(gy - j);
  const Eigen::Vector3f* r0 = &nodes_rays_[static_cast<size_t>(j) * nodes_ + i];
  const Eigen::Vector3f* r1 = r0 + nodes_;
  const Eigen::Vector3f ray = (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) +
                              fy * ((1 - fx) * r1[0] + fx * r1[1]);
  return ray.normalized();
}

Panorama::Panorama(const Calibration& calibration, int threads) {
  const CameraUnit& unit = calibration.unit;
  const int count = unit.EyeCount();
  eyes_.resize(static_cast<size_t>(count));
  rays_.resize(static_cast<size_t>(count));
  neighbours_.resize(static_cast<size_t>(count));
  pixels_of_.resize(static_cast<size_t>(count));
  const ShellLayout& layout = unit.Layout();
  ParallelFor(static_cast<size_t>(count), threads, [&](size_t i) {
    const Eye& eye = unit.eyes()[i];
    rays_[i] = EyeRayGrid(eye.intrinsics, eye.sub_image.window_size);
    if (FillEyeGeometry(eye, calibration.eye(eye.id).calibrated, &eyes_[i])) {
      neighbours_[i] = layout.Eye(eye.id).neighbours;
    }
  });
  geometry_ = FitGeometry(unit, eyes_);
  const std::vector<std::vector<int>> candidates =
      CandidateOwners(geometry_, eyes_, threads);
  AssignOwners(candidates, threads);
  for (int v = 0; v < geometry_.size; ++v) {
    const int16_t* owner = owner_.ptr<int16_t>(v);
    for (int u = 0; u < geometry_.size; ++u) {
      if (owner[u] > 0) {
        pixels_of_[static_cast<size_t>(owner[u] - 1)].push_back(
            v * geometry_.size + u);
      }
    }
  }
}

void Panorama::AssignOwners(const std::vector<std::vector<int>>& candidates,
                            int threads) {
  const int size = geometry_.size;
  const int grid = CandidateGridSide(size);
  owner_ = cv::Mat::zeros(size, size, CV_16SC1);
  upright_ = cv::Mat(size, size, CV_32FC2, cv::Scalar(-1.0f, -1.0f));
  ParallelFor(static_cast<size_t>(size), threads, [&](size_t row) {
    const int v = static_cast<int>(row);
    int16_t* owner = owner_.ptr<int16_t>(v);
    cv::Vec2f* upright = upright_.ptr<cv::Vec2f>(v);
    for (int u = 0; u < size; ++u) {
      const std::vector<int>& list =
          candidates[static_cast<size_t>(v / kCandidateGrid) * grid +
                     u / kCandidateGrid];
      if (list.empty()) continue;
      const Eigen::Vector3d d = geometry_.Direction(u, v);
      int best = 0;
      double best_dot = -2.0;
      for (int id : list) {
        const double dot = d.dot(eye(id).view_centre);
        if (dot > best_dot) {
          best_dot = dot;
          best = id;
        }
      }
      const EyeGeometry& g = eye(best);
      const std::optional<Eigen::Vector2d> x2 =
          ProjectInEye(g, g.rig_from_eye.transpose() * d);
      if (!x2 || !InsideDisc(g, *x2, 0.0)) continue;
      owner[u] = static_cast<int16_t>(best);
      upright[u] =
          cv::Vec2f(static_cast<float>(x2->x()), static_cast<float>(x2->y()));
    }
  });
}

Eigen::Vector3d Panorama::PointAt(int u, int v, double range_mm) const {
  const int id = owner_.at<int16_t>(v, u);
  const EyeGeometry& g = eye(id);
  const cv::Vec2f x2 = upright_.at<cv::Vec2f>(v, u);
  return g.centre +
         range_mm * g.rig_from_eye * rays(id).Ray(x2[0], x2[1]).cast<double>();
}

bool Panorama::InCell(int id, const Eigen::Vector3d& direction) const {
  const double own = direction.dot(eye(id).view_centre);
  for (int n : neighbours_[static_cast<size_t>(id - 1)]) {
    if (eye(n).calibrated && direction.dot(eye(n).view_centre) > own) {
      return false;
    }
  }
  return true;
}

cv::Mat UprightWindow(const cv::Mat& raw, const SubImage& sub) {
  const cv::Rect window(sub.window_x, sub.window_y, sub.window_size,
                        sub.window_size);
  const cv::Rect inside = window & cv::Rect(0, 0, raw.cols, raw.rows);
  cv::Mat full = cv::Mat::zeros(sub.window_size, sub.window_size, raw.type());
  raw(inside).copyTo(full(inside - window.tl()));
  cv::Mat flipped, out;
  cv::flip(full, flipped, -1);
  flipped.convertTo(out, CV_32F);
  return out;
}

cv::Mat ReconstructImage(const Panorama& panorama,
                         const std::vector<cv::Mat>& upright_images,
                         const cv::Mat& range_mm, int threads) {
  const int size = panorama.geometry().size;
  cv::Mat blended(size, size, CV_32FC1, cv::Scalar(0.0f));
  const cv::Mat& owner = panorama.owner();
  // An eye can see a direction only within its view radius (plus the
  // parallax of a near point, under kParallaxMarginRad): cheap to test.
  std::vector<double> min_cosine(static_cast<size_t>(panorama.EyeCount()));
  for (int id = 1; id <= panorama.EyeCount(); ++id) {
    min_cosine[static_cast<size_t>(id - 1)] =
        std::cos(panorama.eye(id).view_radius_rad + kParallaxMarginRad);
  }
  ParallelFor(static_cast<size_t>(size), threads, [&](size_t row) {
    const int v = static_cast<int>(row);
    float* out = blended.ptr<float>(v);
    for (int u = 0; u < size; ++u) {
      const int id = owner.at<int16_t>(v, u);
      if (id <= 0) continue;
      // The point: the depth map's, else the direction at infinity.
      const float range = range_mm.empty() ? NAN : range_mm.at<float>(v, u);
      std::optional<Eigen::Vector3d> point;
      if (std::isfinite(range)) {
        point = panorama.PointAt(u, v, static_cast<double>(range));
      }
      const Eigen::Vector3d d = panorama.geometry().Direction(u, v);
      double sum = 0.0, weights = 0.0;
      std::vector<int> eyes = panorama.neighbours(id);
      eyes.push_back(id);
      for (int e : eyes) {
        const EyeGeometry& g = panorama.eye(e);
        if (!g.calibrated ||
            d.dot(g.view_centre) < min_cosine[static_cast<size_t>(e - 1)]) {
          continue;
        }
        const Eigen::Vector3d in_eye =
            g.rig_from_eye.transpose() * (point ? *point - g.centre : d);
        const std::optional<Eigen::Vector2d> x = ProjectInEye(g, in_eye);
        if (!x || !InsideDisc(g, *x, kBlendMarginPx)) continue;
        const double rho2 = (*x - g.disc_centre).squaredNorm() /
                            (g.disc_radius * g.disc_radius);
        const double w = (1.0 - rho2) * (1.0 - rho2);
        sum += w * SampleBilinear(upright_images[static_cast<size_t>(e - 1)],
                                  static_cast<float>(x->x()),
                                  static_cast<float>(x->y()));
        weights += w;
      }
      if (weights > 0.0) out[u] = static_cast<float>(sum / weights);
    }
  });
  // Scale: the kWhitePercentile (LowerQuantile) of the covered pixels reads
  // kWhiteLevel.
  std::vector<double> values;
  for (int v = 0; v < size; v += 2) {
    for (int u = 0; u < size; u += 2) {
      if (owner.at<int16_t>(v, u) > 0)
        values.push_back(blended.at<float>(v, u));
    }
  }
  double scale = 1.0;
  if (!values.empty()) {
    const double white = LowerQuantile(std::move(values), kWhitePercentile);
    if (white > 0.0) scale = kWhiteLevel / white;
  }
  cv::Mat out;
  blended.convertTo(out, CV_8U, scale);
  return out;
}

}  // namespace omma
