#include "export/mrcal_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "export/lens_export.h"
#include "export/text_numbers.h"

namespace omma {
namespace {

constexpr int kValidRegionVertices = 64;

std::string Header(const Calibration& calibration, const Eye& eye) {
  return "# omma " OMMA_VERSION " export: eye " + std::to_string(eye.id) +
         " of calibration \"" + calibration.method + "\" (dataset \"" +
         calibration.dataset +
         "\")\n"
         "# pixels: the eye's upright sub-image; upright (x, y) is raw "
         "sensor pixel\n"
         "#   (window_x + S - 1 - x, window_y + S - 1 - y) with window_x = " +
         std::to_string(eye.sub_image.window_x) +
         ", window_y = " + std::to_string(eye.sub_image.window_y) +
         ", S = " + std::to_string(eye.sub_image.window_size) +
         "\n"
         "# extrinsics: rt_cam_ref = omma's eye_from_rig; units: "
         "millimetres; reference: the rig frame,\n"
         "#   " +
         RigFrameDescription(calibration) + "\n";
}

// The disc as a closed polygon (first vertex repeated last), in upright
// pixels; inscribed, so every point inside is inside the disc.
std::string ValidRegion(const SubImage& sub) {
  const Eigen::Vector2d centre = sub.UprightCentre();
  std::string text = "[\n";
  for (int k = 0; k <= kValidRegionVertices; ++k) {
    const double angle =
        2.0 * M_PI * (k % kValidRegionVertices) / kValidRegionVertices;
    text += "        " +
            FloatListText({centre.x() + sub.radius_px * std::cos(angle),
                           centre.y() + sub.radius_px * std::sin(angle)}) +
            ",\n";
  }
  return text + "    ]";
}

// "k1 k2 p1" -> "k1,k2,p1", as mrcal's own comment spells the order.
std::string WithCommas(std::string names) {
  std::replace(names.begin(), names.end(), ' ', ',');
  return names;
}

}  // namespace

std::string MrcalFileName(int eye_id) {
  char name[32];
  std::snprintf(name, sizeof(name), "eye_%03d.cameramodel", eye_id);
  return name;
}

std::string MrcalCameraModel(const Calibration& calibration,
                             const ExportPlan& plan, int eye_id) {
  const Eye& eye = calibration.unit.eye(eye_id);
  const ExportLens lens = LensForExport(eye.intrinsics, plan.lens_model);
  std::vector<double> intrinsics = {lens.fx, lens.fy, lens.cx, lens.cy};
  intrinsics.insert(intrinsics.end(), lens.distortion.begin(),
                    lens.distortion.end());
  const Eigen::Vector3d r = eye.eye_from_rig.RotationVector();
  const Eigen::Vector3d t = eye.eye_from_rig.translation();
  const int size = eye.sub_image.window_size;
  std::string text = Header(calibration, eye);
  text += "{\n";
  text += "    'lensmodel': '" + MrcalLensModelName(plan.lens_model) + "',\n";
  text += "    # intrinsics are fx,fy,cx,cy," +
          WithCommas(DistortionOrder(plan.lens_model)) + "\n";
  text += "    'intrinsics': " + FloatListText(intrinsics) + ",\n";
  text +=
      "    'valid_intrinsics_region': " + ValidRegion(eye.sub_image) + ",\n";
  text += "    # extrinsics are rt_fromref (rodrigues r, rad; t, mm)\n";
  text += "    'extrinsics': " +
          FloatListText({r.x(), r.y(), r.z(), t.x(), t.y(), t.z()}) + ",\n";
  text += "    'imagersize': [" + std::to_string(size) + ", " +
          std::to_string(size) + "],\n";
  text += "}\n";
  return text;
}

}  // namespace omma
