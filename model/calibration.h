// A calibration result, whatever the strategy: the estimated unit (per-eye
// intrinsics and eye_from_rig), per-eye and per-pair statistics, the pair
// extrinsics, what could not be calibrated and why, and solver information.
// measure/ and eval/ read only this type, never the solvers.
//
// File format "omma.calibration" v1 (docs/formats.md).
#ifndef OMMA_MODEL_CALIBRATION_H_
#define OMMA_MODEL_CALIBRATION_H_

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "model/board.h"
#include "model/camera_unit.h"
#include "model/eye_parameters.h"
#include "model/file_io.h"
#include "model/pose.h"

namespace omma {

// Reprojection RMS everywhere in omma is per residual component:
//   sqrt(sum over corners of (dx^2 + dy^2) / (2 * corners)),
// so that it compares directly with the per-coordinate noise sigma.
struct ViewResidual {
  int exposure = 0;
  int corners = 0;
  double rms_px = 0.0;
};

// One-sigma uncertainties of an eye's parameters, where the method gives
// them, in the layout of model/eye_parameters.h: the intrinsics in the
// order of the eye's lens model, then the pose as a rotation vector w
// (rad) in the rig frame, rig_from_eye -> exp(w) * rig_from_eye, and the
// eye centre in the rig (mm).
// `covariance`, when present, is the joint covariance of all of them
// (dimension = intrinsics + 6, 15 for opencv5), row-major: over a narrow
// field the principal point and the rotation are strongly correlated, so
// the sigmas alone overstate the uncertainty of rays.
struct EyeUncertainty {
  std::vector<double> intrinsics;  // the lens model's parameter count
  std::array<double, 3> rotation_rad{};
  std::array<double, 3> position_mm{};
  std::vector<double> covariance;  // empty or dimension x dimension

  EyeParameterLayout Layout() const {
    return EyeParameterLayout::WithIntrinsics(
        static_cast<int>(intrinsics.size()));
  }
  double Sigma(int k) const;  // parameter k of the layout
  // The covariance, or diag(sigma^2) when there is none.
  double Covariance(int i, int j) const;
};

// The cross-covariance E[(a - a_hat)(b - b_hat)^T] of two eyes'
// parameters (the layout of EyeUncertainty), row-major, rows for eye
// `first` (first < second): first's dimension x second's. The rig's gauge
// and the shared board poses correlate the eyes: the relative pose of two
// neighbours is known far better than either eye's pose, and only the
// joint covariance says so.
struct EyeCrossCovariance {
  int first = 0;
  int second = 0;
  std::vector<double> covariance;
};

struct EyeCalibration {
  int id = 0;
  bool calibrated = false;
  std::string failure;  // why not, when !calibrated
  int views_used = 0;
  int corners_used = 0;
  int corners_rejected = 0;  // outliers removed by the method
  double rms_px = 0.0;
  std::vector<ViewResidual> views;
  std::optional<EyeUncertainty> uncertainty;
};

// Extrinsics of an adjacent pair (first < second): second_from_first maps
// points in the first eye's frame to the second eye's frame.
struct PairCalibration {
  int first = 0;
  int second = 0;
  bool calibrated = false;
  std::string failure;
  Pose second_from_first;
  int views_used = 0;
  int common_corners = 0;
  double rms_px = 0.0;
};

// What a calibration holds, whatever method made it; measurement and
// evaluation read this, never the method's name.
//   kRig:   every calibrated eye's eye_from_rig in one rig frame; the pair
//           extrinsics are derived from it (loops close exactly), and any
//           two eyes are related through the rig.
//   kPairs: per-pair stereo extrinsics, each its own estimate; the rig in
//           `unit` is chained from them for reference only, so adjacent
//           eyes are related through their pair and others through the
//           chained rig.
enum class ExtrinsicsKind { kRig, kPairs };
const char* ExtrinsicsKindName(ExtrinsicsKind kind);  // "rig", "pairs"

// The rig frame of a calibration's eye_from_rig poses, in words, and the
// eyes that have no estimated pose (kept at nominal).
struct RigFrame {
  std::string description;
  std::vector<int> eyes_without_pose;  // ascending
};

// One exposure's estimated board pose in the rig frame, where the method
// estimates one pose per exposure (global): with the eyes' estimates it
// reproduces every corner's residual without re-solving (omma inspect).
struct BoardPoseEstimate {
  int exposure = 0;
  Pose rig_from_board;
};

// How a calibration was made: the strategy that made it (its name in
// calib/strategy.h's registry), the strategy's options record and its
// summary of the solve. The strategy writes both objects from its typed
// structs and reads them back whole (calib/strategy.h RecordedOptions),
// so that whatever re-solves (inspect's cross-validation) uses exactly
// the options that made the calibration. Files before the record
// ("omma.calibration" v1) read with `strategy` from the method and null
// objects; a calibration no strategy made (the truth as a calibration) has
// an empty strategy and null objects.
struct SolveRecord {
  std::string strategy;  // "global", "zhang-pairs", ...
  // The triangulation the strategy's calibrations are measured with by
  // default (measure/triangulation.h's names; "" when no strategy made
  // it): reports and figures show each calibration with it.
  std::string triangulation;
  nlohmann::json options;
  nlohmann::json summary;
  // The file the record was read from, for messages ("" in memory).
  std::string source;
  bool HasOptions() const { return options.is_object(); }
};

struct Calibration {
  std::string method;   // "zhang-pairs", "global", ... (reports only)
  std::string dataset;  // the dataset folder it came from
  ExtrinsicsKind extrinsics = ExtrinsicsKind::kRig;
  RigFrame rig_frame;
  CameraUnit unit;  // estimates; uncalibrated eyes keep nominal
  std::vector<EyeCalibration> eyes;    // index id - 1
  std::vector<PairCalibration> pairs;  // sorted by (first, second)
  // Where the method gives them: for every pair of eyes that can share a
  // measurement unit (ShellLayout::UnitPairs), sorted by (first, second).
  std::vector<EyeCrossCovariance> cross_covariances;
  // Where the method gives them (global): the board pose of every exposure
  // it used, ascending by exposure, and the board's estimated warp. Empty
  // for per-view methods (zhang-pairs), whose board poses are per eye.
  std::vector<BoardPoseEstimate> board_poses;
  BoardWarp board_warp;
  SolveRecord record;

  const EyeCalibration& eye(int id) const { return eyes.at(id - 1); }
  // The pair (a, b) in either order, or null.
  const PairCalibration* FindPair(int a, int b) const;
  // The board pose of an exposure, or null.
  const BoardPoseEstimate* FindBoardPose(int exposure) const;
  // b_from_a from the pair table (inverted when a > b); empty when the pair
  // is missing or uncalibrated.
  std::optional<Pose> PairPose(int a, int b) const;
  // Cov(parameter i of eye a, parameter j of eye b): the eye's own joint
  // covariance when a == b, the stored cross-covariance otherwise; nullopt
  // when the calibration does not give it.
  std::optional<double> ParameterCovariance(int a, int i, int b, int j) const;
  // The eye is calibrated and its eye_from_rig was estimated.
  bool HasRigPose(int id) const;
  int CalibratedEyeCount() const;
  int CalibratedPairCount() const;
  // Overall reprojection RMS over every calibrated eye's corners.
  double ReprojectionRms() const;
};

// The calibration that is exactly `unit`: every eye calibrated to its
// values, a rig (kRig) and every adjacent pair from it; the floor of every
// study.
Calibration CalibrationFromUnit(const CameraUnit& unit,
                                const std::string& method = "truth");

// Closure of a triangle of mutually adjacent eyes a < b < c through the pair
// table: (c_from_a)^-1 * c_from_b * b_from_a, identity for a consistent rig.
struct LoopClosure {
  int a = 0, b = 0, c = 0;
  double rotation_rad = 0.0;
  double translation_mm = 0.0;
};
// Every triangle of the layout whose three pairs are calibrated.
std::vector<LoopClosure> TriangleLoopClosures(const Calibration& calibration);

nlohmann::json CalibrationToJson(const Calibration& calibration);
Calibration CalibrationFromJson(const JsonNode& node);
void WriteCalibration(const std::string& path, const Calibration& calibration);
Calibration ReadCalibration(const std::string& path);

}  // namespace omma

#endif  // OMMA_MODEL_CALIBRATION_H_
