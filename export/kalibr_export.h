// The Kalibr export: a camchain YAML (Kalibr's pinhole camera with its
// "radtan" distortion) of every exported eye, in eye id order, each camera
// posed relative to the previous one (docs/formats.md, "Exports").
//
// Kalibr's radtan has four coefficients [k1, k2, r1, r2] = OpenCV's k1 k2
// p1 p2; it has no k3. Dropping k3 alone would move the image by up to
// about f |k3| r^7 at the rim (r the normalised radius, about 0.12 for a
// 7 deg half field), and estimates' k3 wander to thousands along the
// narrow field's flat valley (docs/calibration.md): 0.7-2 px. Over so
// narrow a field r^6 is nearly a combination of r^2 and r^4, so the export
// refits k1 and k2 with k3 = 0 (the other parameters kept) to the eye's
// own projection over its disc, and refuses the export when the refit
// still moves some disc point by more than a bound (ExportOptions in
// calibration_export.h).
#ifndef OMMA_EXPORT_KALIBR_EXPORT_H_
#define OMMA_EXPORT_KALIBR_EXPORT_H_

#include <array>
#include <string>
#include <vector>

#include "export/export_plan.h"
#include "model/calibration.h"
#include "model/camera_unit.h"

namespace omma {

// An eye's radtan model: [k1, k2, r1, r2] and how far it moves the eye's
// projection over its disc.
struct RadtanFit {
  int eye = 0;
  std::array<double, 4> coefficients{};  // k1 k2 r1 r2 (= p1 p2)
  double k3_dropped = 0.0;
  // The largest |radtan(ray) - omma(ray)| (px) over the fit's sample: the
  // rays of a 5 px grid over the eye's upright disc and of 360 rim points.
  double max_error_px = 0.0;
};

// The least-squares refit. With r2 = x^2 + y^2 of the ray (x, y, 1), a
// change (dk1, dk2, dk3) of the radial coefficients moves the pixel by
// exactly (fx x g, fy y g), g = dk1 r2 + dk2 r2^2 + dk3 r2^3: linear, so
// dk3 = -k3 and the best (dk1, dk2) solve a 2 x 2 normal system weighted
// by fx^2 x^2 + fy^2 y^2. Throws std::invalid_argument for an eye with
// unmodelled terms (Kalibr's radtan cannot carry them).
RadtanFit FitRadtan(const Eye& eye);

struct KalibrCamchain {
  std::string yaml;
  std::vector<RadtanFit> fits;  // one per exported eye, in camera order
};

// The camchain: cam0, cam1, ... for plan.eyes in order. Throws
// std::invalid_argument when the plan's lens model is not opencv5.
KalibrCamchain KalibrCamchainYaml(const Calibration& calibration,
                                  const ExportPlan& plan);

}  // namespace omma

#endif  // OMMA_EXPORT_KALIBR_EXPORT_H_
