#include "eval/calibration_errors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <vector>

#include "model/shell_layout.h"
#include "tests/eval/eval_test_util.h"

namespace omma {
namespace {

// Errors of an exact calibration: round-off of pose products and ratios.
constexpr double kExactTolerance = 1e-9;
// Pixel errors of an exact calibration: Unproject converges to 1e-12 in
// normalised units, fx * 1e-12 ~ 1.6e-9 px for these eyes.
constexpr double kRoundTripTolerancePx = 2e-9;
// The 5 px grid approximates the integral over the disc; for the second
// moment of a 190 px disc its relative error is well below this.
constexpr double kGridRelativeTolerance = 5e-3;

class EvaluateCalibrationTest : public ::testing::Test {
 protected:
  EvaluateCalibrationTest()
      : truth_(testing::SmallTrueUnit()),
        estimate_(testing::PerfectCalibration(truth_)) {}

  CameraUnit truth_;
  Calibration estimate_;
};

TEST(SummarizeTest, MedianAndNearestRankP95) {
  const SummaryStats none = Summarize({});
  EXPECT_EQ(none.count, 0);
  const SummaryStats odd = Summarize({3.0, 1.0, 2.0});
  EXPECT_EQ(odd.count, 3);
  EXPECT_EQ(odd.median, 2.0);
  EXPECT_EQ(odd.p95, 3.0);  // n < 20: the p95 is the max
  EXPECT_EQ(odd.max, 3.0);
  std::vector<double> twenty;
  for (int i = 20; i >= 1; --i) twenty.push_back(i);
  const SummaryStats s20 = Summarize(twenty);
  EXPECT_EQ(s20.median, 10.5);
  EXPECT_EQ(s20.p95, 19.0);  // rank ceil(0.95 * 20) = 19
  EXPECT_EQ(s20.max, 20.0);
  std::vector<double> hundred;
  for (int i = 1; i <= 100; ++i) hundred.push_back(i);
  EXPECT_EQ(Summarize(hundred).p95, 95.0);
  hundred.push_back(101.0);
  EXPECT_EQ(Summarize(hundred).p95, 96.0);  // rank ceil(95.95) = 96
}

TEST(SummarizeTest, LeavesOutNonFiniteValues) {
  const SummaryStats s = Summarize({1.0, NAN, 2.0, INFINITY});
  EXPECT_EQ(s.count, 2);
  EXPECT_EQ(s.max, 2.0);
}

TEST_F(EvaluateCalibrationTest, TruthAsCalibrationHasZeroErrors) {
  const CalibrationErrors r = EvaluateCalibration(truth_, estimate_);
  EXPECT_EQ(r.method, "perfect");
  EXPECT_EQ(r.eyes_total, 19);
  EXPECT_EQ(r.eyes_calibrated, 19);
  EXPECT_EQ(r.pairs_total, 42);  // 9 K^2 + 3 K
  EXPECT_EQ(r.pairs_calibrated, 42);
  EXPECT_EQ(r.loops_total, 24);  // 6 K^2
  EXPECT_EQ(r.loops_closed, 24);
  ASSERT_EQ(r.eyes.size(), 19u);
  for (const EyeError& e : r.eyes) {
    EXPECT_GT(e.grid_points, 4000) << "eye " << e.id;  // pi 38^2 ~ 4536
    EXPECT_EQ(e.grid_points_failed, 0) << "eye " << e.id;
  }
  for (const SummaryStats* s :
       {&r.projection_error_px, &r.fx_relative_error, &r.fy_relative_error,
        &r.principal_point_error_px}) {
    EXPECT_EQ(s->count, 19);
    EXPECT_LT(s->max, kExactTolerance);
  }
  for (const SummaryStats* s :
       {&r.pair_rotation_error_deg, &r.pair_translation_error_mm}) {
    EXPECT_EQ(s->count, 42);
    EXPECT_LT(s->max, kExactTolerance);
  }
  for (const SummaryStats* s :
       {&r.loop_rotation_closure_deg, &r.loop_translation_closure_mm}) {
    EXPECT_EQ(s->count, 24);
    EXPECT_LT(s->max, kExactTolerance);
  }
  for (const SummaryStats* s :
       {&r.pair_disparity_error_2m_px, &r.pair_disparity_error_5m_px,
        &r.pair_disparity_error_10m_px}) {
    EXPECT_EQ(s->count, 42);
    EXPECT_LT(s->max, kExactTolerance);
  }
  for (const PairError& p : r.pairs) {
    for (int k = 0; k < kDisparityDistanceCount; ++k) {
      // Neighbours 7 deg apart with 7 deg half fields share a good part
      // of their discs at these distances.
      EXPECT_GT(p.disparity_points[k], 500)
          << p.first << "-" << p.second << " at " << DisparityDistanceName(k);
    }
  }
  ASSERT_EQ(r.rings.size(), 3u);
  EXPECT_EQ(r.rings[0].eyes_calibrated, 1);
  EXPECT_EQ(r.rings[1].eyes_calibrated, 6);
  EXPECT_EQ(r.rings[2].eyes_calibrated, 12);
}

TEST_F(EvaluateCalibrationTest, ShiftedPrincipalPointMovesEveryPixelByIt) {
  constexpr int kEye = 5;
  estimate_.unit.mutable_eye(kEye).intrinsics.mutable_parameters()[kCx] += 0.5;
  const CalibrationErrors r = EvaluateCalibration(truth_, estimate_);
  const EyeError& e = r.eyes[kEye - 1];
  EXPECT_NEAR(e.projection_error_px, 0.5, kRoundTripTolerancePx);
  EXPECT_NEAR(e.projection_max_px, 0.5, kRoundTripTolerancePx);
  EXPECT_NEAR(e.principal_point_error_px, 0.5, kExactTolerance);
  EXPECT_NEAR(e.cx_error_px, 0.5, kExactTolerance);
  EXPECT_NEAR(e.cy_error_px, 0.0, kExactTolerance);
  EXPECT_NEAR(r.projection_error_px.max, 0.5, kRoundTripTolerancePx);
  EXPECT_LT(r.projection_error_px.median, kRoundTripTolerancePx);
  EXPECT_NEAR(r.principal_point_error_px.max, 0.5, kExactTolerance);
  EXPECT_LT(r.pair_rotation_error_deg.max, kExactTolerance);
}

TEST_F(EvaluateCalibrationTest, ScaledFocalLengthGivesTheAnalyticRms) {
  // u = fx xd + cx, so fx -> 1.001 fx moves pixel u by 0.001 (u - cx). Over
  // a disc of radius r centred at c, mean (u - cx)^2 = r^2 / 4 + (c_u - cx)^2.
  constexpr int kEye = 3;
  constexpr double kScale = 1.001;
  estimate_.unit.mutable_eye(kEye).intrinsics.mutable_parameters()[kFx] *=
      kScale;
  const CalibrationErrors r = EvaluateCalibration(truth_, estimate_);
  const EyeError& e = r.eyes[kEye - 1];
  EXPECT_NEAR(e.fx_relative_error, kScale - 1.0, 1e-12);
  EXPECT_NEAR(e.fy_relative_error, 0.0, 1e-12);
  const Eye& eye = truth_.eye(kEye);
  const double radius = eye.sub_image.radius_px;
  const double offset = eye.sub_image.UprightCentre().x() - eye.intrinsics.cx();
  const double analytic =
      (kScale - 1.0) * std::sqrt(radius * radius / 4.0 + offset * offset);
  EXPECT_NEAR(e.projection_error_px, analytic,
              kGridRelativeTolerance * analytic);
  EXPECT_NEAR(r.fx_relative_error.max, kScale - 1.0, 1e-12);
  EXPECT_NEAR(r.projection_error_px.max, e.projection_error_px, 1e-15);
}

TEST_F(EvaluateCalibrationTest, PerturbedPairGivesItsRotationAndTranslation) {
  constexpr double kAngleDeg = 0.01;
  const ShellLayout layout = truth_.Layout();
  const auto [first, second] = layout.AdjacentPairs()[7];
  PairCalibration* pair = nullptr;
  for (PairCalibration& p : estimate_.pairs) {
    if (p.first == first && p.second == second) pair = &p;
  }
  ASSERT_NE(pair, nullptr);
  const Pose truth = pair->second_from_first;
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
  pair->second_from_first =
      truth * Pose::FromRotationVector(DegToRad(kAngleDeg) * axis,
                                       Eigen::Vector3d::Zero());
  CalibrationErrors r = EvaluateCalibration(truth_, estimate_);
  EXPECT_NEAR(r.pair_rotation_error_deg.max, kAngleDeg, kExactTolerance);
  EXPECT_LT(r.pair_rotation_error_deg.median, kExactTolerance);
  EXPECT_LT(r.pair_translation_error_mm.max, kExactTolerance);
  // Every triangle through the pair closes with exactly that rotation:
  // a right factor of b_from_a, or of c_from_a, survives as is or inverted,
  // one of c_from_b is conjugated.
  int through = 0;
  for (const LoopError& l : r.loops) {
    const std::set<int> eyes = {l.a, l.b, l.c};
    const bool has_pair = eyes.count(first) && eyes.count(second);
    through += has_pair;
    EXPECT_NEAR(l.rotation_closure_deg, has_pair ? kAngleDeg : 0.0,
                kExactTolerance)
        << l.a << " " << l.b << " " << l.c;
  }
  EXPECT_GE(through, 1);

  // 0.1 mm along (0.6, 0, 0.8) in the first eye's frame.
  pair->second_from_first =
      truth * Pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.06, 0, 0.08));
  r = EvaluateCalibration(truth_, estimate_);
  EXPECT_NEAR(r.pair_translation_error_mm.max, 0.1, kExactTolerance);
  EXPECT_LT(r.pair_rotation_error_deg.max, kExactTolerance);
  EXPECT_NEAR(r.loop_translation_closure_mm.max, 0.1, kExactTolerance);
}

// The estimate with eye `id` turned by `rotation_vector` about its own
// optical centre (eye_from_rig -> R * eye_from_rig) and every pair derived
// from that rig, as the global method derives them.
Calibration WithEyeRotated(const Calibration& calibration, int id,
                           const Eigen::Vector3d& rotation_vector) {
  CameraUnit unit = calibration.unit;
  Pose& eye_from_rig = unit.mutable_eye(id).eye_from_rig;
  eye_from_rig =
      Pose::FromRotationVector(rotation_vector, Eigen::Vector3d::Zero()) *
      eye_from_rig;
  Calibration rotated = CalibrationFromUnit(unit, calibration.method);
  rotated.eyes = calibration.eyes;
  return rotated;
}

bool HasEye(const PairError& p, int id) {
  return p.first == id || p.second == id;
}

TEST_F(EvaluateCalibrationTest, RotatedEyeGivesDisparityOfFocalTimesAngle) {
  // A rotation theta of one eye about its y axis moves what it sees, or
  // where its rays go, by fx theta (1 + x^2) px along u: fx theta to
  // within the field's x^2 <= 0.016.
  constexpr int kEye = 6;
  constexpr double kAngleRad = 1e-3;
  constexpr double kFieldCurvature = 0.02;
  const Calibration rotated =
      WithEyeRotated(estimate_, kEye, Eigen::Vector3d(0, kAngleRad, 0));
  const CalibrationErrors r = EvaluateCalibration(truth_, rotated);
  int pairs_of_the_eye = 0;
  for (const PairError& p : r.pairs) {
    const std::string pair =
        std::to_string(p.first) + "-" + std::to_string(p.second);
    if (!HasEye(p, kEye)) {
      for (double e : p.disparity_error_px) EXPECT_LT(e, 1e-9) << pair;
      continue;
    }
    ++pairs_of_the_eye;
    // The shift shows in the second eye, whichever of the two turned.
    const double expected = truth_.eye(p.second).intrinsics.fx() * kAngleRad;
    for (int k = 0; k < kDisparityDistanceCount; ++k) {
      EXPECT_NEAR(p.disparity_error_px[k], expected, kFieldCurvature * expected)
          << pair << " at " << DisparityDistanceName(k);
    }
    EXPECT_NEAR(DegToRad(p.rotation_error_deg), kAngleRad, 1e-12) << pair;
  }
  EXPECT_EQ(pairs_of_the_eye, 6);  // eye 6 of ring 1 has six neighbours
}

TEST_F(EvaluateCalibrationTest, DisparityIsFreeOfThePrincipalPointTradeOff) {
  // cx + delta with the eye turned by -atan(delta / fx) about its y axis
  // keeps every pixel's ray to within fx phi x^2 (0.06 px at the rim for
  // 4 px): what the narrow field cannot tell apart (docs/calibration.md).
  // The pair rotation error calls it 0.15 deg; the disparity error, which
  // judges the rays, sees next to nothing.
  constexpr int kEye = 6;
  constexpr double kShiftPx = 4.0;
  constexpr double kCompensatedDisparityPx = 0.05;
  constexpr double kDistortionSlope = 0.01;
  const double fx = truth_.eye(kEye).intrinsics.fx();
  const double phi = -std::atan(kShiftPx / fx);
  Calibration traded =
      WithEyeRotated(estimate_, kEye, Eigen::Vector3d(0, phi, 0));
  traded.unit.mutable_eye(kEye).intrinsics.mutable_parameters()[kCx] +=
      kShiftPx;
  Calibration shifted = estimate_;
  shifted.unit.mutable_eye(kEye).intrinsics.mutable_parameters()[kCx] +=
      kShiftPx;
  const CalibrationErrors r = EvaluateCalibration(truth_, traded);
  const CalibrationErrors uncompensated = EvaluateCalibration(truth_, shifted);
  for (size_t i = 0; i < r.pairs.size(); ++i) {
    const PairError& p = r.pairs[i];
    if (!HasEye(p, kEye)) continue;
    const std::string pair =
        std::to_string(p.first) + "-" + std::to_string(p.second);
    EXPECT_NEAR(p.rotation_error_deg, RadToDeg(std::abs(phi)), 1e-9) << pair;
    EXPECT_LT(p.disparity_error_px[2], kCompensatedDisparityPx) << pair;
    // Uncompensated, the shift reaches the second eye scaled by its focal
    // length over the first's (small.json: 1 % spread), to within the
    // distortion's slope over the field.
    const double scale = truth_.eye(p.second).intrinsics.fx() /
                         truth_.eye(p.first).intrinsics.fx();
    EXPECT_NEAR(uncompensated.pairs[i].disparity_error_px[2],
                kShiftPx * (p.first == kEye ? scale : 1.0),
                kDistortionSlope * kShiftPx)
        << pair;
  }
  EXPECT_NEAR(r.eyes[kEye - 1].principal_point_error_px, kShiftPx, 1e-12);
  EXPECT_LT(r.pair_disparity_error_10m_px.max, kCompensatedDisparityPx);
}

TEST_F(EvaluateCalibrationTest, DisparityNeedsBothEyesCalibrated) {
  constexpr int kFailedEye = 7;
  estimate_.eyes[kFailedEye - 1].calibrated = false;
  const CalibrationErrors r = EvaluateCalibration(truth_, estimate_);
  int without = 0;
  for (const PairError& p : r.pairs) {
    EXPECT_TRUE(p.calibrated);
    if (!HasEye(p, kFailedEye)) continue;
    ++without;
    for (double e : p.disparity_error_px) EXPECT_TRUE(std::isnan(e));
  }
  EXPECT_GE(without, 3);
  EXPECT_EQ(r.pair_disparity_error_5m_px.count, 42 - without);
  EXPECT_EQ(r.pair_rotation_error_deg.count, 42);
}

TEST_F(EvaluateCalibrationTest, UncalibratedEyesAndPairsAreSkippedButCounted) {
  constexpr int kFailedEye = 7;
  estimate_.eyes[kFailedEye - 1].calibrated = false;
  estimate_.eyes[kFailedEye - 1].failure = "too few views";
  // Whatever an uncalibrated eye holds must not reach the statistics.
  estimate_.unit.mutable_eye(kFailedEye).intrinsics.mutable_parameters()[kFx] =
      1.0;
  const PairCalibration failed = estimate_.pairs[3];
  estimate_.pairs[3].calibrated = false;
  estimate_.pairs[3].second_from_first = Pose::FromRotationVector(
      Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(50, 0, 0));
  const PairCalibration missing = estimate_.pairs[10];
  estimate_.pairs.erase(estimate_.pairs.begin() + 10);

  const CalibrationErrors r = EvaluateCalibration(truth_, estimate_);
  EXPECT_EQ(r.eyes_total, 19);
  EXPECT_EQ(r.eyes_calibrated, 18);
  EXPECT_EQ(r.projection_error_px.count, 18);
  EXPECT_EQ(r.fx_relative_error.count, 18);
  EXPECT_LT(r.projection_error_px.max, kRoundTripTolerancePx);
  EXPECT_FALSE(r.eyes[kFailedEye - 1].calibrated);
  EXPECT_EQ(r.rings[truth_.eye(kFailedEye).ring].eyes_calibrated,
            truth_.eye(kFailedEye).ring == 1 ? 5 : 11);

  EXPECT_EQ(r.pairs_total, 42);
  EXPECT_EQ(r.pairs_calibrated, 40);
  EXPECT_EQ(r.pair_rotation_error_deg.count, 40);
  EXPECT_LT(r.pair_rotation_error_deg.max, kExactTolerance);
  int open_triangles = 0;
  for (const auto& t : truth_.Layout().Triangles()) {
    const std::set<int> eyes(t.begin(), t.end());
    open_triangles += (eyes.count(failed.first) && eyes.count(failed.second)) ||
                      (eyes.count(missing.first) && eyes.count(missing.second));
  }
  EXPECT_GE(open_triangles, 2);
  EXPECT_EQ(r.loops_total, 24);
  EXPECT_EQ(r.loops_closed, 24 - open_triangles);
  EXPECT_EQ(r.loop_rotation_closure_deg.count, 24 - open_triangles);
}

TEST_F(EvaluateCalibrationTest, ReprojectionRmsIsCornerWeightedPerRing) {
  // Ring 1 alternates (0.2 px, 100 corners) and (0.4 px, 300 corners):
  // sqrt((0.04 * 100 + 0.16 * 300) / 400) = sqrt(0.13) each two eyes.
  for (EyeCalibration& e : estimate_.eyes) {
    const int ring = truth_.eye(e.id).ring;
    if (ring == 1) {
      const bool odd = e.id % 2 == 1;
      e.rms_px = odd ? 0.2 : 0.4;
      e.corners_used = odd ? 100 : 300;
    } else {
      e.rms_px = 0.1 * (ring + 1);
      e.corners_used = 50 + e.id;
    }
  }
  const CalibrationErrors r = EvaluateCalibration(truth_, estimate_);
  EXPECT_NEAR(r.rings[0].rms_px, 0.1, 1e-12);
  EXPECT_NEAR(r.rings[1].rms_px, std::sqrt(0.13), 1e-12);
  EXPECT_NEAR(r.rings[2].rms_px, 0.3, 1e-12);
  EXPECT_EQ(r.rings[1].corners, 1200);
  EXPECT_NEAR(r.reprojection_rms_px, estimate_.ReprojectionRms(), 1e-12);
}

TEST_F(EvaluateCalibrationTest, PositionErrorIsTheMoveOfTheEyeCentre) {
  EXPECT_EQ(EvaluateCalibration(truth_, estimate_).position_error_mm.count, 19);
  EXPECT_LT(EvaluateCalibration(truth_, estimate_).position_error_mm.max,
            kExactTolerance);
  // Moving the eye's origin by d in the rig: eye_from_rig * (x -> x - d).
  constexpr int kEye = 4;
  const Eigen::Vector3d d(0.3, -0.4, 0.0);
  Pose& eye_from_rig = estimate_.unit.mutable_eye(kEye).eye_from_rig;
  eye_from_rig = eye_from_rig * Pose(Eigen::Matrix3d::Identity(), -d);
  // A rotation about the centre leaves it in place.
  Pose& other = estimate_.unit.mutable_eye(kEye + 1).eye_from_rig;
  const Eigen::Vector3d centre = other.InverseTranslation();
  other = Pose::FromRotationVector(Eigen::Vector3d(0, 0.01, 0),
                                   Eigen::Vector3d::Zero()) *
          other;
  ASSERT_LT((other.InverseTranslation() - centre).norm(), kExactTolerance);

  const CalibrationErrors r = EvaluateCalibration(truth_, estimate_);
  const EyeError& e = r.eyes[kEye - 1];
  EXPECT_NEAR(e.position_error_mm, 0.5, kExactTolerance);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(e.position_delta_mm[i], d[i], kExactTolerance) << i;
  }
  EXPECT_LT(r.eyes[kEye].position_error_mm, kExactTolerance);
  EXPECT_EQ(r.position_error_mm.count, 19);
  EXPECT_NEAR(r.position_error_mm.max, 0.5, kExactTolerance);
  EXPECT_LT(r.position_error_mm.median, kExactTolerance);
  // No intrinsic error comes from a pose.
  EXPECT_LT(r.projection_error_px.max, kRoundTripTolerancePx);
}

TEST_F(EvaluateCalibrationTest, EyesTheRigDidNotReachHaveNoPositionError) {
  constexpr int kUnreached = 9;
  estimate_.rig_frame.eyes_without_pose = {kUnreached};
  estimate_.unit.mutable_eye(kUnreached).eye_from_rig = Pose::Identity();
  const CalibrationErrors r = EvaluateCalibration(truth_, estimate_);
  EXPECT_TRUE(r.eyes[kUnreached - 1].calibrated);
  EXPECT_TRUE(std::isnan(r.eyes[kUnreached - 1].position_error_mm));
  EXPECT_EQ(r.position_error_mm.count, 18);
  EXPECT_LT(r.position_error_mm.max, kExactTolerance);
  // The intrinsics of such an eye are still judged.
  EXPECT_EQ(r.projection_error_px.count, 19);
}

TEST_F(EvaluateCalibrationTest, RejectsACalibrationOfAnotherLayout) {
  ShellConfig shell = truth_.shell();
  shell.rings = 1;
  const CameraUnit other =
      CameraUnit::Nominal(shell, truth_.sensor(), /*focal_px=*/1550.0);
  EXPECT_THROW(EvaluateCalibration(other, estimate_), std::invalid_argument);
  EvaluationOptions options;
  options.grid_step_px = 0.0;
  EXPECT_THROW(EvaluateCalibration(truth_, estimate_, options),
               std::invalid_argument);
}

}  // namespace
}  // namespace omma
