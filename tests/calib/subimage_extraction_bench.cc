// Speed of sub-image extraction on one raw image of the paper-default unit
// (5120 x 5120, 127 discs): FindSubImages with 1 and 2 threads, and
// CutUpright of every eye. Run by scripts/bench-subimages; not a test.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "calib/subimage_extraction.h"
#include "datasets-synthetic/synthetic_config.h"
#include "tests/calib/synthetic_raw_image.h"

namespace omma {
namespace {

constexpr int kRepeats = 5;

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

template <typename Fn>
double MedianSeconds(const Fn& fn) {
  std::vector<double> times;
  for (int i = 0; i < kRepeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    fn();
    times.push_back(Seconds(std::chrono::steady_clock::now() - start));
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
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
    const double seconds =
        MedianSeconds([&] { map = FindSubImages(raw, layout, options); });
    std::printf(
        "%s %d x %d, %d thread%s: FindSubImages %.1f ms (%zu of %d "
        "discs found)\n",
        textured ? "textured" : "flat field", raw.cols, raw.rows, threads,
        threads > 1 ? "s" : "", 1e3 * seconds,
        map.discs.size() - map.missing_eyes.size(), layout.EyeCount());
  }
  const double cut = MedianSeconds([&] {
    for (const NominalEye& eye : layout.Eyes()) {
      CutUpright(raw, eye.sub_image, map.disc(eye.id));
    }
  });
  std::printf("  CutUpright of all %d eyes (1 thread): %.1f ms\n",
              layout.EyeCount(), 1e3 * cut);
}

}  // namespace
}  // namespace omma

int main() {
  const omma::SyntheticConfig config = omma::ReadSyntheticConfig(
      std::string(OMMA_CONFIG_DIR) + "/paper-default.json");
  const omma::ShellLayout layout(config.shell, config.sensor);
  omma::Bench(layout, false);
  omma::Bench(layout, true);
  return 0;
}
