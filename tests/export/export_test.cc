// The exports read back by the tools they are for (OpenCV here; mrcal and
// Kalibr's YAML in check_exports.py) and checked against omma's own
// projection.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/LU>
#include <cmath>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "export/calibration_export.h"
#include "export/export_plan.h"
#include "export/kalibr_export.h"
#include "export/lens_export.h"
#include "export/mrcal_export.h"
#include "export/opencv_export.h"
#include "export/text_numbers.h"
#include "model/file_io.h"
#include "tests/export/export_test_util.h"

namespace omma {
namespace {

// cv::projectPoints against omma's projection: the same formulas in
// double precision; both differ only by round-off (f ~ 1550 px times a
// few 1e-16).
constexpr double kProjectionTolerancePx = 1e-9;
// Pose entries read back from the YAML: written with 16 decimals.
constexpr double kPoseTolerance = 1e-13;
// The epipolar residual |x2^T F x1| / |(F x1)_xy|: the distance (px) of x2
// from x1's epipolar line, round-off only.
constexpr double kEpipolarTolerancePx = 1e-7;
// A refit without k3 may cost this much (px) for the test unit's
// |k3| <= 115: what r^2 and r^4 leave of r^6 over the disc, measured at
// 0.0021-0.0040 px for |k3| 65-115 (dropping k3 alone: ~20 times more).
constexpr double kRefitErrorPx = 5e-3;
// The fit's maximum is over 360 rim points 1 deg apart; between them the
// error differs by far less than this fraction.
constexpr double kRimSampleRelativeTolerance = 1e-3;

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

Eigen::MatrixXd FromMat(const cv::Mat& m) {
  Eigen::MatrixXd out(m.rows, m.cols);
  for (int r = 0; r < m.rows; ++r) {
    for (int c = 0; c < m.cols; ++c) out(r, c) = m.at<double>(r, c);
  }
  return out;
}

class ExportTest : public ::testing::Test {
 protected:
  ExportTest()
      : calibration_(testing::ExportTestCalibration()),
        dir_(std::filesystem::path(::testing::TempDir()) /
             ("omma_export_tests_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(dir_);
  }
  ~ExportTest() override {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  std::string Path(const std::string& name) const {
    return (dir_ / name).string();
  }

  Calibration calibration_;
  std::filesystem::path dir_;
};

// Projects `points` (rig frame) with the eye node's camera matrix,
// distortion, R and T as a user of the file would, and compares with
// omma's CameraUnit projection.
void ExpectOpenCvProjectsLikeOmma(const cv::FileNode& node, const Eye& eye,
                                  const std::vector<Eigen::Vector3d>& points) {
  cv::Mat camera_matrix, distortion, rotation, translation, rvec;
  node["camera_matrix"] >> camera_matrix;
  node["distortion_coefficients"] >> distortion;
  node["R"] >> rotation;
  node["T"] >> translation;
  cv::Rodrigues(rotation, rvec);
  std::vector<cv::Point3d> object;
  for (const Eigen::Vector3d& p : points)
    object.emplace_back(p.x(), p.y(), p.z());
  std::vector<cv::Point2d> image;
  cv::projectPoints(object, rvec, translation, camera_matrix, distortion,
                    image);
  ASSERT_EQ(image.size(), points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const std::optional<Eigen::Vector2d> omma =
        eye.intrinsics.Project(eye.eye_from_rig * points[i]);
    ASSERT_TRUE(omma.has_value());
    EXPECT_NEAR(image[i].x, omma->x(), kProjectionTolerancePx)
        << "eye " << eye.id << " point " << i;
    EXPECT_NEAR(image[i].y, omma->y(), kProjectionTolerancePx)
        << "eye " << eye.id << " point " << i;
  }
}

TEST_F(ExportTest, OpenCvEyesProjectLikeOmma) {
  const std::string path = Path("calib.yaml");
  const ExportResult result =
      ExportCalibration(calibration_, ExportFormat::kOpenCv, path);
  cv::FileStorage fs(path, cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<std::string>(fs["lens_model"]), "opencv5");
  EXPECT_EQ(static_cast<std::string>(fs["omma_version"]), OMMA_VERSION);
  EXPECT_TRUE(Contains(fs["rig_frame"], "shell frame"));
  std::vector<int> ids, skipped;
  fs["eye_ids"] >> ids;
  fs["eyes_skipped"] >> skipped;
  EXPECT_EQ(ids.size(), 18u);
  EXPECT_EQ(skipped, std::vector<int>{testing::kUncalibratedEye});
  EXPECT_EQ(ids, result.plan.eyes);
  for (int id : ids) {
    const cv::FileNode node = fs[OpenCvEyeNode(id)];
    ASSERT_FALSE(node.empty()) << id;
    const Eye& eye = calibration_.unit.eye(id);
    EXPECT_EQ(static_cast<int>(node["id"]), id);
    cv::Mat distortion;
    node["distortion_coefficients"] >> distortion;
    EXPECT_EQ(distortion.rows, 1);
    EXPECT_EQ(distortion.cols, 5);
    EXPECT_EQ(distortion.at<double>(0, 4), eye.intrinsics.parameters()[kK3]);
    cv::Size size;
    node["image_size"] >> size;
    EXPECT_EQ(size,
              cv::Size(eye.sub_image.window_size, eye.sub_image.window_size));
    ExpectOpenCvProjectsLikeOmma(
        node, eye, testing::RigPointsSeenBy(calibration_.unit, id));
  }
  EXPECT_TRUE(fs[OpenCvEyeNode(testing::kUncalibratedEye)].empty());
}

TEST_F(ExportTest, OpenCvPairsHoldTheirPoseAndEpipolarGeometry) {
  const std::string path = Path("calib.yaml");
  const ExportResult result =
      ExportCalibration(calibration_, ExportFormat::kOpenCv, path);
  cv::FileStorage fs(path, cv::FileStorage::READ);
  const cv::FileNode pair_ids = fs["pair_ids"];
  ASSERT_EQ(pair_ids.size(), result.plan.pairs.size());
  // 42 adjacent pairs of 2 rings, less those of the uncalibrated ring-1 eye.
  EXPECT_EQ(result.plan.pairs.size() + result.plan.skipped_pairs.size(), 42u);
  EXPECT_GE(result.plan.skipped_pairs.size(), 3u);
  for (size_t i = 0; i < pair_ids.size(); ++i) {
    std::vector<int> ids;
    pair_ids[static_cast<int>(i)] >> ids;
    ASSERT_EQ(ids.size(), 2u);
    const int first = ids[0], second = ids[1];
    const cv::FileNode node = fs[OpenCvPairNode(first, second)];
    ASSERT_FALSE(node.empty()) << first << "-" << second;
    cv::Mat r, t, e, f;
    node["R"] >> r;
    node["T"] >> t;
    node["E"] >> e;
    node["F"] >> f;
    const Pose expected = *calibration_.PairPose(first, second);
    EXPECT_LT((FromMat(r) - expected.RotationMatrix()).norm(), kPoseTolerance);
    EXPECT_LT((FromMat(t) - expected.translation()).norm(), kPoseTolerance);

    // x2^T F x1 = 0 for the undistorted upright pixels of one point.
    const Eigen::Matrix3d fundamental = FromMat(f);
    const Eye& eye1 = calibration_.unit.eye(first);
    const Eye& eye2 = calibration_.unit.eye(second);
    const Eigen::Matrix3d camera1 =
        LensForExport(eye1.intrinsics, LensModel::kOpenCv5).CameraMatrix();
    const Eigen::Matrix3d camera2 =
        LensForExport(eye2.intrinsics, LensModel::kOpenCv5).CameraMatrix();
    for (const Eigen::Vector3d& rig :
         testing::RigPointsSeenBy(calibration_.unit, first)) {
      const Eigen::Vector3d in1 = eye1.eye_from_rig * rig;
      const Eigen::Vector3d in2 = expected * in1;
      const Eigen::Vector3d x1 = camera1 * (in1 / in1.z());
      const Eigen::Vector3d x2 = camera2 * (in2 / in2.z());
      const Eigen::Vector3d line = fundamental * x1;
      EXPECT_LT(std::abs(x2.dot(line)) / line.head<2>().norm(),
                kEpipolarTolerancePx)
          << first << "-" << second;
      // E relates the normalised coordinates the same way.
      EXPECT_LT(std::abs((in2 / in2.z()).dot(FromMat(e) * (in1 / in1.z()))),
                kEpipolarTolerancePx / eye2.intrinsics.fx())
          << first << "-" << second;
    }
  }
}

TEST_F(ExportTest, UnmodelledTermsExportAsOpenCv12AndKalibrRefusesThem) {
  constexpr int kEye = 5;
  EyeIntrinsics::Unmodelled& terms =
      calibration_.unit.mutable_eye(kEye).intrinsics.mutable_unmodelled();
  terms = {0.01, -0.02, 0.03, 1e-3, -2e-3, 5e-4, 1e-3};
  const std::string path = Path("calib12.yaml");
  ExportCalibration(calibration_, ExportFormat::kOpenCv, path);
  cv::FileStorage fs(path, cv::FileStorage::READ);
  EXPECT_EQ(static_cast<std::string>(fs["lens_model"]), "opencv12");
  for (int id : {1, kEye}) {
    const cv::FileNode node = fs[OpenCvEyeNode(id)];
    cv::Mat distortion;
    node["distortion_coefficients"] >> distortion;
    EXPECT_EQ(distortion.cols, 12);
    ExpectOpenCvProjectsLikeOmma(
        node, calibration_.unit.eye(id),
        testing::RigPointsSeenBy(calibration_.unit, id));
  }
  EXPECT_THROW(LensForExport(calibration_.unit.eye(kEye).intrinsics,
                             LensModel::kOpenCv5),
               std::invalid_argument);
  try {
    ExportCalibration(calibration_, ExportFormat::kKalibr, Path("k.yaml"));
    ADD_FAILURE() << "expected kalibr to refuse opencv12";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "opencv12")) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(Path("k.yaml")));
}

TEST(RadtanFitTest, RefittingK1K2CostsFarLessThanDroppingK3) {
  const CameraUnit unit = testing::ExportTestUnit();
  for (const Eye& eye : unit.eyes()) {
    const RadtanFit fit = FitRadtan(eye);
    const EyeIntrinsics::Parameters& p = eye.intrinsics.parameters();
    EXPECT_EQ(fit.k3_dropped, p[kK3]);
    EXPECT_EQ(fit.coefficients[2], p[kP1]);
    EXPECT_EQ(fit.coefficients[3], p[kP2]);
    EXPECT_LT(fit.max_error_px, kRefitErrorPx) << "eye " << eye.id;
    // Dropping k3 alone moves the rim by about f |k3| r^7.
    EyeIntrinsics::Parameters dropped = p;
    dropped[kK3] = 0.0;
    EyeIntrinsics::Parameters refitted = p;
    refitted[kK1] = fit.coefficients[0];
    refitted[kK2] = fit.coefficients[1];
    refitted[kK3] = 0.0;
    double drop_error = 0.0, refit_error = 0.0;
    const Eigen::Vector2d centre = eye.sub_image.UprightCentre();
    for (int k = 0; k < 97; ++k) {  // off the fit's own rim sample
      const double angle = 2 * M_PI * (k + 0.5) / 97;
      const Eigen::Vector2d rim =
          centre + eye.sub_image.radius_px *
                       Eigen::Vector2d(std::cos(angle), std::sin(angle));
      const Eigen::Vector3d ray = *eye.intrinsics.Unproject(rim);
      drop_error = std::max(
          drop_error, (*EyeIntrinsics(dropped).Project(ray) - rim).norm());
      refit_error = std::max(
          refit_error, (*EyeIntrinsics(refitted).Project(ray) - rim).norm());
    }
    EXPECT_LE(refit_error,
              fit.max_error_px * (1.0 + kRimSampleRelativeTolerance))
        << "eye " << eye.id;
    EXPECT_GT(drop_error, 10 * fit.max_error_px) << "eye " << eye.id;
  }
}

TEST_F(ExportTest, KalibrRefusesAK3TheRefitCannotAbsorb) {
  calibration_.unit.mutable_eye(3).intrinsics.mutable_parameters()[kK3] = 3e4;
  ExportOptions options;
  try {
    ExportCalibration(calibration_, ExportFormat::kKalibr, Path("k.yaml"),
                      options);
    ADD_FAILURE() << "expected the refit to be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "eye 3")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "--kalibr_max_refit_px")) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(Path("k.yaml")));
  options.kalibr_max_refit_px = 10.0;
  const ExportResult result = ExportCalibration(
      calibration_, ExportFormat::kKalibr, Path("k.yaml"), options);
  EXPECT_EQ(result.radtan_fits.size(), 18u);
  EXPECT_TRUE(std::filesystem::exists(Path("k.yaml")));
}

TEST_F(ExportTest, KalibrCamchainListsEyesInIdOrderInMetres) {
  const ExportPlan plan = PlanExport(calibration_);
  const KalibrCamchain chain = KalibrCamchainYaml(calibration_, plan);
  const std::string& yaml = chain.yaml;
  EXPECT_TRUE(Contains(yaml, "cam0:\n  camera_model: pinhole\n")) << yaml;
  EXPECT_TRUE(Contains(yaml, "cam17:\n  T_cn_cnm1:\n")) << yaml;
  EXPECT_FALSE(Contains(yaml, "cam18:"));
  EXPECT_TRUE(Contains(yaml, "  omma_eye_id: 8\n"));  // cam6: after 7's gap
  EXPECT_FALSE(Contains(yaml, "  omma_eye_id: 7\n"));
  EXPECT_TRUE(Contains(yaml, "  distortion_model: radtan\n"));
  // cam1's translation column is eye 2's pose relative to eye 1, metres.
  const Pose t10 = calibration_.unit.EyeBFromEyeA(1, 2);
  EXPECT_TRUE(
      Contains(yaml, ", " + FloatText(t10.translation().x() * 1e-3) + "]\n"))
      << yaml;
}

TEST_F(ExportTest, MrcalFolderHasOneModelPerEye) {
  const std::string folder = Path("mrcal");
  const ExportResult result =
      ExportCalibration(calibration_, ExportFormat::kMrcal, folder);
  EXPECT_EQ(result.files.size(), 18u);
  // Every output folder also holds omma's marker (docs/formats.md).
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(".", 0) != 0) names.insert(name);
  }
  EXPECT_EQ(names.size(), 18u);
  EXPECT_TRUE(names.count("eye_001.cameramodel"));
  EXPECT_TRUE(names.count("eye_019.cameramodel"));
  EXPECT_FALSE(names.count(MrcalFileName(testing::kUncalibratedEye)));
  const std::string model = ReadFileToString(folder + "/" + MrcalFileName(19));
  EXPECT_TRUE(Contains(model, "'lensmodel': 'LENSMODEL_OPENCV5',")) << model;
  EXPECT_TRUE(Contains(model, "'imagersize': [384, 384],")) << model;
  EXPECT_TRUE(Contains(model, "millimetres")) << model;

  // A second export replaces the folder as a whole.
  calibration_.eyes[0].calibrated = false;
  EXPECT_THROW(ExportCalibration(calibration_, ExportFormat::kMrcal, folder),
               FormatError);  // not without --force
  ExportOptions force;
  force.force = true;
  ExportCalibration(calibration_, ExportFormat::kMrcal, folder, force);
  EXPECT_FALSE(std::filesystem::exists(folder + "/eye_001.cameramodel"));
  EXPECT_TRUE(std::filesystem::exists(folder + "/eye_002.cameramodel"));
}

TEST_F(ExportTest, PlanSkipsEyesWithoutIntrinsicsOrPoseAndSaysWhy) {
  constexpr int kUnreached = 9;
  calibration_.extrinsics = ExtrinsicsKind::kPairs;
  calibration_.rig_frame.eyes_without_pose = {kUnreached};
  calibration_.rig_frame.description = "chained from eye 19";
  calibration_.pairs[0].calibrated = false;
  calibration_.pairs[0].failure = "no common view";
  const ExportPlan plan = PlanExport(calibration_);
  ASSERT_EQ(plan.skipped_eyes.size(), 2u);
  EXPECT_EQ(plan.skipped_eyes[0].id, testing::kUncalibratedEye);
  EXPECT_TRUE(Contains(plan.skipped_eyes[0].reason, "too few views"));
  EXPECT_EQ(plan.skipped_eyes[1].id, kUnreached);
  EXPECT_TRUE(Contains(plan.skipped_eyes[1].reason, "eyes_without_pose"));
  for (const ExportedPair& p : plan.pairs) {
    EXPECT_NE(p.first, kUnreached);
    EXPECT_NE(p.second, kUnreached);
    EXPECT_NE(p.first, testing::kUncalibratedEye);
    EXPECT_NE(p.second, testing::kUncalibratedEye);
  }
  bool failed_pair_listed = false;
  for (const SkippedPair& p : plan.skipped_pairs) {
    failed_pair_listed |= p.first == calibration_.pairs[0].first &&
                          p.second == calibration_.pairs[0].second &&
                          Contains(p.reason, "no common view");
  }
  EXPECT_TRUE(failed_pair_listed);
  EXPECT_TRUE(Contains(RigFrameDescription(calibration_), "chained"));

  ExportResult result;
  result.plan = plan;
  result.out = "x.yaml";
  const std::string text = FormatExportResult(result);
  EXPECT_TRUE(Contains(text, "eyes skipped (2): 7 9")) << text;

  for (EyeCalibration& e : calibration_.eyes) e.calibrated = false;
  EXPECT_THROW(PlanExport(calibration_), std::invalid_argument);
}

TEST(ExportFormatTest, NamesRoundTripAndUnknownOnesAreListed) {
  for (ExportFormat f :
       {ExportFormat::kOpenCv, ExportFormat::kKalibr, ExportFormat::kMrcal}) {
    EXPECT_EQ(ExportFormatFromName(ExportFormatName(f)), f);
  }
  try {
    ExportFormatFromName("colmap");
    ADD_FAILURE() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(Contains(e.what(), "opencv, kalibr, mrcal")) << e.what();
  }
  ExportOptions options;
  options.kalibr_max_refit_px = -1.0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

TEST(FloatTextTest, EveryReaderSeesAFloatThatRoundTrips) {
  EXPECT_EQ(FloatText(1.0), "1.0");
  EXPECT_EQ(FloatText(-2.5), "-2.5");
  EXPECT_EQ(FloatText(1e-5), "1.0e-05");
  EXPECT_EQ(FloatText(1.5e20), "1.5e+20");
  EXPECT_EQ(FloatText(0.0), "0.0");
  for (double x : {0.1, 1.0 / 3.0, -1550.123456789, 6.02214076e23}) {
    EXPECT_EQ(std::stod(FloatText(x)), x) << FloatText(x);
  }
  EXPECT_THROW(FloatText(NAN), std::invalid_argument);
  EXPECT_EQ(FloatListText({1.0, 2.0}), "[1.0, 2.0]");
}

}  // namespace
}  // namespace omma
