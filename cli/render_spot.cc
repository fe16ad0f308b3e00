// omma render-spot: a raw compound image of a laser spot, with its truth.
#include <gflags/gflags.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "cli/command.h"
#include "cli/flags.h"
#include "datasets-synthetic/spot_renderer.h"
#include "datasets-synthetic/synthetic_dataset.h"
#include "measure/spot_points.h"
#include "model/file_io.h"

DEFINE_int32(eye, 0,
             "render-spot: the spot lies near this eye's optical axis; 0: "
             "the centre eye (127 on the paper's unit; its experiment also "
             "uses 25 and 71).");
DEFINE_double(distance_mm, 3200.0,
              "render-spot: distance of the spot from the eye's optical "
              "centre, mm.");
DEFINE_double(spot_sigma_px, 1.5, "render-spot: spot PSF sigma, px.");
DEFINE_double(peak_signal_e, 20000.0,
              "render-spot: electrons at the spot centre (saturates above "
              "the 30000 e- full well).");

OMMA_FLAG_RANGE(eye, omma::NumberRange::AtLeast(0));
OMMA_FLAG_RANGE(distance_mm, omma::NumberRange::AboveAtMost(0.0, 1e7));
OMMA_FLAG_RANGE(spot_sigma_px, omma::NumberRange::In(0.1, 100.0));
OMMA_FLAG_RANGE(peak_signal_e, omma::NumberRange::AboveAtMost(0.0, 1e9));

namespace omma::cli {

namespace {

int RunRenderSpot(const std::vector<std::string>&) {
  RequireFlag("truth", FLAGS_truth);
  RequireFlag("out", FLAGS_out);
  CheckOutputAgainstInputs(FLAGS_out, {FLAGS_truth});
  CheckOutputAgainstInputs(SpotTruthPath(FLAGS_out), {FLAGS_truth});
  CheckOutputExtension(FLAGS_out, {".png"});
  CheckOutputFile(FLAGS_out);
  const CameraUnit unit = ReadTrueUnit(FLAGS_truth);
  const int eye = FLAGS_eye == 0 ? unit.Layout().CentreEyeId() : FLAGS_eye;
  if (eye > unit.EyeCount()) {
    throw std::invalid_argument(
        "--eye: eye " + std::to_string(eye) + " is not in " + FLAGS_truth +
        "'s unit (" + std::to_string(unit.EyeCount()) + " eyes, 1.." +
        std::to_string(unit.EyeCount()) + "; 0: the centre eye)");
  }
  const Eigen::Vector3d point =
      ExperimentSpotPoint(unit, eye, FLAGS_distance_mm, FLAGS_offset_deg);
  SpotRenderConfig config;
  config.spot_sigma_px = FLAGS_spot_sigma_px;
  config.peak_signal_e = FLAGS_peak_signal_e;
  const uint64_t seed = FLAGS_seed >= 0 ? static_cast<uint64_t>(FLAGS_seed) : 1;
  const RenderedSpot spot = RenderSpots(unit, {point}, config, seed);
  WriteSpotImage(FLAGS_out, spot);
  std::printf(
      "spot at %.1f mm on eye %d's axis, rig (%.2f, %.2f, %.2f) mm, "
      "seen by %zu eyes\nwritten %s and %s\n",
      FLAGS_distance_mm, eye, point.x(), point.y(), point.z(),
      spot.views.size(), FLAGS_out.c_str(), SpotTruthPath(FLAGS_out).c_str());
  return 0;
}

}  // namespace

Command RenderSpotCommand() {
  Command command;
  command.name = "render-spot";
  command.summary = "render a laser spot into a raw compound image";
  command.usage =
      "omma render-spot --truth truth.json --out spot.png [--eye N]\n"
      "                 [--distance_mm 3200] [--seed N]\n\n"
      "The paper's laser experiment: a spot --offset_deg off the optical\n"
      "axis of --eye (towards n3, so that the four eyes of its unit see\n"
      "it whole; 0 puts it on the axis) at --distance_mm, rendered\n"
      "through the true unit into every sub-image that sees it (Gaussian\n"
      "spot, dark background, photon and read noise, 16-bit PNG), with\n"
      "its truth beside it (spot.truth.json).";
  command.flags = {"truth",         "out",        "eye",
                   "distance_mm",   "offset_deg", "spot_sigma_px",
                   "peak_signal_e", "seed"};
  command.run = RunRenderSpot;
  return command;
}

}  // namespace omma::cli
