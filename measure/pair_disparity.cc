#include "measure/pair_disparity.h"

#include <cmath>
#include <limits>

namespace omma {
namespace {

// b_from_a by the rule of measure/triangulation.h: from the rig when the
// calibration holds one, from the pair table otherwise.
std::optional<Pose> PartnerFromEye(const Calibration& c, int a, int b) {
  if (c.extrinsics == ExtrinsicsKind::kRig) return c.unit.EyeBFromEyeA(a, b);
  return c.PairPose(a, b);
}

std::optional<Eigen::Vector2d> Map(const Eye& eye_a, const Eye& eye_b,
                                   const Pose& b_from_a,
                                   const Eigen::Vector2d& pixel,
                                   double distance_mm) {
  const std::optional<Eigen::Vector3d> ray = eye_a.intrinsics.Unproject(pixel);
  if (!ray) return std::nullopt;
  const Eigen::Vector3d direction = ray->normalized();
  const Eigen::Vector3d in_b =
      std::isinf(distance_mm)
          ? Eigen::Vector3d(b_from_a.RotationMatrix() * direction)
          : Eigen::Vector3d(b_from_a * (distance_mm * direction));
  return ProjectInDisc(eye_b, in_b);
}

// The joint covariance of eyes a and b, [theta_a, theta_b] in each eye's
// layout; empty unless c holds both eyes' and their cross-covariance.
std::optional<Eigen::MatrixXd> PairCovariance(const Calibration& c, int a,
                                              int b) {
  const std::optional<EyeUncertainty>& ua = c.eye(a).uncertainty;
  const std::optional<EyeUncertainty>& ub = c.eye(b).uncertainty;
  if (!ua || !ub || !c.ParameterCovariance(a, 0, b, 0)) return std::nullopt;
  const int dimension_a = ua->Layout().dimension();
  const int total = dimension_a + ub->Layout().dimension();
  Eigen::MatrixXd cov(total, total);
  for (int i = 0; i < total; ++i) {
    const int eye_i = i < dimension_a ? a : b;
    const int k_i = i < dimension_a ? i : i - dimension_a;
    for (int j = 0; j < total; ++j) {
      const int eye_j = j < dimension_a ? a : b;
      const int k_j = j < dimension_a ? j : j - dimension_a;
      cov(i, j) = c.ParameterCovariance(eye_i, k_i, eye_j, k_j).value_or(0.0);
    }
  }
  return cov;
}

// The mapped pixel's 2 x 2 covariance under the pair's joint covariance
// `cov` (PairCovariance), with derivatives by central differences of 1e-3
// sigma (see measure/triangulation.h for why local).
std::optional<Eigen::Matrix2d> MappedCovariance(const Calibration& c, int a,
                                                int b,
                                                const Eigen::Vector2d& pixel,
                                                double distance_mm,
                                                const Eigen::MatrixXd& cov) {
  const EyeUncertainty* uncertainty[2] = {&*c.eye(a).uncertainty,
                                          &*c.eye(b).uncertainty};
  const std::optional<Eigen::Matrix2Xd> jacobian = MappedPixelJacobian(
      c.unit.eye(a), c.unit.eye(b), pixel, distance_mm,
      {uncertainty[0]->Layout().dimension(),
       uncertainty[1]->Layout().dimension()},
      [&](int side, int k) { return 1e-3 * uncertainty[side]->Sigma(k); });
  if (!jacobian) return std::nullopt;
  return *jacobian * cov * jacobian->transpose();
}

}  // namespace

std::optional<Eigen::Vector2d> ProjectInDisc(const Eye& eye,
                                             const Eigen::Vector3d& in_eye) {
  constexpr double kRoundTripRad = 1e-6;
  const std::optional<Eigen::Vector2d> pixel = eye.intrinsics.Project(in_eye);
  if (!pixel || !eye.sub_image.ContainsUpright(*pixel)) return std::nullopt;
  const std::optional<Eigen::Vector3d> ray = eye.intrinsics.Unproject(*pixel);
  if (!ray ||
      ray->normalized().cross(in_eye.normalized()).norm() > kRoundTripRad) {
    return std::nullopt;
  }
  return pixel;
}

std::vector<Eigen::Vector2d> DiscGrid(const Eye& eye, double step_px) {
  std::vector<Eigen::Vector2d> grid;
  const Eigen::Vector2d centre = eye.sub_image.UprightCentre();
  const double r = eye.sub_image.radius_px;
  const int n = static_cast<int>(std::floor(r / step_px));
  for (int i = -n; i <= n; ++i) {
    for (int j = -n; j <= n; ++j) {
      const Eigen::Vector2d p = centre + step_px * Eigen::Vector2d(i, j);
      if ((p - centre).norm() < r) grid.push_back(p);
    }
  }
  return grid;
}

std::optional<Eigen::Vector2d> MapIntoPartner(const Calibration& c, int a,
                                              int b,
                                              const Eigen::Vector2d& pixel,
                                              double distance_mm) {
  if (!c.eye(a).calibrated || !c.eye(b).calibrated) return std::nullopt;
  const std::optional<Pose> b_from_a = PartnerFromEye(c, a, b);
  if (!b_from_a) return std::nullopt;
  return Map(c.unit.eye(a), c.unit.eye(b), *b_from_a, pixel, distance_mm);
}

std::optional<Eigen::Matrix2Xd> MappedPixelJacobian(
    const Eye& a, const Eye& b, const Eigen::Vector2d& pixel,
    double distance_mm, const std::array<int, 2>& dimensions,
    const std::function<double(int side, int k)>& step) {
  Eigen::Matrix2Xd jacobian =
      Eigen::Matrix2Xd::Zero(2, dimensions[0] + dimensions[1]);
  for (int side = 0; side < 2; ++side) {
    for (int k = 0; k < dimensions[side]; ++k) {
      const double h = step(side, k);
      if (!(h > 0)) continue;
      Eigen::Vector2d ends[2];
      for (int sign = 0; sign < 2; ++sign) {
        const double s = sign == 0 ? h : -h;
        const Eye moved_a = side == 0 ? StepEyeParameter(a, k, s) : a;
        const Eye moved_b = side == 1 ? StepEyeParameter(b, k, s) : b;
        const Pose b_from_a =
            moved_b.eye_from_rig * moved_a.eye_from_rig.Inverse();
        const std::optional<Eigen::Vector2d> mapped =
            Map(moved_a, moved_b, b_from_a, pixel, distance_mm);
        if (!mapped) return std::nullopt;
        ends[sign] = *mapped;
      }
      jacobian.col(side * dimensions[0] + k) = (ends[0] - ends[1]) / (2 * h);
    }
  }
  return jacobian;
}

double PredictedDisparitySigma(const Calibration& c, int first, int second,
                               double distance_mm,
                               const std::vector<Eigen::Vector2d>& grid) {
  const std::optional<Eigen::MatrixXd> joint = PairCovariance(c, first, second);
  if (!joint) return 0.0;
  double sum = 0.0;
  int n = 0;
  for (const Eigen::Vector2d& p : grid) {
    const std::optional<Eigen::Matrix2d> cov =
        MappedCovariance(c, first, second, p, distance_mm, *joint);
    if (!cov) continue;
    sum += cov->trace();
    ++n;
  }
  return n > 0 ? std::sqrt(sum / (2.0 * n)) : 0.0;
}

std::optional<PairDisparityDifference> ComparePairDisparity(
    const Calibration& a_calibration, const Calibration& b_calibration,
    int first, int second, double distance_mm,
    const PairDisparityOptions& options) {
  const std::vector<Eigen::Vector2d> grid =
      DiscGrid(a_calibration.unit.eye(first), options.grid_step_px);
  std::vector<Eigen::Vector2d> used;
  double sum = 0.0;
  for (const Eigen::Vector2d& p : grid) {
    const std::optional<Eigen::Vector2d> in_a =
        MapIntoPartner(a_calibration, first, second, p, distance_mm);
    const std::optional<Eigen::Vector2d> in_b =
        MapIntoPartner(b_calibration, first, second, p, distance_mm);
    if (!in_a || !in_b) continue;
    sum += (*in_a - *in_b).squaredNorm();
    used.push_back(p);
  }
  if (used.empty()) return std::nullopt;
  PairDisparityDifference d;
  d.first = first;
  d.second = second;
  d.distance_mm = distance_mm;
  d.points = static_cast<int>(used.size());
  d.rms_px = std::sqrt(sum / (2.0 * used.size()));
  const double sa =
      PredictedDisparitySigma(a_calibration, first, second, distance_mm, used);
  const double sb =
      PredictedDisparitySigma(b_calibration, first, second, distance_mm, used);
  d.predicted_px = std::sqrt(sa * sa + sb * sb);
  return d;
}

}  // namespace omma
