// The files `omma measure` writes (docs/formats.md): the omma.measurement
// JSON of one laser-spot image and the CSV of triangulated correspondences.
#ifndef OMMA_MEASURE_MEASUREMENT_OUTPUT_H_
#define OMMA_MEASURE_MEASUREMENT_OUTPUT_H_

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "measure/measurement_unit.h"
#include "measure/spot_centroid.h"
#include "measure/triangulation.h"

namespace omma {

// omma.measurement v1: the image and calibration paths, the addressed
// measurement unit, every found spot (raw and upright centroid, sigma) and
// the triangulated point (Point3DToJson).
nlohmann::json SpotMeasurementToJson(const std::string& image_path,
                                     const std::string& calibration_path,
                                     const AddressedUnit& unit,
                                     const std::vector<SubImageSpot>& spots,
                                     const Point3D& point);

// The header line of the measured-points CSV (with its newline).
std::string MeasuredPointsCsvHeader();
// One row of it for point `id` (with its newline): method, reference eye,
// the eyes (space separated), the point in the rig and reference-eye
// frames, the distance from the reference eye, the 1-sigma per rig axis
// and the largest reprojection residual, all in mm or px to 6 decimals.
std::string MeasuredPointsCsvRow(int id, const Point3D& point);

}  // namespace omma

#endif  // OMMA_MEASURE_MEASUREMENT_OUTPUT_H_
