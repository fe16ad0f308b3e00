#include "measure/measurement_output.h"

#include <algorithm>
#include <cstdio>

namespace omma {

nlohmann::json SpotMeasurementToJson(const std::string& image_path,
                                     const std::string& calibration_path,
                                     const AddressedUnit& unit,
                                     const std::vector<SubImageSpot>& spots,
                                     const Point3D& point) {
  nlohmann::json spots_json = nlohmann::json::array();
  for (const SubImageSpot& s : spots) {
    if (s.status != SpotStatus::kFound) continue;
    spots_json.push_back({{"eye", s.eye},
                          {"raw_px", {s.raw_px.x(), s.raw_px.y()}},
                          {"upright_px", {s.upright_px.x(), s.upright_px.y()}},
                          {"sigma_px", {s.sigma_px.x(), s.sigma_px.y()}}});
  }
  const nlohmann::json unit_json = {{"n2", unit.n2},
                                    {"n3", unit.n3},
                                    {"others", unit.others},
                                    {"reduced", unit.IsReduced()}};
  return {{"format", "omma.measurement"},
          {"version", 1},
          {"image", image_path},
          {"calibration", calibration_path},
          {"unit", unit_json},
          {"spots", spots_json},
          {"point", Point3DToJson(point)}};
}

std::string MeasuredPointsCsvHeader() {
  return "point,method,reference_eye,eyes,x_rig_mm,y_rig_mm,z_rig_mm,"
         "x_ref_mm,y_ref_mm,z_ref_mm,distance_mm,sigma_x_mm,sigma_y_mm,"
         "sigma_z_mm,max_residual_px\n";
}

std::string MeasuredPointsCsvRow(int id, const Point3D& point) {
  std::string eyes;
  for (int e : point.eyes) {
    eyes += (eyes.empty() ? "" : " ") + std::to_string(e);
  }
  double max_residual = 0.0;
  for (const ViewResidual3D& r : point.residuals) {
    max_residual = std::max(max_residual, r.residual_px.norm());
  }
  const Eigen::Vector3d sigma =
      point.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  char row[512];
  std::snprintf(
      row, sizeof(row),
      "%d,%s,%d,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,"
      "%.6f,%.6f\n",
      id, MethodName(point.method).c_str(), point.reference_eye, eyes.c_str(),
      point.in_rig.x(), point.in_rig.y(), point.in_rig.z(),
      point.in_reference.x(), point.in_reference.y(), point.in_reference.z(),
      point.distance_mm, sigma.x(), sigma.y(), sigma.z(), max_residual);
  return row;
}

}  // namespace omma
