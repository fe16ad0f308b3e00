#include "datasets-synthetic/spot_renderer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <random>
#include <stdexcept>

#include "datasets-synthetic/synthetic_config.h"
#include "model/parallel.h"

namespace omma {
namespace {

// The PSF is evaluated within this many sigmas of its centre (the light
// beyond, a fraction 2e-9 of the spot, is dropped).
constexpr double kPsfReachSigmas = 6.0;
// Below this many expected electrons photon counts are drawn from the
// Poisson law itself; above, from its Gaussian approximation.
constexpr double kGaussianPhotonsFrom = 30.0;
// Rows per noise band: each band has its own random stream.
constexpr int kBandRows = 64;

// Spot light landing on one raw pixel.
struct Deposit {
  int64_t index;  // row * width + column
  double electrons;
};

// The pixel integrals Dx (or Dy) of a unit-area 1D Gaussian of sigma s
// centred on c, for the pixels first .. last.
std::vector<double> PixelIntegrals(double c, double sigma, int first,
                                   int last) {
  std::vector<double> out;
  out.reserve(static_cast<size_t>(std::max(0, last - first + 1)));
  const double scale = 1.0 / (sigma * std::sqrt(2.0));
  for (int x = first; x <= last; ++x) {
    out.push_back(0.5 * (std::erf((x + 0.5 - c) * scale) -
                         std::erf((x - 0.5 - c) * scale)));
  }
  return out;
}

// Adds one spot centred on upright pixel `centre` of `sub` to `deposits`:
// only pixels whose centre is inside the disc, through the inversion.
void DepositSpot(const SubImage& sub, const Eigen::Vector2d& centre,
                 double total_electrons, double sigma, int width, int height,
                 std::vector<Deposit>* deposits) {
  const double reach = kPsfReachSigmas * sigma;
  const int last = sub.window_size - 1;
  const int x0 = std::max(0, static_cast<int>(std::floor(centre.x() - reach)));
  const int x1 =
      std::min(last, static_cast<int>(std::ceil(centre.x() + reach)));
  const int y0 = std::max(0, static_cast<int>(std::floor(centre.y() - reach)));
  const int y1 =
      std::min(last, static_cast<int>(std::ceil(centre.y() + reach)));
  if (x0 > x1 || y0 > y1) return;
  const std::vector<double> dx = PixelIntegrals(centre.x(), sigma, x0, x1);
  const std::vector<double> dy = PixelIntegrals(centre.y(), sigma, y0, y1);
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector2d upright(x, y);
      if (!sub.ContainsUpright(upright)) continue;
      const Eigen::Vector2d raw = sub.UprightToRaw(upright);
      const int column = static_cast<int>(std::lround(raw.x()));
      const int row = static_cast<int>(std::lround(raw.y()));
      if (column < 0 || row < 0 || column >= width || row >= height) continue;
      deposits->push_back({static_cast<int64_t>(row) * width + column,
                           total_electrons * dx[static_cast<size_t>(x - x0)] *
                               dy[static_cast<size_t>(y - y0)]});
    }
  }
}

// Sorted by pixel, one entry per pixel (light of several spots added).
void MergeDeposits(std::vector<Deposit>* deposits) {
  std::sort(
      deposits->begin(), deposits->end(),
      [](const Deposit& a, const Deposit& b) { return a.index < b.index; });
  size_t out = 0;
  for (size_t i = 0; i < deposits->size(); ++i) {
    if (out > 0 && (*deposits)[out - 1].index == (*deposits)[i].index) {
      (*deposits)[out - 1].electrons += (*deposits)[i].electrons;
    } else {
      (*deposits)[out++] = (*deposits)[i];
    }
  }
  deposits->resize(out);
}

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

// Electrons -> DN: clip to the full well, convert, round, clip to the
// bit depth.
double ElectronsToDn(double electrons, const SpotRenderConfig& config) {
  electrons = std::clamp(electrons, 0.0, config.full_well_e);
  return std::min<double>(config.MaxDn(),
                          std::floor(electrons / config.EffectiveGain() + 0.5));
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
  explicit BackgroundSampler(const SpotRenderConfig& config) {
    const double b = config.background_e;
    const double read = config.read_noise_e;
    const double gain = config.EffectiveGain();
    // The top DN a pixel can read: the full well's, or the bit depth's.
    const int top = static_cast<int>(ElectronsToDn(HUGE_VAL, config));
    // Electron counts n and their probabilities.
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
    std::vector<double> mass(static_cast<size_t>(top) + 1, 0.0);
    for (const auto& [n, p] : counts) {
      if (read == 0.0) {
        mass[static_cast<size_t>(ElectronsToDn(n, config))] += p;
        continue;
      }
      // DN k holds electrons in [(k - 1/2) g, (k + 1/2) g); bin 0 takes
      // everything below, bin `top` everything above.
      const int k0 = std::clamp(
          static_cast<int>(std::floor((n - 9.0 * read) / gain)), 0, top);
      const int k1 = std::clamp(
          static_cast<int>(std::ceil((n + 9.0 * read) / gain)), 0, top);
      for (int k = k0; k <= k1; ++k) {
        const double upper =
            k == top ? 0.0 : NormalUpperTail(((k + 0.5) * gain - n) / read);
        const double lower =
            k == 0 ? 1.0 : NormalUpperTail(((k - 0.5) * gain - n) / read);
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

// The noisy sensor: fills rows [band * kBandRows, ...) of `image` with
// background + deposits, photon and read noise, clipping and quantisation.
template <typename Pixel>
void FillBand(int band, const SpotRenderConfig& config,
              const BackgroundSampler& background_sampler, uint64_t stream_seed,
              const std::vector<Deposit>& deposits, cv::Mat* image) {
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

  auto next = std::lower_bound(
      deposits.begin(), deposits.end(), static_cast<int64_t>(row_begin) * width,
      [](const Deposit& d, int64_t index) { return d.index < index; });
  for (int row = row_begin; row < row_end; ++row) {
    Pixel* out = image->ptr<Pixel>(row);
    const int64_t row_index = static_cast<int64_t>(row) * width;
    for (int column = 0; column < width; ++column) {
      if (next != deposits.end() && next->index == row_index + column) {
        out[column] = static_cast<Pixel>(
            ElectronsToDn(draw(config.background_e + next->electrons), config));
        ++next;
      } else {
        out[column] =
            static_cast<Pixel>(background_sampler.Sample(background_rng));
      }
    }
  }
}

void CheckPositive(const char* name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument("spot render config: " + std::string(name) +
                                ": expected a finite number > 0, got " +
                                std::to_string(value));
  }
}

void CheckNonNegative(const char* name, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument("spot render config: " + std::string(name) +
                                ": expected a finite number >= 0, got " +
                                std::to_string(value));
  }
}

nlohmann::json VectorJson(const Eigen::Vector2d& v) {
  return nlohmann::json::array({v.x(), v.y()});
}

}  // namespace

double SpotRenderConfig::EffectiveGain() const {
  return gain_e_per_dn > 0.0 ? gain_e_per_dn : full_well_e / MaxDn();
}

void SpotRenderConfig::Check() const {
  if (bit_depth != 8 && bit_depth != 16) {
    throw std::invalid_argument(
        "spot render config: bit_depth: expected 8 or 16, got " +
        std::to_string(bit_depth));
  }
  CheckPositive("spot_sigma_px", spot_sigma_px);
  CheckNonNegative("peak_signal_e", peak_signal_e);
  CheckNonNegative("background_e", background_e);
  CheckNonNegative("read_noise_e", read_noise_e);
  CheckPositive("full_well_e", full_well_e);
  CheckNonNegative("gain_e_per_dn", gain_e_per_dn);
}

nlohmann::json SpotRenderConfigToJson(const SpotRenderConfig& config) {
  return {{"spot_sigma_px", config.spot_sigma_px},
          {"peak_signal_e", config.peak_signal_e},
          {"background_e", config.background_e},
          {"read_noise_e", config.read_noise_e},
          {"full_well_e", config.full_well_e},
          {"gain_e_per_dn", config.EffectiveGain()},
          {"bit_depth", config.bit_depth},
          {"photon_noise", config.photon_noise},
          {"tails_from_outside", config.tails_from_outside}};
}

SpotRenderConfig SpotRenderConfigFromJson(const JsonNode& node) {
  SpotRenderConfig config;
  config.spot_sigma_px = node.NumberAbove("spot_sigma_px", 0.0);
  config.peak_signal_e = node.NumberAtLeast("peak_signal_e", 0.0);
  config.background_e = node.NumberAtLeast("background_e", 0.0);
  config.read_noise_e = node.NumberAtLeast("read_noise_e", 0.0);
  config.full_well_e = node.NumberAbove("full_well_e", 0.0);
  config.gain_e_per_dn = node.NumberAbove("gain_e_per_dn", 0.0);
  const JsonNode depth = node["bit_depth"];
  config.bit_depth = depth.Int();
  if (config.bit_depth != 8 && config.bit_depth != 16) {
    depth.Fail("expected 8 or 16, got " + std::to_string(config.bit_depth));
  }
  config.photon_noise = node["photon_noise"].Bool();
  config.tails_from_outside = node["tails_from_outside"].Bool();
  return config;
}

RenderedSpot RenderSpots(const CameraUnit& truth,
                         const std::vector<Eigen::Vector3d>& points_in_rig,
                         const SpotRenderConfig& config, uint64_t seed) {
  config.Check();
  const SensorConfig& sensor = truth.sensor();
  const int width = sensor.width_px;
  const int height = sensor.height_px;
  const double sigma = config.spot_sigma_px;
  const double total_electrons =
      config.peak_signal_e * 2.0 * M_PI * sigma * sigma;
  const double reach = kPsfReachSigmas * sigma + 1.0;

  RenderedSpot result;
  result.points_in_rig = points_in_rig;
  result.config = config;
  result.seed = seed;
  std::vector<Deposit> deposits;
  for (size_t p = 0; p < points_in_rig.size(); ++p) {
    for (const Eye& eye : truth.eyes()) {
      const SubImage& sub = eye.sub_image;
      const std::optional<Eigen::Vector2d> upright =
          eye.intrinsics.Project(eye.eye_from_rig * points_in_rig[p]);
      if (!upright) continue;  // behind the eye
      const double from_centre = (*upright - sub.UprightCentre()).norm();
      if (sub.ContainsUpright(*upright)) {
        result.views.push_back({static_cast<int>(p), eye.id, *upright,
                                sub.UprightToRaw(*upright)});
      } else if (!config.tails_from_outside ||
                 from_centre > sub.radius_px + reach) {
        continue;
      }
      DepositSpot(sub, *upright, total_electrons, sigma, width, height,
                  &deposits);
    }
  }
  MergeDeposits(&deposits);

  const int type = config.bit_depth == 16 ? CV_16UC1 : CV_8UC1;
  result.raw.create(height, width, type);
  const uint64_t stream_seed = StreamSeed(seed, RandomStream::kSpots);
  const BackgroundSampler background(config);
  const int bands = (height + kBandRows - 1) / kBandRows;
  ParallelFor(static_cast<size_t>(bands), HardwareThreads(), [&](size_t b) {
    if (type == CV_16UC1) {
      FillBand<uint16_t>(static_cast<int>(b), config, background, stream_seed,
                         deposits, &result.raw);
    } else {
      FillBand<uint8_t>(static_cast<int>(b), config, background, stream_seed,
                        deposits, &result.raw);
    }
  });
  return result;
}

std::string SpotTruthPath(const std::string& png_path) {
  std::string stem = png_path;
  const std::string extension = ".png";
  if (stem.size() > extension.size() &&
      stem.compare(stem.size() - extension.size(), extension.size(),
                   extension) == 0) {
    stem.resize(stem.size() - extension.size());
  }
  return stem + ".truth.json";
}

nlohmann::json SpotTruthToJson(const RenderedSpot& spot,
                               const std::string& image_name) {
  nlohmann::json points = nlohmann::json::array();
  for (const Eigen::Vector3d& p : spot.points_in_rig) {
    points.push_back({p.x(), p.y(), p.z()});
  }
  nlohmann::json views = nlohmann::json::array();
  for (const SpotTruth& view : spot.views) {
    views.push_back({{"point", view.point},
                     {"eye", view.eye},
                     {"upright_px", VectorJson(view.upright_px)},
                     {"raw_px", VectorJson(view.raw_px)}});
  }
  return {{"format", "omma.spot_truth"},
          {"version", 1},
          {"image", image_name},
          {"width_px", spot.raw.cols},
          {"height_px", spot.raw.rows},
          {"seed", spot.seed},
          {"points_in_rig", points},
          {"views", views},
          {"render", SpotRenderConfigToJson(spot.config)}};
}

void WriteSpotImage(const std::string& png_path, const RenderedSpot& spot) {
  if (spot.raw.empty()) {
    throw FormatError(png_path + ": nothing to write (empty image)");
  }
  std::vector<uchar> buffer;
  if (!cv::imencode(".png", spot.raw, buffer)) {
    throw FormatError(png_path + ": PNG encoding failed");
  }
  WriteFileAtomically(png_path, std::string(buffer.begin(), buffer.end()));
  const std::string name = std::filesystem::path(png_path).filename().string();
  WriteJsonFile(SpotTruthPath(png_path), SpotTruthToJson(spot, name));
}

SpotTruthFile ReadSpotTruth(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  const JsonNode root = JsonNode::Root(json, path);
  root.CheckFormat("omma.spot_truth", 1);
  SpotTruthFile truth;
  truth.image = root.String("image");
  truth.width_px = root.IntAtLeast("width_px", 1);
  truth.height_px = root.IntAtLeast("height_px", 1);
  if (!json["seed"].is_number_unsigned()) {
    root["seed"].Fail("expected a non-negative integer");
  }
  truth.seed = json["seed"].get<uint64_t>();
  const JsonNode points = root["points_in_rig"];
  for (size_t i = 0; i < points.Size(); ++i) {
    const std::vector<double> p = points[i].Numbers(3);
    truth.points_in_rig.emplace_back(p[0], p[1], p[2]);
  }
  const JsonNode views = root["views"];
  for (size_t i = 0; i < views.Size(); ++i) {
    const JsonNode view = views[i];
    SpotTruth t;
    t.point = view.IntIn("point", 0,
                         static_cast<int>(truth.points_in_rig.size()) - 1);
    t.eye = view.IntAtLeast("eye", 1);
    const std::vector<double> upright = view["upright_px"].Numbers(2);
    const std::vector<double> raw = view["raw_px"].Numbers(2);
    t.upright_px = {upright[0], upright[1]};
    t.raw_px = {raw[0], raw[1]};
    truth.views.push_back(t);
  }
  truth.config = SpotRenderConfigFromJson(root["render"]);
  return truth;
}

}  // namespace omma
