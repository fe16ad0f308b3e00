// omma render-spot: a raw compound image of a laser spot, with its truth.
#include <gflags/gflags.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "cli/command.h"
#include "cli/flags.h"
#include "datasets-synthetic/spot_renderer.h"
#include "datasets-synthetic/synthetic_dataset.h"
#include "eval/distance_experiment.h"

DEFINE_int32(eye, 127,
             "render-spot: the spot lies near this eye's optical axis "
             "(the paper's experiment: 127, 25, 71).");
DEFINE_double(distance_mm, 3200.0,
              "render-spot: distance of the spot from the eye's optical "
              "centre, mm.");
DEFINE_double(spot_sigma_px, 1.5, "render-spot: spot PSF sigma, px.");
DEFINE_double(peak_signal_e, 20000.0,
              "render-spot: electrons at the spot centre (saturates above "
              "the 30000 e- full well).");

namespace omma::cli {

namespace {

int RunRenderSpot(const std::vector<std::string>&) {
  RequireFlag("truth", FLAGS_truth);
  RequireFlag("out", FLAGS_out);
  const CameraUnit unit = ReadTrueUnit(FLAGS_truth);
  if (FLAGS_eye < 1 || FLAGS_eye > unit.EyeCount()) {
    throw std::invalid_argument("--eye: expected 1.." +
                                std::to_string(unit.EyeCount()));
  }
  if (!(FLAGS_distance_mm > 0)) {
    throw std::invalid_argument("--distance_mm: expected a positive distance");
  }
  const Eigen::Vector3d point =
      ExperimentSpotPoint(unit, FLAGS_eye, FLAGS_distance_mm, FLAGS_offset_deg);
  SpotRenderConfig config;
  config.spot_sigma_px = FLAGS_spot_sigma_px;
  config.peak_signal_e = FLAGS_peak_signal_e;
  const uint64_t seed = FLAGS_seed >= 0 ? static_cast<uint64_t>(FLAGS_seed) : 1;
  const RenderedSpot spot = RenderSpots(unit, {point}, config, seed);
  WriteSpotImage(FLAGS_out, spot);
  std::printf(
      "spot at %.1f mm on eye %d's axis, rig (%.2f, %.2f, %.2f) mm, "
      "seen by %zu eyes\nwritten %s and %s\n",
      FLAGS_distance_mm, FLAGS_eye, point.x(), point.y(), point.z(),
      spot.views.size(), FLAGS_out.c_str(), SpotTruthPath(FLAGS_out).c_str());
  return 0;
}

}  // namespace

Command RenderSpotCommand() {
  Command command;
  command.name = "render-spot";
  command.summary = "render a laser spot into a raw compound image";
  command.usage =
      "omma render-spot --truth truth.json --out spot.png [--eye 127]\n"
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
