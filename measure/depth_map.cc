#include "measure/depth_map.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "measure/depth_core.h"
#include "measure/depth_fusion.h"
#include "measure/depth_outliers.h"
#include "measure/depth_refinement.h"
#include "measure/depth_selection.h"
#include "measure/depth_sweep.h"
#include "measure/depth_triangulation.h"
#include "measure/sub_image_levels.h"
#include "model/parallel.h"

namespace omma {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since)
      .count();
}

// Steps 1-5 for reference eye `id` (the file comment of depth_map.h) into
// `depths`; false when the eye has nothing to match. `images` are the
// eyes' upright images centred on their means.
bool MatchReferenceEye(const Calibration& calibration, const Panorama& panorama,
                       const Triangulator& triangulator,
                       const std::vector<cv::Mat>& images, double dn_scale,
                       const DepthMapOptions& options, int id,
                       SweepWorkspace* work, EyeDepths* depths,
                       std::vector<PixelCorrespondence>* correspondences) {
  if (!panorama.eye(id).calibrated) return false;
  const ReferenceCore core = FindReferenceCore(
      calibration, panorama, images[static_cast<size_t>(id - 1)], id,
      options.window_half,
      std::max(options.window_half, options.fine_window_half));
  if (core.core.empty()) return false;
  std::vector<SweepPartner> partners =
      PrepareSweepPartners(core, panorama, triangulator, images);
  if (partners.empty()) return false;
  const InverseRangeHypotheses hypotheses = SpaceHypotheses(partners, options);
  CoarseSweep(core, hypotheses, work, &partners);
  std::vector<KeptPartners> kept =
      SelectPartners(core, partners, hypotheses.count, options,
                     std::pow(options.min_texture_dn * dn_scale, 2));
  const std::vector<RefinedMatches> refined =
      RefineMatches(core, partners, hypotheses, kept, work);
  RejectOutliersAndDepthEdges(core, hypotheses, refined, &kept);
  return TriangulateCore(calibration, core, partners, hypotheses, kept, refined,
                         options, depths, correspondences) > 0;
}

// The eyes' levels centred on each eye's mean: the ZNCC sums keep their
// precision.
std::vector<cv::Mat> CentredImages(const std::vector<cv::Mat>& levels) {
  std::vector<cv::Mat> images(levels.size());
  for (size_t i = 0; i < images.size(); ++i) {
    images[i] = levels[i] - cv::mean(levels[i])[0];
  }
  return images;
}

// The panorama maps of `out`, every pixel without a depth.
void InitialiseMaps(size_t methods, DepthMap* out) {
  const int size = out->panorama.geometry().size;
  for (size_t m = 0; m < methods; ++m) {
    out->range_mm.push_back(
        cv::Mat(size, size, CV_32FC1,
                cv::Scalar(std::numeric_limits<float>::quiet_NaN())));
  }
  out->confidence = cv::Mat::zeros(size, size, CV_32FC1);
  out->unit_n3 = cv::Mat::zeros(size, size, CV_16SC1);
  out->eyes_used = cv::Mat::zeros(size, size, CV_8UC1);
}

// Steps 1-6 for every eye, in parallel over the eyes (each with its own
// workspace), into `out`'s maps and correspondences; returns the number
// of eyes matched.
int MatchEyes(const Calibration& calibration,
              const std::vector<cv::Mat>& images, double dn_scale,
              const DepthMapOptions& options, const DepthProgress& say,
              DepthMap* out) {
  const int count = calibration.unit.EyeCount();
  const Triangulator triangulator(calibration);
  std::atomic<int> done{0}, matched_eyes{0};
  std::mutex mutex;
  std::vector<std::vector<PixelCorrespondence>> kept(
      static_cast<size_t>(count));
  const int report_every = std::max(1, count / 8);
  ParallelFor(static_cast<size_t>(count), options.threads, [&](size_t i) {
    const int id = static_cast<int>(i) + 1;
    EyeDepths depths;
    thread_local SweepWorkspace work;
    if (MatchReferenceEye(calibration, out->panorama, triangulator, images,
                          dn_scale, options, id, &work, &depths, &kept[i])) {
      FuseEyeDepths(out->panorama, id, depths, options.methods.size(), out);
      ++matched_eyes;
    }
    const int finished = ++done;
    if (finished % report_every == 0 || finished == count) {
      std::lock_guard<std::mutex> lock(mutex);
      say("matched " + std::to_string(finished) + "/" + std::to_string(count) +
          " eyes");
    }
  });
  for (auto& list : kept) {
    out->correspondences.insert(out->correspondences.end(), list.begin(),
                                list.end());
  }
  return matched_eyes;
}

}  // namespace

void DepthMapOptions::Check() const {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("depth map options: " + what);
  };
  if (!(min_range_mm > 0.0) || !(max_range_mm > min_range_mm)) {
    fail("expected 0 < min_range_mm < max_range_mm");
  }
  if (!(sweep_step_px > 0.0) || sweep_step_px > 4.0) {
    fail("sweep_step_px: expected (0, 4]");
  }
  if (window_half < 1 || window_half > 10) fail("window_half: expected 1..10");
  if (fine_window_half < window_half || fine_window_half > 15) {
    fail("fine_window_half: expected window_half..15");
  }
  if (!(min_zncc > -1.0 && min_zncc < 1.0)) fail("min_zncc: expected (-1, 1)");
  if (!(min_zncc_single >= min_zncc && min_zncc_single < 1.0)) {
    fail("min_zncc_single: expected [min_zncc, 1)");
  }
  if (!(min_texture_dn >= 0.0)) fail("min_texture_dn: expected >= 0");
  if (methods.empty()) fail("methods: expected at least one");
  for (TriangulationMethod m : methods) {
    if (m == TriangulationMethod::kBinocular) {
      fail(
          "methods: binocular is not a depth-map method (avg-binocular, "
          "nview)");
    }
  }
}

DepthMap ComputeDepthMap(const Calibration& calibration, const cv::Mat& raw,
                         const std::string& image_name, const cv::Mat& flat,
                         const std::string& flat_name,
                         const DepthMapOptions& options,
                         const DepthProgress& progress) {
  options.Check();
  const CameraUnit& unit = calibration.unit;
  const DepthProgress say = [&](const std::string& message) {
    if (progress) progress(message);
  };

  DepthMap out;
  out.methods = options.methods;
  auto start = std::chrono::steady_clock::now();
  const std::vector<cv::Mat> levels = FlatCorrectedSubImages(
      unit, raw, image_name, flat, flat_name, options.threads);
  out.panorama = Panorama(calibration, options.threads);
  const double dn_scale = raw.depth() == CV_16U ? 257.0 : 1.0;
  const std::vector<cv::Mat> images = CentredImages(levels);
  out.stats.seconds_cells = Seconds(start);
  const int size = out.panorama.geometry().size;
  say("panorama " + std::to_string(size) + " x " + std::to_string(size) +
      " px; matching " + std::to_string(unit.EyeCount()) + " eyes");

  start = std::chrono::steady_clock::now();
  InitialiseMaps(options.methods.size(), &out);
  out.stats.eyes_matched =
      MatchEyes(calibration, images, dn_scale, options, say, &out);
  out.stats.seconds_matching = Seconds(start);
  for (int id = 1; id <= unit.EyeCount(); ++id) {
    out.stats.panorama_pixels +=
        static_cast<int>(out.panorama.PixelsOf(id).size());
  }
  out.stats.matched_pixels = cv::countNonZero(out.eyes_used);

  start = std::chrono::steady_clock::now();
  // The blend reads the levels, not the centred ones.
  out.reconstructed =
      ReconstructImage(out.panorama, levels, out.range_mm[0], options.threads);
  out.stats.seconds_image = Seconds(start);
  return out;
}

}  // namespace omma
