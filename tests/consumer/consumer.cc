// Loads a calibration, projects a rig point into two eyes with it and
// triangulates the point back: what a lab's own code does with omma.
// Usage: omma_consumer calibration.json; prints the point and exits 0
// when it comes back within 1e-6 of itself.
#include <cstdio>
#include <exception>

#include "measure/triangulation.h"
#include "model/calibration.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: omma_consumer calibration.json\n");
    return 2;
  }
  try {
    const omma::Calibration calibration = omma::ReadCalibration(argv[1]);
    const omma::CameraUnit& unit = calibration.unit;
    const int a = unit.Layout().CentreEyeId();
    const int b = unit.Layout().Eye(a).neighbours.front();
    // A point 3 m out, between the two eyes' axes.
    const Eigen::Vector3d axis_a =
        unit.eye(a).eye_from_rig.Inverse().rotation() *
        Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d axis_b =
        unit.eye(b).eye_from_rig.Inverse().rotation() *
        Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d point = 3000.0 * (axis_a + axis_b).normalized();
    std::vector<omma::PointView> views;
    for (int id : {a, b}) {
      const auto pixel =
          unit.eye(id).intrinsics.Project(unit.eye(id).eye_from_rig * point);
      if (!pixel) throw std::runtime_error("the point is behind an eye");
      views.push_back({id, *pixel, 0.1});
    }
    const omma::Triangulator triangulator(calibration);
    const omma::Point3D p =
        triangulator.Estimate(omma::TriangulationMethod::kNView, views);
    const double error = (p.in_rig - point).norm() / point.norm();
    std::printf(
        "eyes %d and %d: point (%.3f, %.3f, %.3f) mm, relative error %.2e\n", a,
        b, p.in_rig.x(), p.in_rig.y(), p.in_rig.z(), error);
    return error < 1e-6 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "omma_consumer: %s\n", e.what());
    return 1;
  }
}
