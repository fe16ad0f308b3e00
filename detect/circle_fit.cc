#include "detect/circle_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>

#include "model/statistics.h"

namespace omma {
namespace {

// About this many consensus candidates per fit, spread over the points.
constexpr int kCandidates = 64;
constexpr int kMaxRefinements = 6;
constexpr int kGaussNewtonIterations = 10;
constexpr double kGaussNewtonStepPx = 1e-9;
constexpr double kNarrowBandSigmas = 3.0;
constexpr double kMinNarrowBandPx = 0.25;

// The circle through three points, or none when they are (nearly)
// collinear: the centre solves 2 (b - a) . c = |b|^2 - |a|^2 and likewise
// for (c - a).
std::optional<Circle> CircleThrough(const Eigen::Vector2d& a,
                                    const Eigen::Vector2d& b,
                                    const Eigen::Vector2d& c) {
  Eigen::Matrix2d m;
  m.row(0) = 2.0 * (b - a).transpose();
  m.row(1) = 2.0 * (c - a).transpose();
  const double det = m.determinant();
  const double scale = (b - a).squaredNorm() + (c - a).squaredNorm();
  if (std::abs(det) < 1e-9 * scale) return std::nullopt;
  const Eigen::Vector2d rhs(b.squaredNorm() - a.squaredNorm(),
                            c.squaredNorm() - a.squaredNorm());
  Circle circle;
  circle.centre = m.inverse() * rhs;
  circle.radius = (a - circle.centre).norm();
  return circle;
}

// Of the two circles of radius r through a and b, the one whose centre is
// nearer the guess; none when the points are more than 2 r apart.
std::optional<Circle> CircleOfRadiusThrough(const Eigen::Vector2d& a,
                                            const Eigen::Vector2d& b, double r,
                                            const Eigen::Vector2d& guess) {
  const Eigen::Vector2d half_chord = 0.5 * (b - a);
  const double half = half_chord.norm();
  if (half <= 0.0 || half > r) return std::nullopt;
  const Eigen::Vector2d middle = a + half_chord;
  const Eigen::Vector2d normal =
      Eigen::Vector2d(-half_chord.y(), half_chord.x()) / half;
  const double height = std::sqrt(r * r - half * half);
  const Eigen::Vector2d first = middle + height * normal;
  const Eigen::Vector2d second = middle - height * normal;
  Circle circle;
  circle.radius = r;
  circle.centre =
      (first - guess).squaredNorm() <= (second - guess).squaredNorm() ? first
                                                                      : second;
  return circle;
}

double Residual(const Circle& circle, const Eigen::Vector2d& p) {
  return (p - circle.centre).norm() - circle.radius;
}

double TruncatedCost(const Circle& circle,
                     const std::vector<Eigen::Vector2d>& points, double t,
                     double outside_cost) {
  double cost = 0.0;
  for (const Eigen::Vector2d& p : points) {
    const double e = Residual(circle, p);
    cost += e > t ? outside_cost * t * t : std::min(e * e, t * t);
  }
  return cost;
}

std::vector<bool> Inliers(const Circle& circle,
                          const std::vector<Eigen::Vector2d>& points,
                          double t) {
  std::vector<bool> inlier(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    inlier[i] = std::abs(Residual(circle, points[i])) <= t;
  }
  return inlier;
}

// Gauss-Newton on sum e_i^2 over the inliers; parameters (cx, cy[, r]),
// de_i/dc = -(p_i - c) / |p_i - c|, de_i/dr = -1. Returns J^T J at the
// solution for the covariance.
template <int kParams>
Eigen::Matrix<double, kParams, kParams> GaussNewton(
    const std::vector<Eigen::Vector2d>& points, const std::vector<bool>& inlier,
    Circle* circle) {
  using Matrix = Eigen::Matrix<double, kParams, kParams>;
  using Vector = Eigen::Matrix<double, kParams, 1>;
  Matrix normal = Matrix::Zero();
  for (int iteration = 0; iteration < kGaussNewtonIterations; ++iteration) {
    normal.setZero();
    Vector gradient = Vector::Zero();
    for (size_t i = 0; i < points.size(); ++i) {
      if (!inlier[i]) continue;
      const Eigen::Vector2d d = points[i] - circle->centre;
      const double distance = d.norm();
      if (distance <= 0.0) continue;
      Vector jacobian;
      jacobian.template head<2>() = -d / distance;
      if (kParams == 3) jacobian(kParams - 1) = -1.0;
      const double residual = distance - circle->radius;
      normal += jacobian * jacobian.transpose();
      gradient += jacobian * residual;
    }
    const Vector step = normal.ldlt().solve(-gradient);
    if (!step.allFinite()) break;
    circle->centre += step.template head<2>();
    if (kParams == 3) circle->radius += step(kParams - 1);
    if (step.norm() < kGaussNewtonStepPx) break;
  }
  return normal;
}

// Gauss-Newton and inlier re-selection within band t until the inliers no
// longer change; false when fewer than min_inliers remain.
template <int kParams>
bool RefineInBand(const std::vector<Eigen::Vector2d>& points, double t,
                  int min_inliers, Circle* circle, std::vector<bool>* inlier,
                  Eigen::Matrix<double, kParams, kParams>* normal) {
  *inlier = Inliers(*circle, points, t);
  for (int round = 0; round < kMaxRefinements; ++round) {
    if (std::count(inlier->begin(), inlier->end(), true) < min_inliers) {
      return false;
    }
    *normal = GaussNewton<kParams>(points, *inlier, circle);
    std::vector<bool> next = Inliers(*circle, points, t);
    if (next == *inlier) break;
    *inlier = std::move(next);
  }
  return std::count(inlier->begin(), inlier->end(), true) >= min_inliers &&
         circle->radius > 0.0;
}

// 1.4826 x the upper median |residual| of the inliers (their MAD about 0).
double RobustSigma(const Circle& circle,
                   const std::vector<Eigen::Vector2d>& points,
                   const std::vector<bool>& inlier) {
  std::vector<double> residuals;
  for (size_t i = 0; i < points.size(); ++i) {
    if (inlier[i]) residuals.push_back(Residual(circle, points[i]));
  }
  return UpperMadSigmaAboutZero(residuals);
}

// Steps 2 and 3 of the header.
template <int kParams>
CircleFit Refine(const std::vector<Eigen::Vector2d>& points, Circle circle,
                 double t, int min_inliers) {
  CircleFit fit;
  std::vector<bool> inlier;
  Eigen::Matrix<double, kParams, kParams> normal;
  if (!RefineInBand<kParams>(points, t, min_inliers, &circle, &inlier,
                             &normal)) {
    return fit;
  }
  const double narrow =
      std::clamp(kNarrowBandSigmas * RobustSigma(circle, points, inlier),
                 std::min(kMinNarrowBandPx, t), t);
  if (narrow < t) {
    Circle narrowed = circle;
    std::vector<bool> narrowed_inlier;
    Eigen::Matrix<double, kParams, kParams> narrowed_normal;
    if (RefineInBand<kParams>(points, narrow, min_inliers, &narrowed,
                              &narrowed_inlier, &narrowed_normal)) {
      circle = narrowed;
      inlier = std::move(narrowed_inlier);
      normal = narrowed_normal;
    }
  }
  fit.inliers =
      static_cast<int>(std::count(inlier.begin(), inlier.end(), true));

  double squares = 0.0;
  std::vector<double> angles;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!inlier[i]) continue;
    squares += std::pow(Residual(circle, points[i]), 2);
    const Eigen::Vector2d d = points[i] - circle.centre;
    angles.push_back(std::atan2(d.y(), d.x()));
  }
  std::sort(angles.begin(), angles.end());
  double gap = angles.front() + 2.0 * M_PI - angles.back();
  for (size_t i = 1; i < angles.size(); ++i) {
    gap = std::max(gap, angles[i] - angles[i - 1]);
  }
  fit.ok = true;
  fit.circle = circle;
  fit.inlier = std::move(inlier);
  fit.rms_px = std::sqrt(squares / fit.inliers);
  fit.largest_gap_rad = gap;
  const Eigen::Matrix<double, kParams, kParams> covariance =
      fit.rms_px * fit.rms_px * normal.inverse();
  fit.centre_sigma_px = covariance.diagonal().template head<2>().cwiseSqrt();
  if (kParams == 3) fit.radius_sigma_px = std::sqrt(covariance(2, 2));
  return fit;
}

int CandidateStride(size_t n) {
  return std::max(1, static_cast<int>(n) / kCandidates);
}

// The candidate circle of lowest truncated cost: candidate(i) proposes one
// from point i and points spread around the list (every
// CandidateStride-th i).
template <typename CandidateFn>
std::optional<Circle> BestCandidate(const std::vector<Eigen::Vector2d>& points,
                                    const CircleFitOptions& options,
                                    const CandidateFn& candidate_at) {
  std::optional<Circle> best;
  double best_cost = 0.0;
  const int n = static_cast<int>(points.size());
  for (int i = 0; i < n; i += CandidateStride(points.size())) {
    const std::optional<Circle> candidate = candidate_at(i);
    if (!candidate) continue;
    const double cost = TruncatedCost(*candidate, points, options.inlier_px,
                                      options.outside_cost);
    if (!best || cost < best_cost) {
      best = candidate;
      best_cost = cost;
    }
  }
  return best;
}

}  // namespace

CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points,
                    const CircleFitOptions& options) {
  const int n = static_cast<int>(points.size());
  const int min_inliers = std::max(3, options.min_inliers);
  if (n < min_inliers) return {};
  const std::optional<Circle> best = BestCandidate(points, options, [&](int i) {
    return CircleThrough(points[i], points[(i + n / 3) % n],
                         points[(i + 2 * n / 3) % n]);
  });
  if (!best) return {};
  return Refine<3>(points, *best, options.inlier_px, min_inliers);
}

CircleFit FitCircleOfRadius(const std::vector<Eigen::Vector2d>& points,
                            double radius, const Eigen::Vector2d& centre_guess,
                            const CircleFitOptions& options) {
  const int n = static_cast<int>(points.size());
  const int min_inliers = std::max(2, options.min_inliers);
  if (n < min_inliers) return {};
  const std::optional<Circle> best = BestCandidate(points, options, [&](int i) {
    return CircleOfRadiusThrough(
        points[i], points[(i + std::max(1, n / 4)) % n], radius, centre_guess);
  });
  if (!best) return {};
  return Refine<2>(points, *best, options.inlier_px, min_inliers);
}

}  // namespace omma
