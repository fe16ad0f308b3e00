#include "datasets-synthetic/scene_renderer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <stdexcept>

#include "image/png_codec.h"
#include "model/parallel.h"

namespace omma {
namespace {

constexpr int kNoSurface = -1;  // the background

std::string Stem(const std::string& png_path) {
  const std::string extension = ".png";
  if (png_path.size() > extension.size() &&
      png_path.compare(png_path.size() - extension.size(), extension.size(),
                       extension) == 0) {
    return png_path.substr(0, png_path.size() - extension.size());
  }
  return png_path;
}

}  // namespace

uint64_t SceneNoiseSeed(uint64_t seed) {
  return StreamSeed(seed, RandomStream::kScenes);
}

SceneRenderer::SceneRenderer(const CameraUnit& truth, const Scene& scene,
                             const RenderConfig& config)
    : optics_(truth, config), scene_(scene) {}

namespace {

// One eye's rays through the scene: the reflectance along a ray and the
// surface it meets, the surfaces at the pixel corners (each traced once,
// where needed), and a pixel's value: its centre's reflectance, or where
// an outline crosses it (a corner on another surface) the mean of n x n
// samples.
class EyeTracer {
 public:
  EyeTracer(const Scene& scene, const EyeRayTable& rays, const Eye& eye,
            double background)
      : scene_(scene), rays_(rays), background_(background) {
    const Pose rig_from_eye = eye.eye_from_rig.Inverse();
    rotation_ = rig_from_eye.RotationMatrix();
    centre_ = rig_from_eye.translation();
    pixel_angle_ = 1.0 / eye.intrinsics.fx();
    corners_ = rays.CornerCount();
    corner_surface_.assign(static_cast<size_t>(corners_) * corners_, -2);
  }

  // The reflectance along a normalised ray; `surface` the one it meets
  // (kNoSurface: the background) and, when asked, its range.
  double Sample(const Eigen::Vector2f& ray, int* surface, double* range) const {
    *surface = kNoSurface;
    if (std::isnan(ray.x())) return background_;
    const Eigen::Vector3d d = Direction(ray);
    const std::optional<SceneHit> hit = scene_.Intersect(centre_, d);
    if (!hit) return background_;
    *surface = hit->SurfaceId();
    if (range != nullptr) *range = hit->range_mm;
    return scene_.Reflectance(*hit, d, pixel_angle_);
  }

  // The surface at pixel corner (i, j), traced once (-2: not yet).
  int CornerSurface(int i, int j) {
    int& s = corner_surface_[static_cast<size_t>(j) * corners_ + i];
    if (s == -2) {
      const Eigen::Vector2f& ray = rays_.Corner(i, j);
      s = kNoSurface;
      if (!std::isnan(ray.x())) {
        const std::optional<SceneHit> hit =
            scene_.Intersect(centre_, Direction(ray));
        if (hit) s = hit->SurfaceId();
      }
    }
    return s;
  }

  // Pixel (x, y): its reflectance, and its centre's surface and range.
  double Pixel(int x, int y, int n, int* surface, double* range) {
    const Eigen::Vector2f& c00 = rays_.Corner(x, y);
    const Eigen::Vector2f& c10 = rays_.Corner(x + 1, y);
    const Eigen::Vector2f& c01 = rays_.Corner(x, y + 1);
    const Eigen::Vector2f& c11 = rays_.Corner(x + 1, y + 1);
    const double centre_value =
        Sample(0.25f * (c00 + c10 + c01 + c11), surface, range);
    if (CornerSurface(x, y) == *surface &&
        CornerSurface(x + 1, y) == *surface &&
        CornerSurface(x, y + 1) == *surface &&
        CornerSurface(x + 1, y + 1) == *surface) {
      return centre_value;
    }
    double sum = 0.0;
    for (int sy = 0; sy < n; ++sy) {
      const float b = (sy + 0.5f) / n;
      const Eigen::Vector2f left = (1.0f - b) * c00 + b * c01;
      const Eigen::Vector2f right = (1.0f - b) * c10 + b * c11;
      for (int sx = 0; sx < n; ++sx) {
        const float a = (sx + 0.5f) / n;
        int ignored;
        sum += Sample((1.0f - a) * left + a * right, &ignored, nullptr);
      }
    }
    return sum / (n * n);
  }

 private:
  Eigen::Vector3d Direction(const Eigen::Vector2f& ray) const {
    return Eigen::Vector3d(rotation_ * Eigen::Vector3d(ray.x(), ray.y(), 1.0));
  }

  const Scene& scene_;
  const EyeRayTable& rays_;
  double background_;
  Eigen::Matrix3d rotation_;
  Eigen::Vector3d centre_;
  double pixel_angle_ = 0.0;
  int corners_ = 0;
  std::vector<int> corner_surface_;
};

}  // namespace

SceneRenderer::EyeTrace SceneRenderer::Trace(int eye_id) const {
  const EyeRayTable& rays = optics_.rays(eye_id);
  const double white = config().white_e;
  const double background = scene_.background_reflectance;
  const int size = rays.size;
  EyeTracer tracer(scene_, rays, optics_.truth().eye(eye_id), background);
  EyeTrace trace;
  trace.irradiance =
      cv::Mat(size, size, CV_32FC1, cv::Scalar(white * background));
  trace.depth = cv::Mat::zeros(size, size, CV_32FC1);
  const double reach = optics_.IrradianceReach(rays);
  const int n = config().supersampling;
  for (int y = 0; y < size; ++y) {
    const double dy = y - rays.disc_centre.y();
    if (std::abs(dy) > reach) continue;
    const double half = std::sqrt(reach * reach - dy * dy);
    const int x0 =
        std::max(0, static_cast<int>(std::floor(rays.disc_centre.x() - half)));
    const int x1 = std::min(
        size - 1, static_cast<int>(std::ceil(rays.disc_centre.x() + half)));
    const auto& span = rays.disc_span[static_cast<size_t>(y)];
    float* out = trace.irradiance.ptr<float>(y);
    float* depth = trace.depth.ptr<float>(y);
    for (int x = x0; x <= x1; ++x) {
      int surface = kNoSurface;
      double range = 0.0;
      const double value = tracer.Pixel(x, y, n, &surface, &range);
      if (surface != kNoSurface && x >= span.first && x <= span.second) {
        depth[x] = static_cast<float>(range);
        trace.sees_scene = true;
      }
      out[x] = static_cast<float>(white * value);
    }
  }
  return trace;
}

cv::Mat SceneRenderer::EyeSignal(int eye_id) const {
  EyeTrace trace = Trace(eye_id);
  optics_.Image(optics_.rays(eye_id), &trace.irradiance);
  return trace.irradiance;
}

RenderedScene SceneRenderer::Render(uint64_t noise_seed,
                                    uint64_t flat_seed) const {
  const CameraUnit& truth = optics_.truth();
  const size_t eyes = static_cast<size_t>(truth.EyeCount());
  std::vector<cv::Mat> windows(eyes);
  std::vector<cv::Mat> depths(eyes);
  std::vector<char> sees(eyes, 0);
  ParallelFor(eyes, HardwareThreads(), [&](size_t i) {
    const int id = static_cast<int>(i) + 1;
    EyeTrace trace = Trace(id);
    optics_.Image(optics_.rays(id), &trace.irradiance);
    windows[i] = trace.irradiance;
    depths[i] = trace.depth;
    sees[i] = trace.sees_scene;
  });
  RenderedScene out;
  for (size_t i = 0; i < eyes; ++i) {
    if (sees[i]) out.eyes_seeing_scene.push_back(static_cast<int>(i) + 1);
  }
  if (out.eyes_seeing_scene.empty()) {
    throw std::invalid_argument(
        "scene \"" + scene_.name +
        "\": no eye sees any of its objects (are they behind the camera or "
        "outside its field?)");
  }
  out.raw = optics_.Expose(
      windows, config().white_e * scene_.background_reflectance, noise_seed);
  out.flat = optics_.Expose({}, config().white_e, flat_seed);
  // The depth in raw pixels: upright (x, y) of an eye is raw
  // (window_x + S - 1 - x, window_y + S - 1 - y).
  const int width = truth.sensor().width_px;
  const int height = truth.sensor().height_px;
  out.depth_mm = cv::Mat::zeros(height, width, CV_32FC1);
  for (size_t i = 0; i < eyes; ++i) {
    const SubImage& sub = truth.eyes()[i].sub_image;
    const int last = sub.window_size - 1;
    for (int y = 0; y < sub.window_size; ++y) {
      const int row = sub.window_y + last - y;
      if (row < 0 || row >= height) continue;
      const float* in = depths[i].ptr<float>(y);
      float* target = out.depth_mm.ptr<float>(row);
      for (int x = 0; x < sub.window_size; ++x) {
        const int column = sub.window_x + last - x;
        if (column < 0 || column >= width || in[x] == 0.0f) continue;
        target[column] = in[x];
      }
    }
  }
  return out;
}

std::string SceneDepthPath(const std::string& png_path) {
  return Stem(png_path) + ".depth.tiff";
}

std::string SceneFlatPath(const std::string& png_path) {
  return Stem(png_path) + ".flat.png";
}

std::string SceneTruthPath(const std::string& png_path) {
  return Stem(png_path) + ".truth.json";
}

void WriteRenderedScene(const std::string& png_path,
                        const RenderedScene& rendered,
                        const SceneRenderer& renderer,
                        const SceneImageInfo& info) {
  const std::string depth_path = SceneDepthPath(png_path);
  std::vector<unsigned char> tiff;
  if (!cv::imencode(".tiff", rendered.depth_mm, tiff)) {
    throw FormatError(depth_path + ": cannot encode the depth as TIFF");
  }
  nlohmann::json truth = {
      {"format", "omma.scene_truth"},
      {"version", 1},
      {"image", std::filesystem::path(png_path).filename().string()},
      {"depth", std::filesystem::path(depth_path).filename().string()},
      {"flat_field",
       std::filesystem::path(SceneFlatPath(png_path)).filename().string()},
      {"width_px", rendered.raw.cols},
      {"height_px", rendered.raw.rows},
      {"scene", renderer.scene().name},
      {"scene_file", info.scene_file},
      {"truth_file", info.truth_file},
      {"seed", info.seed},
      {"eyes_seeing_scene", rendered.eyes_seeing_scene},
      {"render", RenderConfigToJson(renderer.config())}};
  WritePngFile(png_path, rendered.raw);
  WritePngFile(SceneFlatPath(png_path), rendered.flat);
  WriteFileAtomically(depth_path, std::string(tiff.begin(), tiff.end()));
  WriteJsonFile(SceneTruthPath(png_path), truth);
}

}  // namespace omma
