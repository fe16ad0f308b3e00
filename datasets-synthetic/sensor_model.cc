#include "datasets-synthetic/sensor_model.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "model/parallel.h"

namespace omma {
namespace {

// Below this many expected electrons photon counts are drawn from the
// Poisson law itself; above, from its Gaussian approximation.
constexpr double kGaussianPhotonsFrom = 30.0;
// Rows per noise band: each band has its own random stream.
constexpr int kBandRows = 64;

// SplitMix64 (Steele, Lea and Flood 2014; passes BigCrush): the cheap
// generator of the background pixels, a few times faster than
// std::mt19937_64, seeded from each band's mt19937_64.
class SplitMix64 {
 public:
  using result_type = uint64_t;
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t operator()() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }

 private:
  uint64_t state_;
};

// The electrons at which the encoded value crosses from DN k - 1 to k:
// linear DN (k - 1/2) for gamma 1, else the gamma curve's preimage.
double DnLowerEdgeElectrons(int k, const SensorChainConfig& config) {
  const double gain = config.EffectiveGain();
  if (config.gamma == 1.0) return (k - 0.5) * gain;
  const double max_dn = config.MaxDn();
  const double encoded = std::max(0.0, k - 0.5) / max_dn;
  return gain * max_dn * std::pow(encoded, config.gamma);
}

// DN bins that bracket an electron count from below and from above: exact
// in linear DN for gamma 1, one bin wider through the gamma curve.
int DnBelow(double electrons, const SensorChainConfig& config) {
  if (config.gamma == 1.0) {
    return static_cast<int>(std::floor(electrons / config.EffectiveGain()));
  }
  return static_cast<int>(ElectronsToDn(electrons, config)) - 1;
}

int DnAbove(double electrons, const SensorChainConfig& config) {
  if (config.gamma == 1.0) {
    return static_cast<int>(std::ceil(electrons / config.EffectiveGain()));
  }
  return static_cast<int>(ElectronsToDn(electrons, config)) + 1;
}

// The standard normal's upper tail, accurate far out.
double NormalUpperTail(double x) { return 0.5 * std::erfc(x / std::sqrt(2.0)); }

// The exact DN distribution of a background-only pixel, sampled with
// Walker's alias method (one 64-bit random number per pixel, probabilities
// resolved to 2^-32): photo-electrons n ~ Poisson(background_e) (n within
// 12 sqrt(b) + 12 of b), read noise N(0, read_noise_e^2) integrated over
// each DN bin's electron interval (within 9 read sigmas), the full-well and
// bit-depth clips as in ElectronsToDn.
class BackgroundSampler {
 public:
  explicit BackgroundSampler(const SensorChainConfig& config) {
    const double read = config.read_noise_e;
    // The top DN a pixel can read: the full well's, or the bit depth's.
    const int top = static_cast<int>(ElectronsToDn(HUGE_VAL, config));
    std::vector<double> mass(static_cast<size_t>(top) + 1, 0.0);
    for (const auto& [n, p] : ElectronCounts(config)) {
      if (read == 0.0) {
        mass[static_cast<size_t>(ElectronsToDn(n, config))] += p;
        continue;
      }
      // DN k holds electrons in [edge(k), edge(k + 1)); bin 0 takes
      // everything below, bin `top` everything above.
      const int k0 = std::clamp(DnBelow(n - 9.0 * read, config), 0, top);
      const int k1 = std::clamp(DnAbove(n + 9.0 * read, config), 0, top);
      for (int k = k0; k <= k1; ++k) {
        const double upper =
            k == top ? 0.0
                     : NormalUpperTail(
                           (DnLowerEdgeElectrons(k + 1, config) - n) / read);
        const double lower =
            k == 0
                ? 1.0
                : NormalUpperTail((DnLowerEdgeElectrons(k, config) - n) / read);
        mass[static_cast<size_t>(k)] += p * (lower - upper);
      }
    }
    size_t first = 0, last = mass.size() - 1;
    while (first < last && mass[first] == 0.0) ++first;
    while (last > first && mass[last] == 0.0) --last;
    first_dn_ = static_cast<int>(first);
    BuildAlias(
        std::vector<double>(mass.begin() + first, mass.begin() + last + 1));
  }

  // One DN value.
  template <typename Rng>
  int Sample(Rng& rng) const {
    const uint64_t u = rng();
    const uint64_t column = ((u >> 32) * size_) >> 32;
    const bool keep = (u & 0xffffffffu) < threshold_[column];
    return keep ? first_dn_ + static_cast<int>(column) : alias_[column];
  }

 private:
  // Photo-electron counts n of a background pixel and their probabilities.
  static std::vector<std::pair<double, double>> ElectronCounts(
      const SensorChainConfig& config) {
    const double b = config.background_e;
    std::vector<std::pair<double, double>> counts;
    if (config.photon_noise && b > 0.0) {
      const double reach = 12.0 * std::sqrt(b) + 12.0;
      const int first = static_cast<int>(std::max(0.0, std::floor(b - reach)));
      const int last = static_cast<int>(std::ceil(b + reach));
      for (int n = first; n <= last; ++n) {
        counts.emplace_back(
            n, std::exp(n * std::log(b) - b - std::lgamma(n + 1.0)));
      }
    } else {
      counts.emplace_back(b, 1.0);
    }
    return counts;
  }

  // Vose's construction: column i keeps its own DN with probability
  // threshold_[i] / 2^32 and gives the rest to alias_[i].
  void BuildAlias(std::vector<double> mass) {
    size_ = mass.size();
    double total = 0.0;
    for (double m : mass) total += m;
    for (double& m : mass) m *= size_ / total;
    threshold_.assign(size_, uint64_t{1} << 32);
    alias_.resize(size_);
    std::vector<size_t> small, large;
    for (size_t i = 0; i < size_; ++i) {
      alias_[i] = first_dn_ + static_cast<int>(i);
      (mass[i] < 1.0 ? small : large).push_back(i);
    }
    while (!small.empty() && !large.empty()) {
      const size_t s = small.back();
      small.pop_back();
      const size_t l = large.back();
      threshold_[s] = static_cast<uint64_t>(std::ldexp(mass[s], 32));
      alias_[s] = first_dn_ + static_cast<int>(l);
      mass[l] -= 1.0 - mass[s];
      if (mass[l] < 1.0) {
        large.pop_back();
        small.push_back(l);
      }
    }
    // Left-overs are 1 up to rounding: they keep their own DN.
  }

  int first_dn_ = 0;
  uint64_t size_ = 1;
  std::vector<uint64_t> threshold_;
  std::vector<int> alias_;
};

// Rows [band * kBandRows, ...) of `image`: background-only pixels from the
// sampler, lit pixels through photon and read noise, clipping and
// quantisation.
template <typename Pixel>
void ExposeBand(int band, const SensorChainConfig& config,
                const BackgroundSampler& background_sampler,
                uint64_t stream_seed, const RowSignal& row_signal,
                cv::Mat* image) {
  const int width = image->cols;
  const int row_begin = band * kBandRows;
  const int row_end = std::min(image->rows, row_begin + kBandRows);
  std::seed_seq band_seed{static_cast<uint32_t>(stream_seed),
                          static_cast<uint32_t>(stream_seed >> 32),
                          static_cast<uint32_t>(band)};
  std::mt19937_64 rng(band_seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  SplitMix64 background_rng(rng());

  const double read = config.read_noise_e;
  const double read2 = read * read;
  // Photo-electrons plus read noise for an expectation of lambda.
  const auto draw = [&](double lambda) {
    if (!config.photon_noise) {
      return read > 0.0 ? lambda + read * normal(rng) : lambda;
    }
    if (lambda >= kGaussianPhotonsFrom) {
      return lambda + std::sqrt(lambda + read2) * normal(rng);
    }
    double photons = 0.0;
    if (lambda > 0.0) photons = std::poisson_distribution<int>(lambda)(rng);
    return read > 0.0 ? photons + read * normal(rng) : photons;
  };

  std::vector<double> signal(static_cast<size_t>(width));
  for (int row = row_begin; row < row_end; ++row) {
    std::fill(signal.begin(), signal.end(), kNoSignal);
    row_signal(row, signal.data());
    Pixel* out = image->ptr<Pixel>(row);
    for (int column = 0; column < width; ++column) {
      const double s = signal[static_cast<size_t>(column)];
      out[column] = static_cast<Pixel>(
          s >= 0.0 ? ElectronsToDn(draw(config.background_e + s), config)
                   : background_sampler.Sample(background_rng));
    }
  }
}

void CheckPositive(const std::string& context, const char* name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(context + ": " + name +
                                ": expected a finite number > 0, got " +
                                std::to_string(value));
  }
}

void CheckNonNegative(const std::string& context, const char* name,
                      double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(context + ": " + name +
                                ": expected a finite number >= 0, got " +
                                std::to_string(value));
  }
}

}  // namespace

double SensorChainConfig::EffectiveGain() const {
  return gain_e_per_dn > 0.0 ? gain_e_per_dn : full_well_e / MaxDn();
}

int SensorChainConfig::ImageType() const {
  return bit_depth == 16 ? CV_16UC1 : CV_8UC1;
}

void SensorChainConfig::Check(const std::string& context) const {
  if (bit_depth != 8 && bit_depth != 16) {
    throw std::invalid_argument(context +
                                ": bit_depth: expected 8 or 16, got " +
                                std::to_string(bit_depth));
  }
  CheckNonNegative(context, "background_e", background_e);
  CheckNonNegative(context, "read_noise_e", read_noise_e);
  CheckPositive(context, "full_well_e", full_well_e);
  CheckNonNegative(context, "gain_e_per_dn", gain_e_per_dn);
  CheckPositive(context, "gamma", gamma);
}

void AddSensorChainJson(const SensorChainConfig& config,
                        nlohmann::json* object) {
  (*object)["background_e"] = config.background_e;
  (*object)["read_noise_e"] = config.read_noise_e;
  (*object)["full_well_e"] = config.full_well_e;
  (*object)["gain_e_per_dn"] = config.EffectiveGain();
  (*object)["bit_depth"] = config.bit_depth;
  (*object)["photon_noise"] = config.photon_noise;
  (*object)["gamma"] = config.gamma;
}

SensorChainConfig SensorChainFromJson(const JsonNode& node) {
  SensorChainConfig config;
  config.background_e = node.NumberAtLeast("background_e", 0.0);
  config.read_noise_e = node.NumberAtLeast("read_noise_e", 0.0);
  config.full_well_e = node.NumberAbove("full_well_e", 0.0);
  config.gain_e_per_dn = node.NumberAtLeast("gain_e_per_dn", 0.0);
  const JsonNode depth = node["bit_depth"];
  config.bit_depth = depth.Int();
  if (config.bit_depth != 8 && config.bit_depth != 16) {
    depth.Fail("expected 8 or 16, got " + std::to_string(config.bit_depth));
  }
  config.photon_noise = node["photon_noise"].Bool();
  if (node.Has("gamma")) config.gamma = node.NumberIn("gamma", 0.1, 10.0);
  return config;
}

double ElectronsToDn(double electrons, const SensorChainConfig& config) {
  electrons = std::clamp(electrons, 0.0, config.full_well_e);
  const double max_dn = config.MaxDn();
  double linear = electrons / config.EffectiveGain();
  if (config.gamma != 1.0) {
    linear = max_dn *
             std::pow(std::min(linear, max_dn) / max_dn, 1.0 / config.gamma);
  }
  return std::min<double>(max_dn, std::floor(linear + 0.5));
}

cv::Mat ExposeSensor(int width, int height, const SensorChainConfig& config,
                     uint64_t stream_seed, const RowSignal& signal) {
  config.Check("sensor chain");
  cv::Mat image(height, width, config.ImageType());
  const BackgroundSampler background(config);
  const int bands = (height + kBandRows - 1) / kBandRows;
  ParallelFor(static_cast<size_t>(bands), HardwareThreads(), [&](size_t b) {
    if (config.bit_depth == 16) {
      ExposeBand<uint16_t>(static_cast<int>(b), config, background, stream_seed,
                           signal, &image);
    } else {
      ExposeBand<uint8_t>(static_cast<int>(b), config, background, stream_seed,
                          signal, &image);
    }
  });
  return image;
}

}  // namespace omma
