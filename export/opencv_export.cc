#include "export/opencv_export.h"

#include <Eigen/LU>
#include <opencv2/core.hpp>

#include "export/lens_export.h"

namespace omma {
namespace {

cv::Mat ToMat(const Eigen::MatrixXd& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c) out.at<double>(r, c) = m(r, c);
  }
  return out;
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& t) {
  Eigen::Matrix3d s;
  s << 0.0, -t.z(), t.y(), t.z(), 0.0, -t.x(), -t.y(), t.x(), 0.0;
  return s;
}

void WriteHeader(cv::FileStorage& fs, const Calibration& calibration,
                 const ExportPlan& plan) {
  fs << "format"
     << "omma.export.opencv";
  fs << "omma_version" << OMMA_VERSION;
  fs << "calibration_method" << calibration.method;
  fs << "dataset" << calibration.dataset;
  fs << "lens_model" << LensModelName(plan.lens_model);
  fs << "distortion_order" << DistortionOrder(plan.lens_model);
  fs << "rig_frame" << RigFrameDescription(calibration);
  fs << "pose_convention"
     << "eye nodes: R, T of eye_from_rig, x_eye = R x_rig + T; pair nodes: "
        "R, T of second_from_first, x_second = R x_first + T; T in mm";
  fs << "pixel_frame"
     << "the upright sub-image of each eye: upright pixel (x, y) is raw sensor "
        "pixel (window_x + S - 1 - x, window_y + S - 1 - y), pixel centres "
        "at integers";
  fs << "eye_ids"
     << "[:";
  for (int id : plan.eyes) fs << id;
  fs << "]";
  fs << "eyes_skipped"
     << "[:";
  for (const SkippedEye& eye : plan.skipped_eyes) fs << eye.id;
  fs << "]";
  fs << "pair_ids"
     << "[";
  for (const ExportedPair& pair : plan.pairs) {
    fs << "[:" << pair.first << pair.second << "]";
  }
  fs << "]";
}

void WriteEye(cv::FileStorage& fs, const Eye& eye, LensModel model) {
  const ExportLens lens = LensForExport(eye.intrinsics, model);
  const SubImage& sub = eye.sub_image;
  fs << OpenCvEyeNode(eye.id) << "{";
  fs << "id" << eye.id;
  fs << "camera_matrix" << ToMat(lens.CameraMatrix());
  fs << "distortion_coefficients"
     << ToMat(Eigen::Map<const Eigen::RowVectorXd>(
            lens.distortion.data(),
            static_cast<Eigen::Index>(lens.distortion.size())));
  fs << "image_size" << cv::Size(sub.window_size, sub.window_size);
  fs << "R" << ToMat(eye.eye_from_rig.RotationMatrix());
  fs << "T" << ToMat(eye.eye_from_rig.translation());
  fs << "window_xy_size"
     << "[:" << sub.window_x << sub.window_y << sub.window_size << "]";
  const Eigen::Vector2d centre = sub.UprightCentre();
  fs << "disc_centre_px"
     << "[:" << centre.x() << centre.y() << "]";
  fs << "disc_radius_px" << sub.radius_px;
  fs << "}";
}

void WritePair(cv::FileStorage& fs, const CameraUnit& unit,
               const ExportedPair& pair, LensModel model) {
  const Pose& pose = pair.second_from_first;
  const Eigen::Matrix3d k1 =
      LensForExport(unit.eye(pair.first).intrinsics, model).CameraMatrix();
  const Eigen::Matrix3d k2 =
      LensForExport(unit.eye(pair.second).intrinsics, model).CameraMatrix();
  fs << OpenCvPairNode(pair.first, pair.second) << "{";
  fs << "first" << pair.first;
  fs << "second" << pair.second;
  fs << "R" << ToMat(pose.RotationMatrix());
  fs << "T" << ToMat(pose.translation());
  fs << "E" << ToMat(EssentialMatrix(pose));
  fs << "F" << ToMat(FundamentalMatrix(k1, k2, pose));
  fs << "}";
}

}  // namespace

std::string OpenCvEyeNode(int id) { return "eye_" + std::to_string(id); }

std::string OpenCvPairNode(int first, int second) {
  return "pair_" + std::to_string(first) + "_" + std::to_string(second);
}

Eigen::Matrix3d EssentialMatrix(const Pose& second_from_first) {
  return Skew(second_from_first.translation()) *
         second_from_first.RotationMatrix();
}

Eigen::Matrix3d FundamentalMatrix(const Eigen::Matrix3d& first_camera_matrix,
                                  const Eigen::Matrix3d& second_camera_matrix,
                                  const Pose& second_from_first) {
  return second_camera_matrix.inverse().transpose() *
         EssentialMatrix(second_from_first) * first_camera_matrix.inverse();
}

std::string OpenCvYaml(const Calibration& calibration, const ExportPlan& plan) {
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  WriteHeader(fs, calibration, plan);
  for (int id : plan.eyes)
    WriteEye(fs, calibration.unit.eye(id), plan.lens_model);
  for (const ExportedPair& pair : plan.pairs) {
    WritePair(fs, calibration.unit, pair, plan.lens_model);
  }
  return fs.releaseAndGetString();
}

}  // namespace omma
