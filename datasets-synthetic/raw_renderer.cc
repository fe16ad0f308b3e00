#include "datasets-synthetic/raw_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include "datasets-synthetic/sensor_model.h"
#include "datasets-synthetic/visibility.h"
#include "model/parallel.h"

namespace omma {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// Corrections of the ray's hit on the warped board after the flat plane:
// each multiplies the height error by the sag's slope times the ray's
// obliquity (< 0.01 for sags of millimetres on a metre-sized board).
constexpr int kWarpSteps = 2;
uint64_t MixSeed(uint64_t stream_seed, uint32_t index) {
  std::seed_seq sequence{static_cast<uint32_t>(stream_seed),
                         static_cast<uint32_t>(stream_seed >> 32), index};
  uint32_t words[2];
  sequence.generate(words, words + 2);
  return (static_cast<uint64_t>(words[0]) << 32) | words[1];
}

// Where the ray o + t d (t > 0) meets the printed surface z = h(x, y) of
// the board, in board (x, y); empty when it goes away from the board.
std::optional<Eigen::Vector2d> HitBoard(const Eigen::Vector3d& o,
                                        const Eigen::Vector3d& d,
                                        const BoardWarp& warp,
                                        const Board& board) {
  if (!(d.z() < 0.0)) return std::nullopt;
  double t = -o.z() / d.z();
  if (!warp.IsFlat()) {
    const double sag[2] = {warp.sag_x_mm, warp.sag_y_mm};
    for (int step = 0; step < kWarpSteps; ++step) {
      const Eigen::Vector3d p = o + t * d;
      const double h = BoardWarpHeight(sag, board.width_mm(), board.height_mm(),
                                       p.x(), p.y());
      t = (h - o.z()) / d.z();
    }
  }
  const Eigen::Vector3d p = o + t * d;
  return Eigen::Vector2d(p.x(), p.y());
}

}  // namespace

uint64_t ExposureNoiseSeed(uint64_t seed, int exposure) {
  return MixSeed(StreamSeed(seed, RandomStream::kRawImages),
                 static_cast<uint32_t>(exposure));
}

uint64_t FlatFieldNoiseSeed(uint64_t seed) {
  return StreamSeed(seed, RandomStream::kFlatField);
}

RawRenderer::RawRenderer(const CameraUnit& truth, const Board& board,
                         const BoardWarp& warp, const RenderConfig& config)
    : optics_(truth, config),
      sheet_(board, config.paper_margin_mm),
      warp_(warp) {}

double RawRenderer::Reflectance(Shade shade) const {
  switch (shade) {
    case Shade::kWhite:
      return 1.0;
    case Shade::kBlack:
      return config().black_reflectance;
    case Shade::kOffSheet:
      break;
  }
  return config().surround_reflectance;
}

Eigen::Vector2f RawRenderer::CornerHit(const EyeRayTable& rays, int i, int j,
                                       const EyeInBoard& eye) const {
  const Eigen::Vector2f& ray = rays.Corner(i, j);
  if (std::isnan(ray.x())) return {kNaN, kNaN};
  const std::optional<Eigen::Vector2d> hit = HitBoard(
      eye.centre, eye.rotation * Eigen::Vector3d(ray.x(), ray.y(), 1.0), warp_,
      sheet_.board());
  return hit ? Eigen::Vector2f(hit->cast<float>())
             : Eigen::Vector2f(kNaN, kNaN);
}

bool RawRenderer::MaySeeSheet(const EyeRayTable& rays,
                              const EyeInBoard& eye) const {
  if (!(eye.centre.z() > 0.0)) return false;  // the back
  // The pixel-to-board map is monotonic across the window, so the board
  // hits of the window's outline bound those of its inside.
  const int corners = rays.size + 1;
  Eigen::Vector2f low = Eigen::Vector2f::Constant(HUGE_VALF);
  Eigen::Vector2f high = -low;
  for (int i = 0; i < corners; ++i) {
    for (const auto& [k, j] : {std::pair<int, int>{i, 0},
                               {i, corners - 1},
                               {0, i},
                               {corners - 1, i}}) {
      const Eigen::Vector2f hit = CornerHit(rays, k, j, eye);
      if (std::isnan(hit.x())) return true;  // a ray misses: look closer
      low = low.cwiseMin(hit);
      high = high.cwiseMax(hit);
    }
  }
  return sheet_.UniformShadeIn(low.x(), low.y(), high.x(), high.y()) !=
         Shade::kOffSheet;
}

double RawRenderer::PixelReflectance(const Eigen::Vector2f& c00,
                                     const Eigen::Vector2f& c10,
                                     const Eigen::Vector2f& c01,
                                     const Eigen::Vector2f& c11) const {
  if (std::isnan(c00.x()) || std::isnan(c10.x()) || std::isnan(c01.x()) ||
      std::isnan(c11.x())) {
    return config().surround_reflectance;
  }
  const Eigen::Vector2f low = c00.cwiseMin(c10).cwiseMin(c01).cwiseMin(c11);
  const Eigen::Vector2f high = c00.cwiseMax(c10).cwiseMax(c01).cwiseMax(c11);
  const std::optional<Shade> uniform =
      sheet_.UniformShadeIn(low.x(), low.y(), high.x(), high.y());
  if (uniform) return Reflectance(*uniform);
  // Samples at the centres of an n x n grid of sub-pixels, mapped
  // bilinearly between the corner hits.
  const int n = config().supersampling;
  double sum = 0.0;
  for (int sy = 0; sy < n; ++sy) {
    const float b = (sy + 0.5f) / n;
    const Eigen::Vector2f left = (1.0f - b) * c00 + b * c01;
    const Eigen::Vector2f right = (1.0f - b) * c10 + b * c11;
    for (int sx = 0; sx < n; ++sx) {
      const float a = (sx + 0.5f) / n;
      const Eigen::Vector2f p = (1.0f - a) * left + a * right;
      sum += Reflectance(sheet_.ShadeAt(p.x(), p.y()));
    }
  }
  return sum / (n * n);
}

void RawRenderer::Irradiance(const EyeRayTable& rays, const EyeInBoard& eye,
                             cv::Mat* window) const {
  const int size = rays.size;
  const int corners = size + 1;
  const double white = config().white_e;
  window->setTo(white * config().surround_reflectance);
  if (!(eye.centre.z() > 0.0)) return;  // the back

  std::vector<Eigen::Vector2f> hits(rays.corner_rays.size());
  for (int j = 0; j < corners; ++j) {
    for (int i = 0; i < corners; ++i) {
      hits[static_cast<size_t>(j) * corners + i] = CornerHit(rays, i, j, eye);
    }
  }
  const auto hit = [&](int x, int y) -> const Eigen::Vector2f& {
    return hits[static_cast<size_t>(y) * corners + x];
  };
  // Only the disc and the PSF's reach around it are needed.
  const double reach = optics_.IrradianceReach(rays);
  for (int y = 0; y < size; ++y) {
    const double dy = y - rays.disc_centre.y();
    if (std::abs(dy) > reach) continue;
    const double half = std::sqrt(reach * reach - dy * dy);
    const int x0 =
        std::max(0, static_cast<int>(std::floor(rays.disc_centre.x() - half)));
    const int x1 = std::min(
        size - 1, static_cast<int>(std::ceil(rays.disc_centre.x() + half)));
    float* out = window->ptr<float>(y);
    for (int x = x0; x <= x1; ++x) {
      out[x] = static_cast<float>(
          white * PixelReflectance(hit(x, y), hit(x + 1, y), hit(x, y + 1),
                                   hit(x + 1, y + 1)));
    }
  }
}

cv::Mat RawRenderer::Signal(const EyeRayTable& rays,
                            const EyeInBoard& eye) const {
  cv::Mat window(rays.size, rays.size, CV_32FC1);
  Irradiance(rays, eye, &window);
  optics_.Image(rays, &window);
  return window;
}

RawRenderer::EyeInBoard RawRenderer::PlaceEye(
    int eye_id, const Pose& rig_from_board) const {
  const Pose board_from_eye =
      rig_from_board.Inverse() *
      optics_.truth().eye(eye_id).eye_from_rig.Inverse();
  return {board_from_eye.RotationMatrix(), board_from_eye.translation()};
}

cv::Mat RawRenderer::EyeSignal(int eye_id, const Pose& rig_from_board) const {
  const EyeInBoard eye = PlaceEye(eye_id, rig_from_board);  // checks the id
  return Signal(optics_.rays(eye_id), eye);
}

cv::Mat RawRenderer::RenderExposure(const Pose& rig_from_board,
                                    uint64_t noise_seed) const {
  // Eyes that see nothing of the sheet keep an empty window: their disc
  // is the uniform surround (which the PSF leaves uniform).
  const size_t eyes = static_cast<size_t>(optics_.EyeCount());
  std::vector<cv::Mat> windows(eyes);
  ParallelFor(eyes, HardwareThreads(), [&](size_t i) {
    const int id = static_cast<int>(i) + 1;
    const EyeInBoard eye = PlaceEye(id, rig_from_board);
    const EyeRayTable& rays = optics_.rays(id);
    if (MaySeeSheet(rays, eye)) windows[i] = Signal(rays, eye);
  });
  return optics_.Expose(
      windows, config().white_e * config().surround_reflectance, noise_seed);
}

cv::Mat RawRenderer::RenderFlatField(uint64_t noise_seed) const {
  return optics_.Expose({}, config().white_e, noise_seed);
}

void AddImageCornerTruth(const CameraUnit& truth, const Board& board,
                         const BoardWarp& warp, const Pose& rig_from_board,
                         int exposure, double decodable_margin_px,
                         double max_obliquity_rad, ImageCornerTruth* out) {
  const PlacedBoard placed(board, warp, rig_from_board);
  for (const Eye& eye : truth.eyes()) {
    // Any corner on the printed face's side: the image shows it.
    const EyeView view = ViewFromEye(eye, placed, 0.5 * M_PI);
    if (view.visible_count == 0) continue;
    const EyeView readable = ViewFromEye(eye, placed, max_obliquity_rad);
    const double inner = eye.sub_image.radius_px - decodable_margin_px;
    const Eigen::Vector2d centre = eye.sub_image.UprightCentre();
    const auto well_inside = [&](int corner) {
      return readable.visible[corner] &&
             (readable.pixel[corner] - centre).norm() <= inner;
    };
    const auto decodable_marker = [&](int row, int col) {
      if (row < 0 || col < 0 || row >= board.rows() || col >= board.cols()) {
        return false;
      }
      for (int corner : board.MarkerCorners(row, col)) {
        if (!well_inside(corner)) return false;
      }
      return true;
    };
    for (int corner = 0; corner < board.CornerCount(); ++corner) {
      if (!view.visible[corner]) continue;
      Observation o;
      o.exposure = exposure;
      o.eye = eye.id;
      o.grid_row = board.CornerRow(corner);
      o.grid_col = board.CornerCol(corner);
      o.pixel = view.pixel[corner];
      out->visible.push_back(o);
      const int r = o.grid_row, c = o.grid_col;
      if (decodable_marker(r - 1, c - 1) || decodable_marker(r - 1, c) ||
          decodable_marker(r, c - 1) || decodable_marker(r, c)) {
        out->decodable.push_back(o);
      }
    }
  }
}

}  // namespace omma
