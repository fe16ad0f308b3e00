// The paper's baseline: Zhang's method per eye (cv::calibrateCamera with
// k1 k2 p1 p2 k3 as the paper, or the distortion of another lens model;
// cv::fisheye::calibrate for a fisheye model) on the exposures in which
// the eye sees enough whole markers, then a stereo calibration
// (cv::stereoCalibrate, or cv::fisheye::stereoCalibrate) of every
// adjacent pair on the exposures in which both eyes see enough common
// corners. A rig, where one is needed, chains pair extrinsics outward from
// the centre eye (or, when it cannot be calibrated, from the calibrated
// eye nearest the centre, named in solver.rig) along a maximum spanning
// tree of the neighbour graph, weighted by common corners (as the group
// did); independent pairs do not close loops, and the loop closures say by
// how much.
#ifndef OMMA_CALIB_ZHANG_PAIRS_H_
#define OMMA_CALIB_ZHANG_PAIRS_H_

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "model/calibration.h"
#include "model/dataset.h"

namespace omma {

struct ZhangPairsOptions {
  // Any model with an OpenCV counterpart (model/lens/lens_model.h): the
  // pinhole models through cv::calibrateCamera with the flags of their
  // terms.
  LensModelId lens_model;
  // Distortion terms of lens_model held at zero (names, as "k4"), through
  // OpenCV's CALIB_FIX_* flags: p1, p2 only together, s1..s4 only together.
  std::vector<std::string> fixed_distortion;
  int min_markers_per_view = 50;  // the paper's rule for an eye's views
  int min_views_per_eye = 3;      // Zhang needs three planes at least
  int min_common_corners = 20;    // per view of a pair
  int min_views_per_pair = 1;
  bool refine_pair_intrinsics = false;  // else CALIB_FIX_INTRINSIC
  int max_iterations = 100;
  // A fit whose reprojection RMS (per coordinate) exceeds this did not
  // find a camera (e.g. corners all at one pixel): the eye or pair is
  // reported as not calibrated instead of written.
  double max_rms_px = 10.0;
  int threads = 2;  // how fast only; not in the record

  // Throws std::invalid_argument naming the option.
  void Check() const;
};
// The triangulation a zhang-pairs calibration is measured with by default:
// the paper's average of its measurement unit's binoculars.
inline constexpr char kZhangPairsTriangulation[] = "avg-binocular";

// The zhang-pairs options record (docs/formats.md): every field but
// `threads`; read back with every key required and none unknown.
nlohmann::json ZhangPairsOptionsToJson(const ZhangPairsOptions& options);
ZhangPairsOptions ZhangPairsOptionsFromJson(const JsonNode& node);

// What a zhang-pairs run did besides the estimates (the record's summary).
struct ZhangPairsSummary {
  std::string library;   // "OpenCV 4.6.0"
  std::string per_eye;   // the OpenCV call and its terms
  std::string per_pair;  // the stereo call and whether intrinsics moved
  std::string rig;       // where the chained rig starts
  int rig_root_eye = 0;  // 0: no rig
  std::vector<int> rig_unreached_eyes;
};
nlohmann::json ZhangPairsSummaryToJson(const ZhangPairsSummary& summary);
ZhangPairsSummary ZhangPairsSummaryFromJson(const JsonNode& node);
// The options and the summary of a calibration zhang-pairs made;
// FormatError naming the calibration's file otherwise.
ZhangPairsOptions RecordedZhangPairsOptions(const Calibration& calibration);
ZhangPairsSummary RecordedZhangPairsSummary(const Calibration& calibration);

using ProgressFunction = std::function<void(const std::string&)>;

// Eyes and pairs that cannot be calibrated are marked so, with the reason,
// in the result; this function does not throw for them. The result's
// record holds the strategy "zhang-pairs", the options and the summary.
Calibration CalibrateZhangPairs(const Dataset& dataset,
                                const ZhangPairsOptions& options,
                                const ProgressFunction& progress = nullptr);

// Throws std::invalid_argument unless OpenCV's CALIB_FIX_* flags can hold
// the distortion terms `names` of `model` at zero: each a term of the
// model, p1 and p2 only together, s1..s4 only together.
void CheckOpenCvCanHold(LensModelId model,
                        const std::vector<std::string>& names);

class ViewIndex;

// Zhang's method for one eye (the per-eye half of zhang-pairs; also the
// global bundle adjustment's initialisation): cv::calibrateCamera on the
// eye's views with >= min_markers_per_view whole markers, started from
// `nominal`'s focal lengths and principal point, in options.lens_model. On
// failure the stats say why and the intrinsics are that start.
struct EyeZhangResult {
  EyeCalibration stats;
  EyeIntrinsics intrinsics;
};
EyeZhangResult CalibrateEyeZhang(const ViewIndex& index, const Eye& nominal,
                                 const ZhangPairsOptions& options);

}  // namespace omma

#endif  // OMMA_CALIB_ZHANG_PAIRS_H_
