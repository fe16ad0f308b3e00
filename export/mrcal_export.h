// The mrcal export: one .cameramodel file per exported eye (mrcal's
// Python-literal dict: lensmodel, intrinsics, extrinsics, imagersize,
// valid_intrinsics_region; docs/formats.md, "Exports").
#ifndef OMMA_EXPORT_MRCAL_EXPORT_H_
#define OMMA_EXPORT_MRCAL_EXPORT_H_

#include <string>

#include "export/export_plan.h"
#include "model/calibration.h"

namespace omma {

// "eye_025.cameramodel": the id with three digits, so files sort by id.
std::string MrcalFileName(int eye_id);

// The file of one eye: intrinsics [fx, fy, cx, cy, distortion in OpenCV's
// order] of the plan's lens model, extrinsics rt_cam_ref = eye_from_rig
// (Rodrigues r in rad, then t in mm: the reference is the rig frame, in
// omma's millimetres), imagersize = the eye's S x S sub-image window, and
// the valid region = its disc (a closed 64-gon inscribed in it).
std::string MrcalCameraModel(const Calibration& calibration,
                             const ExportPlan& plan, int eye_id);

}  // namespace omma

#endif  // OMMA_EXPORT_MRCAL_EXPORT_H_
