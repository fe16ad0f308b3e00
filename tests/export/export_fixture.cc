// omma_export_fixture DIR: writes DIR/calib.json (the export tests'
// calibration, export_test_util.h) and DIR/reference.json, omma's own
// projections of rig points through every calibrated eye:
//   {"skipped_eyes": [7],
//    "eyes": [{"id": 1, "eye_from_rig": 4 x 4 (mm),
//              "points_rig_mm": [[x, y, z], ...], "pixels": [[u, v], ...]},
//             ...]}
// check_exports.py compares mrcal's and Kalibr's readings with these.
#include <cstdio>
#include <exception>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "model/calibration.h"
#include "model/file_io.h"
#include "tests/export/export_test_util.h"

namespace omma {
namespace {

nlohmann::json Homogeneous(const Pose& pose) {
  const Eigen::Matrix3d r = pose.RotationMatrix();
  const Eigen::Vector3d t = pose.translation();
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({r(i, 0), r(i, 1), r(i, 2), t[i]});
  rows.push_back({0.0, 0.0, 0.0, 1.0});
  return rows;
}

nlohmann::json EyeReference(const Eye& eye, const CameraUnit& unit) {
  nlohmann::json points = nlohmann::json::array();
  nlohmann::json pixels = nlohmann::json::array();
  for (const Eigen::Vector3d& rig : testing::RigPointsSeenBy(unit, eye.id)) {
    const std::optional<Eigen::Vector2d> pixel =
        eye.intrinsics.Project(eye.eye_from_rig * rig);
    if (!pixel) continue;
    points.push_back({rig.x(), rig.y(), rig.z()});
    pixels.push_back({pixel->x(), pixel->y()});
  }
  return {{"id", eye.id},
          {"eye_from_rig", Homogeneous(eye.eye_from_rig)},
          {"points_rig_mm", points},
          {"pixels", pixels}};
}

int Run(const std::string& dir) {
  const Calibration calibration = testing::ExportTestCalibration();
  WriteCalibration(dir + "/calib.json", calibration);
  nlohmann::json eyes = nlohmann::json::array();
  nlohmann::json skipped = nlohmann::json::array();
  for (const EyeCalibration& e : calibration.eyes) {
    if (e.calibrated) {
      eyes.push_back(
          EyeReference(calibration.unit.eye(e.id), calibration.unit));
    } else {
      skipped.push_back(e.id);
    }
  }
  WriteJsonFile(dir + "/reference.json",
                {{"skipped_eyes", skipped}, {"eyes", eyes}});
  return 0;
}

}  // namespace
}  // namespace omma

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: omma_export_fixture DIR\n");
    return 2;
  }
  try {
    return omma::Run(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "omma_export_fixture: %s\n", e.what());
    return 1;
  }
}
