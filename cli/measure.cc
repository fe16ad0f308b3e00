// omma measure: 3D points from a raw image with a laser spot, or from given
// pixel correspondences, with any calibration.
#include <gflags/gflags.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cli/command.h"
#include "cli/flags.h"
#include "image/raw_image.h"
#include "measure/correspondences.h"
#include "measure/measurement_output.h"
#include "measure/measurement_unit.h"
#include "measure/spot_centroid.h"
#include "measure/spot_views.h"
#include "measure/triangulation.h"
#include "model/calibration.h"
#include "model/file_io.h"

DEFINE_string(correspondences, "",
              "CSV of pixel correspondences: point,eye,x_px,y_px[,sigma_px] "
              "in upright sub-image pixels; a point's first row is its "
              "reference eye n2.");
DEFINE_double(centroid_sigma_px, 0.0,
              "Pixel sigma for the covariance; 0 uses the spot detector's "
              "estimate (image) or the CSV column / 0.1 px (CSV).");

OMMA_FLAG_RANGE(centroid_sigma_px, omma::NumberRange::In(0.0, 1000.0));

namespace omma::cli {
namespace {

std::string Vector(const Eigen::Vector3d& v) {
  char text[96];
  std::snprintf(text, sizeof(text), "(%.2f, %.2f, %.2f)", v.x(), v.y(), v.z());
  return text;
}

void PrintPoint(const Point3D& p) {
  const Eigen::Vector3d sigma = p.covariance.diagonal().cwiseSqrt();
  std::printf("  %s with eyes", MethodName(p.method).c_str());
  for (int e : p.eyes) std::printf(" %d", e);
  std::printf("\n    rig frame      %s mm (1 sigma %s)\n",
              Vector(p.in_rig).c_str(), Vector(sigma).c_str());
  std::printf("    eye %d frame  %s mm, distance %.2f mm\n", p.reference_eye,
              Vector(p.in_reference).c_str(), p.distance_mm);
  std::printf("    residuals     ");
  for (const ViewResidual3D& r : p.residuals) {
    std::printf(" eye %d (%.3f, %.3f) px;", r.eye, r.residual_px.x(),
                r.residual_px.y());
  }
  std::printf("\n");
}

int MeasureImage(const Calibration& calibration, TriangulationMethod method) {
  const cv::Mat raw = ReadRawImage(FLAGS_image);
  CheckRawImage(raw, calibration.unit, FLAGS_image);
  SpotDetectionOptions options;
  const std::vector<SubImageSpot> spots =
      FindSpots(raw, calibration.unit, options);
  const SpotImageSummary summary = SummariseSpots(spots);
  if (!summary.ok)
    throw std::runtime_error(FLAGS_image + ": " + summary.message);
  const SubImageSpot* reference = ReferenceSpot(spots, calibration.unit);
  const AddressedUnit address = AddressMeasurementUnitInEye(
      calibration.unit, reference->eye, reference->raw_px);
  const Triangulator triangulator(calibration);
  const Point3D point = triangulator.Triangulate(
      method, ViewsForMethod(spots, address, method, FLAGS_centroid_sigma_px));
  std::printf("spot in %d eyes; %s\n", summary.found,
              address.Describe().c_str());
  PrintPoint(point);
  if (!FLAGS_out.empty()) {
    WriteJsonFile(FLAGS_out, SpotMeasurementToJson(FLAGS_image, FLAGS_calib,
                                                   address, spots, point));
    std::printf("written %s\n", FLAGS_out.c_str());
  }
  return 0;
}

int MeasureCorrespondences(const Calibration& calibration,
                           TriangulationMethod method) {
  const Triangulator triangulator(calibration);
  std::string csv = MeasuredPointsCsvHeader();
  std::map<int, std::vector<PointView>> points =
      ReadCorrespondences(FLAGS_correspondences);
  if (FLAGS_centroid_sigma_px > 0) {
    for (auto& [id, views] : points) {
      for (PointView& view : views) view.sigma_px = FLAGS_centroid_sigma_px;
    }
  }
  for (const auto& [id, views] : points) {
    Point3D p;
    try {
      p = triangulator.Triangulate(method, views);
    } catch (const std::exception& e) {
      throw std::runtime_error("point " + std::to_string(id) + ": " + e.what());
    }
    std::printf("point %d\n", id);
    PrintPoint(p);
    csv += MeasuredPointsCsvRow(id, p);
  }
  if (!FLAGS_out.empty()) {
    WriteFileAtomically(FLAGS_out, csv);
    std::printf("written %s\n", FLAGS_out.c_str());
  }
  return 0;
}

int RunMeasure(const std::vector<std::string>&) {
  RequireFlag("calib", FLAGS_calib);
  if (FLAGS_image.empty() == FLAGS_correspondences.empty()) {
    throw std::invalid_argument(
        "give exactly one of --image and --correspondences");
  }
  const TriangulationMethod method = TriangulationFromFlag();
  if (!FLAGS_out.empty()) {
    CheckOutputAgainstInputs(FLAGS_out,
                             {FLAGS_calib, FLAGS_image, FLAGS_correspondences});
    // What each mode writes: a JSON measurement, or a CSV of points.
    CheckOutputFile(FLAGS_out, FLAGS_image.empty()
                                   ? FileKind(MeasuredPointsCsvHeader())
                                   : OmmaFileKind("omma.measurement"));
  }
  const Calibration calibration = ReadCalibration(FLAGS_calib);
  return FLAGS_image.empty() ? MeasureCorrespondences(calibration, method)
                             : MeasureImage(calibration, method);
}

}  // namespace

Command MeasureCommand() {
  Command command;
  command.name = "measure";
  command.summary =
      "3D points from a laser-spot image or pixel correspondences";
  command.usage =
      "omma measure --calib C.json --image RAW.png [--triangulation nview]\n"
      "             [--out result.json]\n"
      "omma measure --calib C.json --correspondences IN.csv [--out OUT.csv]\n"
      "\n"
      "--image: finds the spot in every sub-image (background-subtracted,\n"
      "intensity-weighted centroid), takes as n2 the eye whose spot is\n"
      "nearest its sub-image centre, addresses the paper's measurement\n"
      "unit (n3 nearest after the flip, n1 and n4 adjacent to both) and\n"
      "triangulates. No spot, two spots or a saturated spot is an error.\n"
      "--correspondences: CSV with header point,eye,x_px,y_px[,sigma_px]\n"
      "(upright pixels); a point's first row is its reference eye. Writes\n"
      "CSV: point,method,reference_eye,eyes,x_rig_mm,y_rig_mm,z_rig_mm,\n"
      "x_ref_mm,y_ref_mm,z_ref_mm,distance_mm,sigma_x_mm,sigma_y_mm,\n"
      "sigma_z_mm,max_residual_px.\n"
      "Points are given in the rig frame and in n2's frame; the distance is\n"
      "from n2's optical centre; sigmas are propagated from the pixel noise\n"
      "and, for global calibrations, the calibration's standard deviations.";
  command.flags = {
      "calib", "image", "correspondences", "triangulation", "centroid_sigma_px",
      "out"};
  command.run = RunMeasure;
  return command;
}

}  // namespace omma::cli
