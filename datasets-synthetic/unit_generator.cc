#include "datasets-synthetic/unit_generator.h"

#include <random>

#include "model/lens_fit.h"

namespace omma {

GeneratedUnit GenerateTrueUnit(const SyntheticConfig& config) {
  std::mt19937_64 rng(StreamSeed(config.seed, RandomStream::kUnit));
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto draw = [&](const Spread& s) {
    return s.mean + s.sigma * normal(rng);
  };

  const IntrinsicSpread& is = config.intrinsics;
  const ManufacturingSpread& ms = config.manufacturing;
  const RealismConfig& realism = config.realism;

  GeneratedUnit out;
  out.unit = CameraUnit::Nominal(config.shell, config.sensor, is.focal_px);
  for (int id = 1; id <= out.unit.EyeCount(); ++id) {
    Eye& eye = out.unit.mutable_eye(id);
    const Pose rig_from_nominal = eye.eye_from_rig.Inverse();
    Eigen::Vector3d position = rig_from_nominal.translation();
    for (int axis = 0; axis < 3; ++axis) {
      position[axis] += ms.position_sigma_mm * normal(rng);
    }
    const double tilt = DegToRad(ms.axis_tilt_sigma_deg);
    const double tilt_x = tilt * normal(rng);
    const double tilt_y = tilt * normal(rng);
    const double roll = DegToRad(ms.roll_sigma_deg) * normal(rng);
    const Eigen::Quaterniond perturbation =
        Eigen::AngleAxisd(tilt_x, Eigen::Vector3d::UnitX()) *
        Eigen::AngleAxisd(tilt_y, Eigen::Vector3d::UnitY()) *
        Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ());
    eye.eye_from_rig =
        Pose(rig_from_nominal.rotation() * perturbation, position).Inverse();

    EyeIntrinsics::Parameters p(OpenCv12Lens::kParameterCount, 0.0);
    p[kFx] = is.focal_px * (1.0 + is.focal_sigma_rel * normal(rng));
    p[kFy] = p[kFx] * (1.0 + is.aspect_sigma_rel * normal(rng));
    p[kCx] = eye.intrinsics.cx() + is.principal_point_sigma_px * normal(rng);
    p[kCy] = eye.intrinsics.cy() + is.principal_point_sigma_px * normal(rng);
    p[kK1] = draw(is.k1);
    p[kK2] = draw(is.k2);
    p[kP1] = draw(is.p1);
    p[kP2] = draw(is.p2);
    p[kK3] = draw(is.k3);
    for (int i = kK4; i <= kK6; ++i)
      p[i] = realism.rational_sigma * normal(rng);
    p[kK4] += realism.rational_k4_mean;
    for (int i = kS1; i <= kS4; ++i) {
      p[i] = realism.thin_prism_sigma * normal(rng);
    }
    // A fisheye true model has no decentring or thin-prism terms: its eyes
    // are fitted to the drawn eye's radially symmetric part (fitting those
    // terms too would trade their misfit, about 0.05 px, for huge
    // cancelling radial coefficients: kb4's k3, k4 in the thousands).
    if (realism.true_lens_model && realism.true_lens_model->opencv().family ==
                                       OpenCvCounterpart::kFisheye) {
      p[kP1] = p[kP2] = 0.0;
      for (int i = kS1; i <= kS4; ++i) p[i] = 0.0;
    }
    const LensModelId model =
        realism.thin_prism_sigma > 0 ? LensModelId::Of<OpenCv12Lens>()
        : realism.rational_sigma > 0 || realism.rational_k4_mean != 0
            ? LensModelId::Of<OpenCv8Lens>()
            : LensModelId::Of<OpenCv5Lens>();
    p.resize(model.parameter_count());
    eye.intrinsics = EyeIntrinsics(model, p);
    if (realism.true_lens_model) {
      eye.intrinsics =
          FitLensModel(eye.intrinsics, *realism.true_lens_model,
                       eye.sub_image.UprightCentre(), eye.sub_image.radius_px)
              .intrinsics;
    }

    const double bias = realism.detection_bias_sigma_px;
    const double bx = bias * normal(rng);
    const double by = bias * normal(rng);
    out.detection_bias_px.emplace_back(bx, by);
  }
  return out;
}

}  // namespace omma
