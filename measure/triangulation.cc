#include "measure/triangulation.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "model/eye_parameters.h"

namespace omma {
namespace {

constexpr int kMaxIterations = 100;

// Whitened reprojection residuals of P (in the reference frame) in every
// view; false when P is behind an eye.
bool Residuals(const Calibration& calibration,
               const std::vector<Pose>& eye_from_reference,
               const std::vector<PointView>& views, const Eigen::Vector3d& p,
               Eigen::VectorXd* r) {
  r->resize(2 * views.size());
  for (size_t i = 0; i < views.size(); ++i) {
    const std::optional<Eigen::Vector2d> pixel =
        calibration.unit.eye(views[i].eye)
            .intrinsics.Project(eye_from_reference[i] * p);
    if (!pixel) return false;
    r->segment<2>(2 * i) = (*pixel - views[i].pixel) / views[i].sigma_px;
  }
  return true;
}

}  // namespace

std::string MethodName(TriangulationMethod method) {
  switch (method) {
    case TriangulationMethod::kBinocular:
      return "binocular";
    case TriangulationMethod::kAveragedBinocular:
      return "avg-binocular";
    case TriangulationMethod::kNView:
      return "nview";
  }
  return "?";
}

TriangulationMethod ParseTriangulationMethod(const std::string& name) {
  if (name == "binocular") return TriangulationMethod::kBinocular;
  if (name == "avg-binocular") return TriangulationMethod::kAveragedBinocular;
  if (name == "nview") return TriangulationMethod::kNView;
  throw std::invalid_argument(
      "expected binocular, avg-binocular or nview, got \"" + name + "\"");
}

nlohmann::json Point3DToJson(const Point3D& p) {
  const auto vec = [](const Eigen::Vector3d& v) {
    return nlohmann::json::array({v.x(), v.y(), v.z()});
  };
  const auto sigma = [&](const Eigen::Matrix3d& c) {
    return vec(c.diagonal().cwiseMax(0.0).cwiseSqrt());
  };
  nlohmann::json residuals = nlohmann::json::array();
  for (const ViewResidual3D& r : p.residuals) {
    residuals.push_back(
        {{"eye", r.eye}, {"dx", r.residual_px.x()}, {"dy", r.residual_px.y()}});
  }
  nlohmann::json binoculars = nlohmann::json::array();
  for (const Eigen::Vector3d& b : p.binoculars) binoculars.push_back(vec(b));
  return {
      {"method", MethodName(p.method)},
      {"reference_eye", p.reference_eye},
      {"eyes", p.eyes},
      {"point_rig_mm", vec(p.in_rig)},
      {"point_reference_mm", vec(p.in_reference)},
      {"distance_mm", p.distance_mm},
      {"sigma_rig_mm", sigma(p.covariance)},
      {"sigma_pixels_only_mm", sigma(p.covariance_pixels)},
      {"calibration_uncertainty_included", p.calibration_uncertainty_included},
      {"residuals_px", residuals},
      {"binoculars_reference_mm", binoculars}};
}

Eigen::Vector3d RayMidpoint(const Eigen::Vector3d& origin_a,
                            const Eigen::Vector3d& direction_a,
                            const Eigen::Vector3d& origin_b,
                            const Eigen::Vector3d& direction_b) {
  // Minimise |(oa + s da) - (ob + t db)|^2 over s, t.
  const Eigen::Vector3d w = origin_a - origin_b;
  const double b = direction_a.dot(direction_b);
  const double d = direction_a.dot(w);
  const double e = direction_b.dot(w);
  const double denominator = 1.0 - b * b;
  if (denominator < 1e-18) {
    throw std::runtime_error("the two rays are parallel: no triangulation");
  }
  const double s = (b * e - d) / denominator;
  const double t = (e - b * d) / denominator;
  return 0.5 * ((origin_a + s * direction_a) + (origin_b + t * direction_b));
}

Triangulator::Triangulator(const Calibration& calibration)
    : calibration_(calibration),
      poses_from_rig_(calibration.extrinsics == ExtrinsicsKind::kRig) {}

Pose Triangulator::EyeFromReference(int eye, int reference) const {
  for (int id : {eye, reference}) {
    if (id < 1 || id > calibration_.unit.EyeCount() ||
        !calibration_.eye(id).calibrated) {
      throw std::invalid_argument("eye " + std::to_string(id) +
                                  " is not calibrated");
    }
  }
  if (eye == reference) return Pose::Identity();
  if (!poses_from_rig_ &&
      calibration_.unit.Layout().AreAdjacent(eye, reference)) {
    const std::optional<Pose> pair = calibration_.PairPose(reference, eye);
    if (!pair) {
      throw std::invalid_argument("pair " + std::to_string(reference) + "-" +
                                  std::to_string(eye) + " is not calibrated");
    }
    return *pair;
  }
  return calibration_.unit.EyeBFromEyeA(reference, eye);
}

Eigen::Vector3d Triangulator::RefineInReference(
    const std::vector<PointView>& views, const Eigen::Vector3d& start) const {
  std::vector<Pose> poses;
  for (const PointView& v : views) {
    poses.push_back(EyeFromReference(v.eye, views[0].eye));
  }
  Eigen::Vector3d p = start;
  Eigen::VectorXd r, rp, rm;
  if (!Residuals(calibration_, poses, views, p, &r)) {
    throw std::runtime_error("the start point is behind an eye");
  }
  double cost = r.squaredNorm();
  double lambda = 1e-4;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    // Central differences; the minimum does not depend on their accuracy.
    Eigen::MatrixXd jacobian(r.size(), 3);
    const double h = 1e-6 * std::max(1.0, p.norm());
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d step = Eigen::Vector3d::Zero();
      step[k] = h;
      if (!Residuals(calibration_, poses, views, p + step, &rp) ||
          !Residuals(calibration_, poses, views, p - step, &rm)) {
        throw std::runtime_error("the point is at the edge of an eye's view");
      }
      jacobian.col(k) = (rp - rm) / (2 * h);
    }
    const Eigen::Matrix3d h_matrix = jacobian.transpose() * jacobian;
    const Eigen::Vector3d gradient = jacobian.transpose() * r;
    bool improved = false;
    for (int attempt = 0; attempt < 20 && !improved; ++attempt) {
      Eigen::Matrix3d damped = h_matrix;
      damped.diagonal() *= 1.0 + lambda;
      const Eigen::Vector3d dx = damped.ldlt().solve(-gradient);
      const Eigen::Vector3d candidate = p + dx;
      if (Residuals(calibration_, poses, views, candidate, &rp) &&
          rp.squaredNorm() <= cost) {
        const bool converged = dx.norm() <= 1e-13 * p.norm();
        p = candidate;
        r = rp;
        cost = rp.squaredNorm();
        lambda = std::max(1e-12, lambda * 0.1);
        improved = true;
        if (converged) return p;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) return p;  // no descent left: at the minimum
  }
  return p;
}

Eigen::Vector3d Triangulator::BinocularInReference(
    const PointView& reference, const PointView& other) const {
  const Pose reference_from_other =
      EyeFromReference(other.eye, reference.eye).Inverse();
  const auto ray = [&](const PointView& v) {
    const std::optional<Eigen::Vector3d> r =
        calibration_.unit.eye(v.eye).intrinsics.Unproject(v.pixel);
    if (!r) {
      throw std::runtime_error("eye " + std::to_string(v.eye) +
                               ": the pixel cannot be undistorted");
    }
    return r->normalized();
  };
  const Eigen::Vector3d start =
      RayMidpoint(Eigen::Vector3d::Zero(), ray(reference),
                  reference_from_other.translation(),
                  reference_from_other.rotation() * ray(other));
  if (start.z() <= 0) {
    throw std::runtime_error("eyes " + std::to_string(reference.eye) + " and " +
                             std::to_string(other.eye) +
                             ": the rays meet behind the eyes");
  }
  return RefineInReference({reference, other}, start);
}

Point3D Triangulator::Estimate(TriangulationMethod method,
                               const std::vector<PointView>& views) const {
  if (views.size() < 2) {
    throw std::invalid_argument("triangulation needs at least two eyes, got " +
                                std::to_string(views.size()));
  }
  Point3D out;
  out.method = method;
  out.reference_eye = views[0].eye;
  switch (method) {
    case TriangulationMethod::kBinocular:
      out.in_reference = BinocularInReference(views[0], views[1]);
      out.eyes = {views[0].eye, views[1].eye};
      break;
    case TriangulationMethod::kAveragedBinocular: {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      out.eyes = {views[0].eye};
      for (size_t i = 1; i < views.size(); ++i) {
        out.binoculars.push_back(BinocularInReference(views[0], views[i]));
        sum += out.binoculars.back();
        out.eyes.push_back(views[i].eye);
      }
      out.in_reference = sum / static_cast<double>(out.binoculars.size());
      break;
    }
    case TriangulationMethod::kNView: {
      // DLT on the unit rays: for the ray d = (dx, dy, dz) ~ [R | t] X,
      // the rows dx r3 - dz r1 and dy r3 - dz r2 of each view.
      Eigen::MatrixXd a(2 * views.size(), 4);
      for (size_t i = 0; i < views.size(); ++i) {
        const std::optional<Eigen::Vector3d> ray =
            calibration_.unit.eye(views[i].eye)
                .intrinsics.Unproject(views[i].pixel);
        if (!ray) {
          throw std::runtime_error("eye " + std::to_string(views[i].eye) +
                                   ": the pixel cannot be undistorted");
        }
        const Pose pose = EyeFromReference(views[i].eye, views[0].eye);
        Eigen::Matrix<double, 3, 4> projection;
        projection << pose.RotationMatrix(), pose.translation();
        a.row(2 * i) =
            ray->x() * projection.row(2) - ray->z() * projection.row(0);
        a.row(2 * i + 1) =
            ray->y() * projection.row(2) - ray->z() * projection.row(1);
        out.eyes.push_back(views[i].eye);
      }
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
      const Eigen::Vector4d x = svd.matrixV().col(3);
      if (std::abs(x[3]) < 1e-15) {
        throw std::runtime_error("the point is at infinity for these eyes");
      }
      Eigen::Vector3d start = x.head<3>() / x[3];
      if (start.z() <= 0) {
        throw std::runtime_error("the rays meet behind the eyes");
      }
      out.in_reference = RefineInReference(views, start);
      break;
    }
  }
  out.in_rig = calibration_.unit.eye(out.reference_eye).eye_from_rig.Inverse() *
               out.in_reference;
  out.distance_mm = out.in_reference.norm();
  for (const PointView& v : views) {
    if (method == TriangulationMethod::kBinocular &&
        out.residuals.size() == 2) {
      break;  // a binocular uses the first two views only
    }
    const std::optional<Eigen::Vector2d> pixel =
        calibration_.unit.eye(v.eye).intrinsics.Project(
            EyeFromReference(v.eye, out.reference_eye) * out.in_reference);
    out.residuals.push_back(
        {v.eye, pixel ? Eigen::Vector2d(*pixel - v.pixel)
                      : Eigen::Vector2d::Constant(
                            std::numeric_limits<double>::quiet_NaN())});
  }
  return out;
}

std::vector<std::pair<int, Eigen::Matrix3Xd>> Triangulator::PointDerivatives(
    TriangulationMethod method, const std::vector<PointView>& views,
    const StepFunction& step) const {
  std::vector<int> eyes;
  for (const PointView& v : views) {
    if (std::find(eyes.begin(), eyes.end(), v.eye) == eyes.end()) {
      eyes.push_back(v.eye);
    }
  }
  // One working triangulator over a copy of the calibration (without the
  // bulky covariances) whose eyes are perturbed one parameter at a time and
  // restored: copying the calibration per evaluation cost more than the
  // triangulations themselves.
  Calibration slim = calibration_;
  slim.cross_covariances.clear();
  for (EyeCalibration& e : slim.eyes) {
    e.uncertainty.reset();
    e.views.clear();
  }
  Triangulator perturbed(slim);
  std::vector<std::pair<int, Eigen::Matrix3Xd>> derivatives;
  for (int id : eyes) {
    Eye& eye = perturbed.calibration_.unit.mutable_eye(id);
    const Eye unperturbed = eye;
    const int dimension =
        EyeParameterLayout(unperturbed.intrinsics.model()).dimension();
    Eigen::Matrix3Xd d = Eigen::Matrix3Xd::Zero(3, dimension);
    bool any = false;
    for (int k = 0; k < dimension; ++k) {
      const double step_size = step(id, k);
      if (!(step_size > 0)) continue;
      any = true;
      Eigen::Vector3d ends[2];
      for (int side = 0; side < 2; ++side) {
        eye = StepEyeParameter(unperturbed, k,
                               side == 0 ? step_size : -step_size);
        ends[side] = perturbed.Estimate(method, views).in_rig;
        eye = unperturbed;
      }
      d.col(k) = (ends[0] - ends[1]) / (2.0 * step_size);
    }
    if (any) derivatives.emplace_back(id, d);
  }
  return derivatives;
}

Eigen::Matrix3d Triangulator::CalibrationCovariance(
    TriangulationMethod method, const std::vector<PointView>& views,
    const Eigen::Vector3d& in_rig, bool* included) const {
  (void)in_rig;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  // D_e = dP/dtheta_e of every eye with uncertainties, by central
  // differences with steps of 1e-3 sigma (over a narrow field a whole sigma
  // of the principal point or of the rotation alone moves a ray by more
  // than the disparity at a few metres; only their correlated combination
  // is small, so the derivative must be local); then Cov(P) = sum over eyes a,
  // b of D_a Cov(theta_a, theta_b) D_b^T, the cross terms from the
  // calibration's cross-covariances (zero where it has none).
  const auto derivatives = PointDerivatives(method, views, [&](int id, int k) {
    constexpr double kStepSigmas = 1e-3;
    const std::optional<EyeUncertainty>& u = calibration_.eye(id).uncertainty;
    return u ? kStepSigmas * u->Sigma(k) : 0.0;
  });
  *included = std::any_of(views.begin(), views.end(), [&](const PointView& v) {
    return calibration_.eye(v.eye).uncertainty.has_value();
  });
  for (const auto& [a, d_a] : derivatives) {
    for (const auto& [b, d_b] : derivatives) {
      Eigen::MatrixXd c = Eigen::MatrixXd::Zero(d_a.cols(), d_b.cols());
      for (int i = 0; i < c.rows(); ++i) {
        for (int j = 0; j < c.cols(); ++j) {
          c(i, j) = calibration_.ParameterCovariance(a, i, b, j).value_or(0.0);
        }
      }
      covariance += d_a * c * d_b.transpose();
    }
  }
  return covariance;
}

Point3D Triangulator::Triangulate(TriangulationMethod method,
                                  const std::vector<PointView>& all) const {
  const std::vector<PointView> views(
      all.begin(), method == TriangulationMethod::kBinocular && all.size() > 2
                       ? all.begin() + 2
                       : all.end());
  Point3D out = Estimate(method, views);
  // Pixel noise: central differences of the whole method in every pixel
  // coordinate, Sigma = J diag(sigma^2) J^T.
  constexpr double kPixelStep = 1e-3;
  for (size_t i = 0; i < views.size(); ++i) {
    for (int c = 0; c < 2; ++c) {
      std::vector<PointView> plus = views, minus = views;
      plus[i].pixel[c] += kPixelStep;
      minus[i].pixel[c] -= kPixelStep;
      const Eigen::Vector3d d =
          (Estimate(method, plus).in_rig - Estimate(method, minus).in_rig) /
          (2 * kPixelStep) * views[i].sigma_px;
      out.covariance_pixels += d * d.transpose();
    }
  }
  try {
    out.covariance =
        out.covariance_pixels +
        CalibrationCovariance(method, views, out.in_rig,
                              &out.calibration_uncertainty_included);
  } catch (const std::exception&) {
    // A small change of the calibration moves the rays so that they no
    // longer meet: no linear propagation describes that.
    out.covariance =
        Eigen::Matrix3d::Constant(std::numeric_limits<double>::infinity());
    out.calibration_uncertainty_included = true;
  }
  return out;
}

}  // namespace omma
