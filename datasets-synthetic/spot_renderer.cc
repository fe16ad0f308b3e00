#include "datasets-synthetic/spot_renderer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "datasets-synthetic/synthetic_config.h"
#include "image/png_codec.h"

namespace omma {
namespace {

// The PSF is evaluated within this many sigmas of its centre (the light
// beyond, a fraction 2e-9 of the spot, is dropped).
constexpr double kSpotReachSigmas = 6.0;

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
  const double reach = kSpotReachSigmas * sigma;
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

void CheckPositive(const char* name, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument("spot render config: " + std::string(name) +
                                ": expected a finite number > 0, got " +
                                std::to_string(value));
  }
}

nlohmann::json VectorJson(const Eigen::Vector2d& v) {
  return nlohmann::json::array({v.x(), v.y()});
}

}  // namespace

void SpotRenderConfig::Check() const {
  sensor.Check("spot render config");
  CheckPositive("spot_sigma_px", spot_sigma_px);
  if (!(peak_signal_e >= 0.0) || !std::isfinite(peak_signal_e)) {
    throw std::invalid_argument(
        "spot render config: peak_signal_e: expected a finite number >= 0, "
        "got " +
        std::to_string(peak_signal_e));
  }
}

nlohmann::json SpotRenderConfigToJson(const SpotRenderConfig& config) {
  nlohmann::json json = {{"spot_sigma_px", config.spot_sigma_px},
                         {"peak_signal_e", config.peak_signal_e},
                         {"tails_from_outside", config.tails_from_outside}};
  AddSensorChainJson(config.sensor, &json);
  return json;
}

SpotRenderConfig SpotRenderConfigFromJson(const JsonNode& node) {
  SpotRenderConfig config;
  config.spot_sigma_px = node.NumberAbove("spot_sigma_px", 0.0);
  config.peak_signal_e = node.NumberAtLeast("peak_signal_e", 0.0);
  config.tails_from_outside = node["tails_from_outside"].Bool();
  config.sensor = SensorChainFromJson(node);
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
  const double reach = kSpotReachSigmas * sigma + 1.0;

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

  // Row r's deposits are those with index in [r * width, (r + 1) * width).
  const auto row_signal = [&](int row, double* signal) {
    const int64_t row_index = static_cast<int64_t>(row) * width;
    auto next = std::lower_bound(
        deposits.begin(), deposits.end(), row_index,
        [](const Deposit& d, int64_t index) { return d.index < index; });
    for (; next != deposits.end() && next->index < row_index + width; ++next) {
      signal[next->index - row_index] = next->electrons;
    }
  };
  result.raw = ExposeSensor(width, height, config.sensor,
                            StreamSeed(seed, RandomStream::kSpots), row_signal);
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
  const std::string name = std::filesystem::path(png_path).filename().string();
  const nlohmann::json truth = SpotTruthToJson(spot, name);
  CheckAllFinite(truth, SpotTruthPath(png_path));  // before either is written
  WritePngFile(png_path, spot.raw);
  WriteJsonFile(SpotTruthPath(png_path), truth);
}

SpotTruthFile ReadSpotTruth(const std::string& path) {
  const nlohmann::json json = ReadJsonFile(path);
  return SpotTruthFromJson(JsonNode::Root(json, path));
}

SpotTruthFile SpotTruthFromJson(const JsonNode& root) {
  root.CheckFormat("omma.spot_truth", 1);
  SpotTruthFile truth;
  truth.image = root.String("image");
  truth.width_px = root.IntAtLeast("width_px", 1);
  truth.height_px = root.IntAtLeast("height_px", 1);
  const JsonNode seed = root["seed"];
  if (!seed.Raw().is_number_unsigned()) {
    seed.Fail("expected a non-negative integer");
  }
  truth.seed = seed.Raw().get<uint64_t>();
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
