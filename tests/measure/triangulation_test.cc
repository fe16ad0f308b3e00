#include "measure/triangulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "measure/measurement_unit.h"
#include "tests/measure/measure_test_util.h"

namespace omma {
namespace {

using testing::PaperDefaultTrueUnit;

// The point at `distance_mm` from eye n2's centre along a direction a
// fraction `towards` of the way from n2's axis to n3's (so that near
// points are seen by both).
Eigen::Vector3d PointBetween(const CameraUnit& unit, int n2, int n3,
                             double towards, double distance_mm) {
  const Pose rig_from_2 = unit.eye(n2).eye_from_rig.Inverse();
  const Pose rig_from_3 = unit.eye(n3).eye_from_rig.Inverse();
  const Eigen::Vector3d a2 = rig_from_2.rotation() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d a3 = rig_from_3.rotation() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d direction =
      ((1.0 - towards) * a2 + towards * a3).normalized();
  return rig_from_2.translation() + distance_mm * direction;
}

// The views of a point in every eye whose disc holds its projection,
// reference eye first, the unit's partners next.
std::vector<PointView> ViewsOf(const CameraUnit& unit, int n2,
                               const Eigen::Vector3d& point, double sigma) {
  std::vector<PointView> views;
  const auto view = [&](int id) -> std::optional<PointView> {
    const Eye& eye = unit.eye(id);
    const std::optional<Eigen::Vector2d> pixel =
        eye.intrinsics.Project(eye.eye_from_rig * point);
    if (!pixel || !eye.sub_image.ContainsUpright(*pixel)) return std::nullopt;
    return PointView{id, *pixel, sigma};
  };
  const std::optional<PointView> reference = view(n2);
  if (!reference) return views;
  views.push_back(*reference);
  const AddressedUnit address = AddressMeasurementUnitInEye(
      unit, n2, unit.eye(n2).sub_image.UprightToRaw(reference->pixel));
  for (int partner : address.Partners()) {
    if (auto v = view(partner)) views.push_back(*v);
  }
  for (const Eye& eye : unit.eyes()) {
    const bool listed =
        std::any_of(views.begin(), views.end(),
                    [&](const PointView& v) { return v.eye == eye.id; });
    if (!listed) {
      if (auto v = view(eye.id)) views.push_back(*v);
    }
  }
  return views;
}

const TriangulationMethod kMethods[] = {TriangulationMethod::kBinocular,
                                        TriangulationMethod::kAveragedBinocular,
                                        TriangulationMethod::kNView};

// Issue 5: with the true calibration and exact centroids every method
// recovers points from 0.1 m to 10 m to 1e-6 relative error.
constexpr double kExactRelativeError = 1e-6;

TEST(TriangulationTest, ExactCentroidsGiveTheTruePointFrom0p1To10m) {
  const CameraUnit truth = PaperDefaultTrueUnit();
  for (const ExtrinsicsKind kind :
       {ExtrinsicsKind::kRig, ExtrinsicsKind::kPairs}) {
    Calibration calibration = CalibrationFromUnit(truth);
    calibration.extrinsics = kind;
    const Triangulator triangulator(calibration);
    for (int n2 : {127, 25, 71}) {
      const int n3 = truth.Layout().Eye(n2).neighbours[0];
      for (double d = 100.0; d <= 10000.0; d *= 1.6) {
        // At 0.1 m two footprints overlap only 4.7-7 deg off n2's axis.
        const Eigen::Vector3d point = PointBetween(truth, n2, n3, 0.8, d);
        const std::vector<PointView> views = ViewsOf(truth, n2, point, 0.1);
        ASSERT_GE(views.size(), 2u) << "eye " << n2 << " at " << d << " mm";
        for (TriangulationMethod method : kMethods) {
          const Point3D p = triangulator.Estimate(method, views);
          EXPECT_LT((p.in_rig - point).norm() / d, kExactRelativeError)
              << MethodName(method) << " eye " << n2 << " at " << d << " mm";
          for (const ViewResidual3D& r : p.residuals) {
            EXPECT_LT(r.residual_px.norm(), 1e-6);
          }
        }
      }
    }
  }
}

TEST(TriangulationTest, OptimalBinocularBeatsTheMidpointInReprojection) {
  const CameraUnit truth = PaperDefaultTrueUnit();
  const Triangulator triangulator(CalibrationFromUnit(truth, "global"));
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.3);
  int better = 0;
  constexpr int kTrials = 50;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Eigen::Vector3d point = PointBetween(truth, 25, 24, 0.5, 1500.0);
    std::vector<PointView> views = ViewsOf(truth, 25, point, 0.3);
    views.resize(2);
    for (PointView& v : views)
      v.pixel += Eigen::Vector2d(noise(rng), noise(rng));
    const Point3D optimal =
        triangulator.Estimate(TriangulationMethod::kBinocular, views);
    // The midpoint of the two undistorted rays, in n2's frame.
    const Pose two_from_one =
        triangulator.EyeFromReference(views[1].eye, views[0].eye).Inverse();
    const Eigen::Vector3d ray0 = truth.eye(views[0].eye)
                                     .intrinsics.Unproject(views[0].pixel)
                                     ->normalized();
    const Eigen::Vector3d ray1 = truth.eye(views[1].eye)
                                     .intrinsics.Unproject(views[1].pixel)
                                     ->normalized();
    const Eigen::Vector3d midpoint =
        RayMidpoint(Eigen::Vector3d::Zero(), ray0, two_from_one.translation(),
                    two_from_one.rotation() * ray1);
    double midpoint_cost = 0.0, optimal_cost = 0.0;
    for (size_t i = 0; i < 2; ++i) {
      const Pose pose =
          triangulator.EyeFromReference(views[i].eye, views[0].eye);
      const Eigen::Vector2d m =
          *truth.eye(views[i].eye).intrinsics.Project(pose * midpoint);
      midpoint_cost += (m - views[i].pixel).squaredNorm();
      optimal_cost += optimal.residuals[i].residual_px.squaredNorm();
    }
    EXPECT_LE(optimal_cost, midpoint_cost + 1e-12);
    better += optimal_cost < midpoint_cost;
    // Both land near each other: the midpoint is a good start.
    EXPECT_LT((optimal.in_reference - midpoint).norm() / 1500.0, 0.05);
  }
  EXPECT_GT(better, kTrials * 9 / 10);
}

// Issue 5: at 3.2 m with noisy centroids, error(n-view) <= error(averaged
// binocular) <= error(single binocular), fixed seed; and the propagated
// covariance predicts the spread (ratio within [0.8, 1.25]).
constexpr int kMonteCarloTrials = 300;
constexpr double kCentroidSigmaPx = 0.1;

TEST(TriangulationTest, MoreEyesGiveSmallerErrorsAt3p2m) {
  const CameraUnit truth = PaperDefaultTrueUnit();
  const Triangulator triangulator(CalibrationFromUnit(truth, "global"));
  for (int n2 : {127, 25, 71}) {
    const Eigen::Vector3d point = PointBetween(
        truth, n2, truth.Layout().Eye(n2).neighbours[0], 0.3, 3200.0);
    const std::vector<PointView> exact =
        ViewsOf(truth, n2, point, kCentroidSigmaPx);
    ASSERT_GE(exact.size(), 4u) << n2;
    // The paper's unit: n2 and its three partners.
    const std::vector<PointView> unit_views(exact.begin(), exact.begin() + 4);
    std::mt19937_64 rng(42 + n2);
    std::normal_distribution<double> noise(0.0, kCentroidSigmaPx);
    double sum2[3] = {0, 0, 0};
    double predicted2[3] = {0, 0, 0};
    for (int trial = 0; trial < kMonteCarloTrials; ++trial) {
      std::vector<PointView> views = unit_views;
      for (PointView& v : views)
        v.pixel += Eigen::Vector2d(noise(rng), noise(rng));
      for (int m = 0; m < 3; ++m) {
        const Point3D p = trial == 0
                              ? triangulator.Triangulate(kMethods[m], views)
                              : triangulator.Estimate(kMethods[m], views);
        sum2[m] += (p.in_rig - point).squaredNorm();
        if (trial == 0) predicted2[m] = p.covariance.trace();
      }
    }
    double rms[3];
    for (int m = 0; m < 3; ++m) rms[m] = std::sqrt(sum2[m] / kMonteCarloTrials);
    EXPECT_LE(rms[2], rms[1]) << "eye " << n2;
    EXPECT_LE(rms[1], rms[0]) << "eye " << n2;
    for (int m = 0; m < 3; ++m) {
      const double ratio = rms[m] / std::sqrt(predicted2[m]);
      EXPECT_GT(ratio, 0.8) << MethodName(kMethods[m]) << " eye " << n2;
      EXPECT_LT(ratio, 1.25) << MethodName(kMethods[m]) << " eye " << n2;
    }
  }
}

// What the calibration holds decides, never its method's name.
TEST(TriangulationTest, PairExtrinsicsAreUsedWhenTheCalibrationHoldsPairs) {
  const CameraUnit truth = PaperDefaultTrueUnit();
  Calibration calibration = CalibrationFromUnit(truth, "any-method");
  calibration.extrinsics = ExtrinsicsKind::kPairs;
  // Move the pair 24-25 away from the rig: the pair, not the rig, counts.
  PairCalibration* pair = nullptr;
  for (PairCalibration& p : calibration.pairs) {
    if (p.first == 24 && p.second == 25) pair = &p;
  }
  ASSERT_NE(pair, nullptr);
  pair->second_from_first =
      Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0)) *
      pair->second_from_first;
  const Triangulator zhang(calibration);
  EXPECT_NEAR((zhang.EyeFromReference(25, 24).translation() -
               pair->second_from_first.translation())
                  .norm(),
              0.0, 1e-12);
  calibration.extrinsics = ExtrinsicsKind::kRig;
  const Triangulator global(calibration);
  EXPECT_NEAR((global.EyeFromReference(25, 24).translation() -
               truth.EyeBFromEyeA(24, 25).translation())
                  .norm(),
              0.0, 1e-9);
}

TEST(TriangulationTest, TooFewOrUncalibratedEyesAreNamed) {
  const CameraUnit truth = PaperDefaultTrueUnit();
  Calibration calibration = CalibrationFromUnit(truth, "global");
  calibration.eyes[24].calibrated = false;  // eye 25
  const Triangulator triangulator(calibration);
  const std::vector<PointView> one = {{127, {190, 190}, 0.1}};
  EXPECT_THROW(triangulator.Estimate(TriangulationMethod::kNView, one),
               std::invalid_argument);
  try {
    triangulator.Estimate(TriangulationMethod::kBinocular,
                          {{24, {190, 190}, 0.1}, {25, {200, 190}, 0.1}});
    FAIL() << "used an uncalibrated eye";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("eye 25"), std::string::npos);
  }
}

}  // namespace
}  // namespace omma
