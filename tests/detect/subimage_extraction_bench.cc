// Speed of sub-image extraction on one raw image of the paper-default unit
// (5120 x 5120, 127 discs): FindSubImages with 1 and 2 threads, and
// CutUpright of every eye. With `--accuracy SEEDS`, instead, the accuracy
// over textured paper-default images in seven conditions (bit depth, PSF
// blur, black print, background of the mostly dark discs), SEEDS images
// each. Run by scripts/bench-subimages; not a test.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "datasets-synthetic/synthetic_config.h"
#include "detect/subimage_extraction.h"
#include "model/statistics.h"
#include "tests/detect/synthetic_raw_image.h"

namespace omma {
namespace {

constexpr int kRepeats = 5;

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

struct Timing {
  double wall_s = 0.0;
  double cpu_s = 0.0;  // process CPU time, all threads
};

// Medians over kRepeats runs. On a shared machine the CPU time of a
// single-threaded run is the better measure of the work.
template <typename Fn>
Timing MedianTiming(const Fn& fn) {
  std::vector<double> wall;
  std::vector<double> cpu;
  for (int i = 0; i < kRepeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const std::clock_t cpu_start = std::clock();
    fn();
    cpu.push_back(static_cast<double>(std::clock() - cpu_start) /
                  CLOCKS_PER_SEC);
    wall.push_back(Seconds(std::chrono::steady_clock::now() - start));
  }
  return {UpperMedian(std::move(wall)), UpperMedian(std::move(cpu))};
}

void Bench(const ShellLayout& layout, bool textured) {
  testing::RawImageSpec spec;
  spec.shift_px = {3.3, -2.1};
  spec.rotation_deg = 0.3;
  spec.textured = textured;
  const cv::Mat raw = testing::RenderRawImage(layout, spec);
  SubImageMap map;
  for (int threads : {1, 2}) {
    SubImageSearchOptions options;
    options.threads = threads;
    const Timing t =
        MedianTiming([&] { map = FindSubImages(raw, layout, options); });
    std::printf(
        "%s %d x %d, %d thread%s: FindSubImages %.1f ms wall, %.1f ms "
        "CPU (%zu of %d discs found)\n",
        textured ? "textured" : "flat field", raw.cols, raw.rows, threads,
        threads > 1 ? "s" : "", 1e3 * t.wall_s, 1e3 * t.cpu_s,
        map.discs.size() - map.missing_eyes.size(), layout.EyeCount());
  }
  const Timing cut = MedianTiming([&] {
    for (const NominalEye& eye : layout.Eyes()) {
      CutUpright(raw, eye.sub_image, map.disc(eye.id));
    }
  });
  std::printf("  CutUpright of all %d eyes: %.1f ms wall, %.1f ms CPU\n",
              layout.EyeCount(), 1e3 * cut.wall_s, 1e3 * cut.cpu_s);
}

struct Condition {
  int bit_depth;
  double blur_px;
  double black;
  double background;
};

// Found, missed and misplaced discs and the worst centre and radius errors
// against the truth over `seeds` images of one condition.
void Accuracy(const ShellLayout& layout, const Condition& c, int seeds) {
  int missing = 0;
  int misplaced = 0;
  size_t blobs = 0;
  double worst_centre = 0.0;
  double worst_radius = 0.0;
  double worst_shift = 0.0;
  double worst_rotation_deg = 0.0;
  for (int seed = 100; seed < 100 + seeds; ++seed) {
    testing::RawImageSpec spec;
    spec.shift_px = {3.3, -2.1};
    spec.rotation_deg = 0.3;
    spec.disc_radius_px = 189.4;
    spec.textured = true;
    spec.bit_depth = c.bit_depth;
    spec.blur_sigma_px = c.blur_px;
    spec.black_reflectance = c.black;
    spec.background_reflectance = c.background;
    if (c.bit_depth == 8) {
      spec.pedestal_dn = 6.0;
      spec.white_dn = 220.0;
      spec.noise_dn = 1.5;
    }
    spec.seed = static_cast<unsigned>(seed);
    testing::RawImageTruth truth;
    const cv::Mat raw = testing::RenderRawImage(layout, spec, &truth);
    SubImageSearchOptions options;
    options.threads = 2;
    const SubImageMap map = FindSubImages(raw, layout, options);
    missing += static_cast<int>(map.missing_eyes.size());
    misplaced += static_cast<int>(map.misplaced_eyes.size());
    blobs += map.unmatched_blobs.size();
    worst_shift =
        std::max(worst_shift, (map.mounting.shift_px - spec.shift_px).norm());
    worst_rotation_deg = std::max(
        worst_rotation_deg,
        std::abs(map.mounting.rotation_rad * 180.0 / M_PI - spec.rotation_deg));
    for (const FoundDisc& disc : map.discs) {
      if (disc.status == DiscStatus::kNotFound) continue;
      worst_centre = std::max(
          worst_centre, (disc.centre_px - truth.centres[disc.eye - 1]).norm());
      worst_radius =
          std::max(worst_radius, std::abs(disc.radius_px - truth.radius_px));
    }
  }
  std::printf(
      "%2d-bit, blur %.1f px, black %.2f, background %.2f: %d of %d "
      "discs missed, %d misplaced, %zu blobs; worst errors: centre %.3f px, "
      "radius %.3f px, mounting shift %.4f px, rotation %.5f deg\n",
      c.bit_depth, c.blur_px, c.black, c.background, missing,
      seeds * layout.EyeCount(), misplaced, blobs, worst_centre, worst_radius,
      worst_shift, worst_rotation_deg);
}

}  // namespace
}  // namespace omma

int main(int argc, char** argv) {
  const omma::SyntheticConfig config = omma::ReadSyntheticConfig(
      std::string(OMMA_CONFIG_DIR) + "/paper-default.json");
  const omma::ShellLayout layout(config.shell, config.sensor);
  if (argc == 3 && std::string(argv[1]) == "--accuracy") {
    const int seeds = std::max(1, std::atoi(argv[2]));
    const omma::Condition conditions[] = {
        {16, 0.0, 0.06, 0.0}, {8, 0.0, 0.06, 0.0}, {16, 1.5, 0.06, 0.0},
        {8, 1.5, 0.06, 0.0},  {16, 1.0, 0.0, 0.0}, {8, 1.0, 0.0, 0.15},
        {16, 2.5, 0.03, 0.1}};
    for (const omma::Condition& c : conditions) {
      omma::Accuracy(layout, c, seeds);
    }
    return 0;
  }
  omma::Bench(layout, false);
  omma::Bench(layout, true);
  return 0;
}
