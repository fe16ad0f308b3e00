// The OpenCV export: one cv::FileStorage YAML holding every exported eye's
// camera matrix, distortion, sub-image size and eye_from_rig, and every
// exported adjacent pair's R, T, E and F (docs/formats.md, "Exports").
#ifndef OMMA_EXPORT_OPENCV_EXPORT_H_
#define OMMA_EXPORT_OPENCV_EXPORT_H_

#include <Eigen/Core>
#include <string>

#include "export/export_plan.h"
#include "model/calibration.h"

namespace omma {

// Node names: "eye_25", "pair_25_26".
std::string OpenCvEyeNode(int id);
std::string OpenCvPairNode(int first, int second);

// The fundamental matrix of a pair in the two eyes' upright pixels (of the
// undistorted pinhole images), x2^T F x1 = 0:
//   E = [t]x R,  F = K2^-T E K1^-1,  (R, t) = second_from_first.
Eigen::Matrix3d EssentialMatrix(const Pose& second_from_first);
Eigen::Matrix3d FundamentalMatrix(const Eigen::Matrix3d& first_camera_matrix,
                                  const Eigen::Matrix3d& second_camera_matrix,
                                  const Pose& second_from_first);

// The YAML text (cv::FileStorage, "%YAML:1.0").
std::string OpenCvYaml(const Calibration& calibration, const ExportPlan& plan);

}  // namespace omma

#endif  // OMMA_EXPORT_OPENCV_EXPORT_H_
