#include "export/kalibr_export.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "export/lens_export.h"
#include "export/text_numbers.h"
#include "model/shell_layout.h"

namespace omma {
namespace {

constexpr double kFitGridStepPx = 5.0;
constexpr int kFitRimPoints = 360;
constexpr double kMetresPerMm = 1e-3;

// The sample of the refit: a square grid over the upright disc and points
// on its rim, where the r^6 term is largest.
std::vector<Eigen::Vector2d> DiscSample(const SubImage& sub) {
  std::vector<Eigen::Vector2d> pixels;
  const Eigen::Vector2d centre = sub.UprightCentre();
  const double radius = sub.radius_px;
  const int half = static_cast<int>(std::floor(radius / kFitGridStepPx));
  for (int j = -half; j <= half; ++j) {
    for (int i = -half; i <= half; ++i) {
      const Eigen::Vector2d offset(i * kFitGridStepPx, j * kFitGridStepPx);
      if (offset.norm() <= radius) pixels.push_back(centre + offset);
    }
  }
  for (int k = 0; k < kFitRimPoints; ++k) {
    const double angle = 2.0 * M_PI * k / kFitRimPoints;
    pixels.push_back(
        centre + radius * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
  }
  return pixels;
}

// The 4 x 4 homogeneous matrix of `pose` with its translation in metres.
std::vector<std::vector<double>> HomogeneousMetres(const Pose& pose) {
  const Eigen::Matrix3d r = pose.RotationMatrix();
  const Eigen::Vector3d t = pose.translation() * kMetresPerMm;
  std::vector<std::vector<double>> rows;
  for (int i = 0; i < 3; ++i) rows.push_back({r(i, 0), r(i, 1), r(i, 2), t[i]});
  rows.push_back({0.0, 0.0, 0.0, 1.0});
  return rows;
}

std::string IntListText(const std::vector<int>& values) {
  std::string text = "[";
  for (size_t i = 0; i < values.size(); ++i) {
    text += (i > 0 ? ", " : "") + std::to_string(values[i]);
  }
  return text + "]";
}

// Camera indices (positions in plan.eyes) of the eyes adjacent to eye
// plan.eyes[index]: their fields overlap.
std::vector<int> CameraOverlaps(const ShellLayout& layout,
                                const std::vector<int>& eyes, size_t index) {
  std::vector<int> overlaps;
  for (size_t j = 0; j < eyes.size(); ++j) {
    if (j != index && layout.AreAdjacent(eyes[index], eyes[j])) {
      overlaps.push_back(static_cast<int>(j));
    }
  }
  return overlaps;
}

std::string KalibrHeader(const Calibration& calibration) {
  return "# omma " OMMA_VERSION " export: Kalibr camchain of calibration \"" +
         calibration.method + "\" (dataset \"" + calibration.dataset +
         "\")\n"
         "# cameras: the exported eyes in id order (omma_eye_id); "
         "T_cn_cnm1 maps points of the\n"
         "#   previous camera's frame into this camera's, translation in "
         "metres\n"
         "# pixels: each eye's upright sub-image; upright (x, y) is raw "
         "sensor pixel\n"
         "#   (window_x + S - 1 - x, window_y + S - 1 - y), "
         "omma_window_xy_size = [window_x, window_y, S]\n"
         "# radtan has no k3: k1, k2 are refitted with k3 = 0; "
         "omma_radtan_refit_max_px is the\n"
         "#   largest projection change over the eye's disc, "
         "omma_k3_dropped the k3 left out\n";
}

std::string CameraEntry(const Eye& eye, const RadtanFit& fit, int index,
                        const std::optional<Pose>& cn_from_cnm1,
                        const std::vector<int>& overlaps) {
  const ExportLens lens = LensForExport(eye.intrinsics, LensModel::kOpenCv5);
  const SubImage& sub = eye.sub_image;
  std::string text = "cam" + std::to_string(index) + ":\n";
  if (cn_from_cnm1) {
    text += "  T_cn_cnm1:\n";
    for (const std::vector<double>& row : HomogeneousMetres(*cn_from_cnm1)) {
      text += "  - " + FloatListText(row) + "\n";
    }
  }
  text += "  camera_model: pinhole\n";
  text +=
      "  intrinsics: " + FloatListText({lens.fx, lens.fy, lens.cx, lens.cy}) +
      "\n";
  text += "  distortion_model: radtan\n";
  text += "  distortion_coeffs: " +
          FloatListText({fit.coefficients.begin(), fit.coefficients.end()}) +
          "\n";
  text +=
      "  resolution: " + IntListText({sub.window_size, sub.window_size}) + "\n";
  text += "  cam_overlaps: " + IntListText(overlaps) + "\n";
  text += "  omma_eye_id: " + std::to_string(eye.id) + "\n";
  text += "  omma_window_xy_size: " +
          IntListText({sub.window_x, sub.window_y, sub.window_size}) + "\n";
  text += "  omma_radtan_refit_max_px: " + FloatText(fit.max_error_px) + "\n";
  text += "  omma_k3_dropped: " + FloatText(fit.k3_dropped) + "\n";
  return text;
}

}  // namespace

RadtanFit FitRadtan(const Eye& eye) {
  if (eye.intrinsics.HasUnmodelledTerms()) {
    throw std::invalid_argument(
        "eye " + std::to_string(eye.id) +
        " has rational or thin-prism terms (lens model opencv12), which "
        "Kalibr's radtan cannot carry; export it as opencv or mrcal");
  }
  const EyeIntrinsics& original = eye.intrinsics;
  const double k3 = original.parameters()[kK3];
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> rays;
  for (const Eigen::Vector2d& pixel : DiscSample(eye.sub_image)) {
    const std::optional<Eigen::Vector3d> ray = original.Unproject(pixel);
    if (!ray) continue;
    pixels.push_back(pixel);
    rays.push_back(*ray);
  }
  if (rays.empty()) {
    throw std::invalid_argument("eye " + std::to_string(eye.id) +
                                ": no pixel of its disc can be unprojected");
  }
  // s = r2 / r2_max keeps the normal matrix well conditioned; the unknowns
  // are then (dk1 r2_max, dk2 r2_max^2).
  double s_max = 0.0;
  for (const Eigen::Vector3d& ray : rays) {
    s_max = std::max(s_max, ray.head<2>().squaredNorm());
  }
  s_max = std::max(s_max, 1e-12);
  Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  for (const Eigen::Vector3d& ray : rays) {
    const double s = ray.head<2>().squaredNorm() / s_max;
    const double weight = std::pow(original.fx() * ray.x(), 2) +
                          std::pow(original.fy() * ray.y(), 2);
    const Eigen::Vector2d basis(s, s * s);
    normal += weight * basis * basis.transpose();
    rhs += weight * basis * (k3 * std::pow(s_max, 3) * s * s * s);
  }
  const Eigen::Vector2d scaled = normal.ldlt().solve(rhs);
  EyeIntrinsics::Parameters radtan = original.parameters();
  radtan[kK1] += scaled[0] / s_max;
  radtan[kK2] += scaled[1] / (s_max * s_max);
  radtan[kK3] = 0.0;
  const EyeIntrinsics refitted(radtan);

  RadtanFit fit;
  fit.eye = eye.id;
  fit.coefficients = {radtan[kK1], radtan[kK2], radtan[kP1], radtan[kP2]};
  fit.k3_dropped = k3;
  for (size_t i = 0; i < rays.size(); ++i) {
    const std::optional<Eigen::Vector2d> before = original.Project(rays[i]);
    const std::optional<Eigen::Vector2d> after = refitted.Project(rays[i]);
    if (before && after) {
      fit.max_error_px = std::max(fit.max_error_px, (*after - *before).norm());
    }
  }
  return fit;
}

KalibrCamchain KalibrCamchainYaml(const Calibration& calibration,
                                  const ExportPlan& plan) {
  if (plan.lens_model != LensModel::kOpenCv5) {
    throw std::invalid_argument(
        "Kalibr's pinhole-radtan carries k1 k2 p1 p2 only; this calibration's "
        "lens model is " +
        LensModelName(plan.lens_model) +
        " (rational or thin-prism terms): export it as opencv or mrcal");
  }
  const CameraUnit& unit = calibration.unit;
  KalibrCamchain chain;
  chain.yaml = KalibrHeader(calibration);
  for (size_t n = 0; n < plan.eyes.size(); ++n) {
    const Eye& eye = unit.eye(plan.eyes[n]);
    std::optional<Pose> cn_from_cnm1;
    if (n > 0) {
      cn_from_cnm1 =
          eye.eye_from_rig * unit.eye(plan.eyes[n - 1]).eye_from_rig.Inverse();
    }
    chain.fits.push_back(FitRadtan(eye));
    chain.yaml +=
        CameraEntry(eye, chain.fits.back(), static_cast<int>(n), cn_from_cnm1,
                    CameraOverlaps(unit.Layout(), plan.eyes, n));
  }
  return chain;
}

}  // namespace omma
