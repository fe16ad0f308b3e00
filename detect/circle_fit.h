// Robust geometric circle fit to edge points (sub-image disc boundaries).
//
// Model: a circle (c, r); the residual of point p_i is the geometric
// distance e_i = |p_i - c| - r. The fit is
//   1. consensus: circles through a deterministic set of point triples
//      (points i, i + n/3, i + 2n/3 in their given order, which for edge
//      points cast by rays is angular order), or, with the radius fixed,
//      through point pairs (i, i + n/4); each scored by the truncated
//      squared residual sum sum_i min(e_i^2, t^2) (MSAC, t = inlier_px),
//      where a point outside the circle by more than t costs
//      outside_cost t^2 instead: edges found as the outermost lit point of
//      a ray can lie inside the true rim (a board edge near it) but not
//      outside, so a candidate with points beyond it is unlikely;
//   2. refinement: Gauss-Newton least squares of sum e_i^2 over the
//      inliers |e_i| <= t of the best candidate, inliers re-selected after
//      each solve until they no longer change;
//   3. the band narrows to t' = 3 sigma, sigma = 1.4826 MAD of the inlier
//      residuals, t' >= 0.25 px (or t if smaller), and step 2 repeats
//      within t' (kept only if enough inliers remain): points biased by
//      less than t but more than the edge noise (a board edge next to the
//      rim) drop out.
// No random sampling, so the same points always give the same circle.
#ifndef OMMA_DETECT_CIRCLE_FIT_H_
#define OMMA_DETECT_CIRCLE_FIT_H_

#include <Eigen/Core>
#include <vector>

namespace omma {

struct Circle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
};

struct CircleFitOptions {
  double inlier_px = 1.0;     // t
  int min_inliers = 3;        // at least 3 (2 with the radius fixed)
  double outside_cost = 1.0;  // >= 1; 1 = symmetric MSAC
};

struct CircleFit {
  bool ok = false;  // a circle with at least the minimum inlier count
  Circle circle;
  std::vector<bool> inlier;  // per input point
  int inliers = 0;
  double rms_px = 0.0;  // RMS of the inliers' geometric residuals
  // One-sigma uncertainty from the least-squares covariance
  // rms^2 (J^T J)^-1 (zero for the radius when it was held fixed).
  Eigen::Vector2d centre_sigma_px = Eigen::Vector2d::Zero();
  double radius_sigma_px = 0.0;
  // The largest angle (radians) between angularly consecutive inliers seen
  // from the centre: 2 pi minus the arc the inliers cover. A full circle of
  // n evenly spread inliers gives 2 pi / n.
  double largest_gap_rad = 0.0;
};

// Centre and radius free.
CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points,
                    const CircleFitOptions& options);

// Radius held at `radius`; of the two circles through a pair of points the
// one whose centre is nearer `centre_guess` is taken.
CircleFit FitCircleOfRadius(const std::vector<Eigen::Vector2d>& points,
                            double radius, const Eigen::Vector2d& centre_guess,
                            const CircleFitOptions& options);

}  // namespace omma

#endif  // OMMA_DETECT_CIRCLE_FIT_H_
