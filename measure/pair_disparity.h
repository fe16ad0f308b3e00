// Truth-free comparison of two calibrations of one unit, pair by pair: how
// differently they map a point seen by the first eye of an adjacent pair
// into the second eye (the pair's disparity), and how large that
// difference should be by the calibrations' covariances.
//
// For the pair (a, b) and a distance d: every point of a grid over eye a's
// disc (step grid_step_px, upright pixels inside the disc) is unprojected
// through a calibration's intrinsics of a, placed at distance d along its
// ray (d = infinity: the direction only) and projected into b through that
// calibration's b_from_a and intrinsics of b. The disparity difference of
// calibrations A and B is the per-coordinate RMS over the grid points that
// both put inside b's disc:
//   sqrt(sum |u_b^A - u_b^B|^2 / (2 n)).
// Its predicted sigma is the same RMS of the first-order standard
// deviation of u_b^A - u_b^B when A and B are independent estimates (two
// calibrations from disjoint exposures): Cov = Cov_A + Cov_B, each from the
// joint covariance of eyes a and b (their own 15 x 15 blocks and their
// cross-covariance), by central differences of 1e-3 sigma.
#ifndef OMMA_EVAL_PAIR_DISPARITY_H_
#define OMMA_EVAL_PAIR_DISPARITY_H_

#include <Eigen/Core>
#include <array>
#include <functional>
#include <optional>
#include <vector>

#include "model/calibration.h"

namespace omma {

struct PairDisparityOptions {
  double grid_step_px = 38.0;  // about 80 grid points in a 190 px disc
};

// Where `eye` sees a point of its own frame, when it does: the projection
// must land in the disc and unproject back to the point's direction (to
// 1e-6 rad). Beyond the field the estimated distortion polynomial may fold
// back (k3 is barely determined over 7 degrees), and a point outside the
// field would otherwise seem to land in the disc.
std::optional<Eigen::Vector2d> ProjectInDisc(const Eye& eye,
                                             const Eigen::Vector3d& in_eye);

// The grid points of eye a's disc (upright pixels).
std::vector<Eigen::Vector2d> DiscGrid(const Eye& eye, double step_px);

// Where calibration c maps pixel u of eye a, at distance_mm along its ray
// (infinity: direction only), into eye b; empty when the ray does not
// unproject or the point falls behind b or outside b's disc.
std::optional<Eigen::Vector2d> MapIntoPartner(const Calibration& c, int a,
                                              int b,
                                              const Eigen::Vector2d& pixel,
                                              double distance_mm);

// d u_b / d [theta_a, theta_b] (2 x (dimensions[0] + dimensions[1])) of
// the map of pixel u of eye a at distance_mm along its ray into eye b, with
// b_from_a from the two eyes' poses; theta in each eye's layout
// (model/eye_parameters.h). Central differences of step(side, k) (side 0:
// eye a); a column whose step is not positive stays zero. Empty when a
// stepped map leaves b's disc.
std::optional<Eigen::Matrix2Xd> MappedPixelJacobian(
    const Eye& a, const Eye& b, const Eigen::Vector2d& pixel,
    double distance_mm, const std::array<int, 2>& dimensions,
    const std::function<double(int side, int k)>& step);

struct PairDisparityDifference {
  int first = 0;
  int second = 0;
  double distance_mm = 0.0;
  int points = 0;             // grid points both calibrations map inside b
  double rms_px = 0.0;        // measured difference, per coordinate
  double predicted_px = 0.0;  // its sigma; 0 when no covariance is given
};

// Empty when no grid point maps inside b in both calibrations or the pair
// is not calibrated in either.
std::optional<PairDisparityDifference> ComparePairDisparity(
    const Calibration& a_calibration, const Calibration& b_calibration,
    int first, int second, double distance_mm,
    const PairDisparityOptions& options = {});

// Per-coordinate RMS over the grid of the first-order sigma of the mapped
// pixel under calibration c's covariances of eyes a and b; 0 when c gives
// none.
double PredictedDisparitySigma(const Calibration& c, int first, int second,
                               double distance_mm,
                               const std::vector<Eigen::Vector2d>& grid);

}  // namespace omma

#endif  // OMMA_EVAL_PAIR_DISPARITY_H_
