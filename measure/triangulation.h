// Triangulation of one point seen by several eyes, with any calibration.
//
//  - binocular: the optimal two-view estimate (maximum likelihood under
//    Gaussian pixel noise: the point minimising the reprojection error in
//    both eyes through the full distortion model), started from the
//    midpoint of the two rays;
//  - averaged binocular (the paper, eqs. 5-6): binoculars (n2, n_i) for the
//    partners n1, n3, n4, each in n2's frame, averaged, P = mean(P_i), then
//    mapped to the rig, P' = R' P + T' (rig_from_n2);
//  - n-view: every eye that sees the point, DLT start, then minimising the
//    reprojection error over all of them (bundle-adjusted triangulation with
//    the cameras fixed).
// Relative poses: with a zhang-pairs calibration, a partner adjacent to the
// reference eye uses the pair extrinsics directly, as the paper does, and
// other eyes go through the chained rig; with a global calibration every
// pose comes from the rig (its pairs are derived from it anyway).
#ifndef OMMA_MEASURE_TRIANGULATION_H_
#define OMMA_MEASURE_TRIANGULATION_H_

#include <Eigen/Core>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "model/calibration.h"
#include "model/pose.h"

namespace omma {

// One eye's observation: upright pixel and its one-sigma (per coordinate).
struct PointView {
  int eye = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double sigma_px = 0.1;
};

enum class TriangulationMethod { kBinocular, kAveragedBinocular, kNView };
std::string MethodName(TriangulationMethod method);
// "binocular", "avg-binocular", "nview"; throws std::invalid_argument.
TriangulationMethod ParseTriangulationMethod(const std::string& name);

struct ViewResidual3D {
  int eye = 0;
  Eigen::Vector2d residual_px = Eigen::Vector2d::Zero();  // projected - seen
};

struct Point3D {
  TriangulationMethod method = TriangulationMethod::kNView;
  int reference_eye = 0;  // n2: the frame of in_reference
  std::vector<int> eyes;  // every eye used, reference first
  Eigen::Vector3d in_reference = Eigen::Vector3d::Zero();
  Eigen::Vector3d in_rig = Eigen::Vector3d::Zero();
  double distance_mm = 0.0;  // |in_reference|: from n2's optical centre
  std::vector<ViewResidual3D> residuals;
  std::vector<Eigen::Vector3d> binoculars;  // averaged binocular: each P_i
  // First-order covariances (mm^2, rig frame): from the pixel sigmas, and
  // from the pixel sigmas plus the calibration's covariance where it has
  // one: each eye's joint covariance and the cross-covariances between the
  // eyes used (Calibration::ParameterCovariance; pairs the file does not
  // hold count as uncorrelated). Infinite when the rays stop meeting under
  // the small calibration steps of the linearisation.
  Eigen::Matrix3d covariance_pixels = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  bool calibration_uncertainty_included = false;
};

class Triangulator {
 public:
  explicit Triangulator(const Calibration& calibration);

  // views[0] is the reference eye n2. binocular uses views[0..1];
  // averaged binocular pairs views[0] with each of views[1..]; n-view uses
  // all. Throws std::invalid_argument for too few views, an uncalibrated
  // eye or a missing pair, and std::runtime_error when the rays do not
  // meet in front of the eyes.
  Point3D Triangulate(TriangulationMethod method,
                      const std::vector<PointView>& views) const;
  // The same without covariances (used inside their computation).
  Point3D Estimate(TriangulationMethod method,
                   const std::vector<PointView>& views) const;

  // dP/dtheta (rig frame, mm per unit) of the point a method estimates
  // from `views`, for every eye of the views (in order of first use) with a
  // positive step: theta the 15 parameters of EyeUncertainty, moved by
  // PerturbEyeParameter, by central differences with step(eye, k); the
  // pixels stay fixed. Throws std::runtime_error when a perturbed
  // estimate fails.
  using StepFunction = std::function<double(int eye, int parameter)>;
  // Each eye's derivative has its layout's dimension (EyeParameterLayout).
  std::vector<std::pair<int, Eigen::Matrix3Xd>> PointDerivatives(
      TriangulationMethod method, const std::vector<PointView>& views,
      const StepFunction& step) const;

  // eye_from_reference, by the rule of the file comment.
  Pose EyeFromReference(int eye, int reference) const;
  const Calibration& calibration() const { return calibration_; }

 private:
  Eigen::Vector3d BinocularInReference(const PointView& reference,
                                       const PointView& other) const;
  Eigen::Vector3d RefineInReference(const std::vector<PointView>& views,
                                    const Eigen::Vector3d& start) const;
  Eigen::Matrix3d CalibrationCovariance(TriangulationMethod method,
                                        const std::vector<PointView>& views,
                                        const Eigen::Vector3d& in_rig,
                                        bool* included) const;

  Calibration calibration_;
  bool poses_from_rig_;
};

// {"method", "reference_eye", "eyes", "point_rig_mm", "point_reference_mm",
//  "distance_mm", "sigma_rig_mm" (sqrt of the covariance diagonal),
//  "sigma_pixels_only_mm", "calibration_uncertainty_included",
//  "residuals_px": [{"eye", "dx", "dy"}], "binoculars_reference_mm"}.
nlohmann::json Point3DToJson(const Point3D& point);

// Closest point between two rays (origin, unit direction); the classical
// midpoint method, used as a start and as the reference in tests.
Eigen::Vector3d RayMidpoint(const Eigen::Vector3d& origin_a,
                            const Eigen::Vector3d& direction_a,
                            const Eigen::Vector3d& origin_b,
                            const Eigen::Vector3d& direction_b);

}  // namespace omma

#endif  // OMMA_MEASURE_TRIANGULATION_H_
