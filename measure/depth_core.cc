#include "measure/depth_core.h"

#include <algorithm>
#include <functional>
#include <opencv2/imgproc.hpp>

#include "measure/box_sums.h"
#include "measure/measurement_unit.h"

namespace omma {
namespace {

// The core grows this far (px) beyond the cell, so that every panorama
// pixel's bilinear look-up finds matched neighbours.
constexpr int kCoreGrowPx = 2;

// The eye's cell pixels within `inner` px of its disc centre (1 in a mask
// of the eye's window), grown by kCoreGrowPx.
cv::Mat GrownCell(const Panorama& panorama, int id, double inner) {
  const EyeGeometry& eye = panorama.eye(id);
  const int size = eye.window_size;
  cv::Mat cell = cv::Mat::zeros(size, size, CV_8UC1);
  const EyeRayGrid& rays = panorama.rays(id);
  const Eigen::Matrix3d& rotation = eye.rig_from_eye;
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const Eigen::Vector2d p(x, y);
      if ((p - eye.disc_centre).squaredNorm() > inner * inner) continue;
      const Eigen::Vector3d d = rotation * rays.Ray(x, y).cast<double>();
      if (panorama.InCell(id, d)) cell.at<uint8_t>(y, x) = 1;
    }
  }
  cv::Mat grown;
  cv::dilate(cell, grown,
             cv::getStructuringElement(
                 cv::MORPH_ELLIPSE,
                 cv::Size(2 * kCoreGrowPx + 1, 2 * kCoreGrowPx + 1)));
  return grown;
}

// The ROI about the grown cell, its rays and reference levels, and the
// core pixels (the file comment of depth_core.h).
void FindCore(const Panorama& panorama, const cv::Mat& image, int wide_half,
              double inner, ReferenceCore* out) {
  const EyeGeometry& eye = panorama.eye(out->eye);
  const int size = eye.window_size;
  const cv::Mat grown = GrownCell(panorama, out->eye, inner);
  const cv::Rect box = cv::boundingRect(grown);
  if (box.area() == 0) return;
  const int margin = wide_half + 1;
  const cv::Rect roi =
      cv::Rect(box.x - margin, box.y - margin, box.width + 2 * margin,
               box.height + 2 * margin) &
      cv::Rect(0, 0, size, size);
  out->roi = roi;
  out->rays.resize(static_cast<size_t>(roi.area()));
  out->reference.resize(static_cast<size_t>(roi.area()));
  const EyeRayGrid& rays = panorama.rays(out->eye);
  for (int y = roi.y; y < roi.br().y; ++y) {
    for (int x = roi.x; x < roi.br().x; ++x) {
      const size_t i = out->RoiIndex(x, y);
      out->rays[i] = rays.Ray(x, y);
      out->reference[i] = image.at<float>(y, x);
      const bool interior = x >= roi.x + wide_half && y >= roi.y + wide_half &&
                            x < roi.br().x - wide_half &&
                            y < roi.br().y - wide_half;
      if (interior && grown.at<uint8_t>(y, x) &&
          (Eigen::Vector2d(x, y) - eye.disc_centre).squaredNorm() <=
              inner * inner) {
        out->core.push_back(static_cast<int>(i));
      }
    }
  }
}

// Every core pixel's measurement unit. Each eye's units are the
// nearest-centre (Voronoi) regions of its neighbours' sub-image centres,
// convex, so a run of consecutive core pixels in a row whose ends share a
// unit lies in it: each run is resolved by bisection.
void AddressUnits(const CameraUnit& unit, ReferenceCore* out) {
  const int id = out->eye;
  const SubImage& sub = unit.eye(id).sub_image;
  const std::vector<int>& core = out->core;
  const int width = out->roi.width;
  out->unit_partners.assign(core.size(), {0, 0, 0});
  out->unit_n3.assign(core.size(), 0);
  const auto address = [&](size_t c) {
    return AddressMeasurementUnitInEye(
        unit, id, sub.UprightToRaw(Eigen::Vector2d(out->X(c), out->Y(c))));
  };
  const auto store = [&](size_t c, const AddressedUnit& a) {
    out->unit_n3[c] = static_cast<int16_t>(a.n3);
    const std::vector<int> partners = a.Partners();
    for (size_t k = 0; k < partners.size() && k < kMaxPartners; ++k) {
      out->unit_partners[c][k] = partners[k];
    }
  };
  std::function<void(size_t, size_t, const AddressedUnit&,
                     const AddressedUnit&)>
      resolve = [&](size_t a, size_t b, const AddressedUnit& ua,
                    const AddressedUnit& ub) {
        if (ua.n3 == ub.n3) {
          for (size_t c = a; c <= b; ++c) store(c, ua);
          return;
        }
        if (b - a <= 1) {
          store(a, ua);
          store(b, ub);
          return;
        }
        const size_t mid = (a + b) / 2;
        const AddressedUnit um = address(mid);
        resolve(a, mid, ua, um);
        resolve(mid, b, um, ub);
      };
  size_t start = 0;
  while (start < core.size()) {
    size_t end = start;
    while (end + 1 < core.size() && core[end + 1] == core[end] + 1 &&
           core[end + 1] / width == core[start] / width) {
      ++end;
    }
    resolve(start, end, address(start), address(end));
    start = end + 1;
  }
}

// The moments of the reference over the window of half-width `half`.
WindowMoments Moments(const ReferenceCore& core,
                      const std::vector<float>& squares, int half,
                      std::vector<float>* scratch) {
  std::vector<float> sums, sum_squares;
  const cv::Rect& roi = core.roi;
  BoxSums(core.reference, roi.width, roi.height, half, scratch, &sums);
  BoxSums(squares, roi.width, roi.height, half, scratch, &sum_squares);
  const float n = static_cast<float>((2 * half + 1) * (2 * half + 1));
  WindowMoments out;
  out.half = half;
  out.sum.resize(core.core.size());
  out.variance.resize(core.core.size());
  for (size_t c = 0; c < core.core.size(); ++c) {
    const size_t i = static_cast<size_t>(core.core[c]);
    out.sum[c] = sums[i];
    out.variance[c] = sum_squares[i] - sums[i] * sums[i] / n;
  }
  return out;
}

// The window moments, and the local variance v(q) over each 3 x 3
// neighbourhood with its mean over the window's inner (2h - 1)^2 pixels.
void ReferenceSums(int window_half, int wide_half, ReferenceCore* out) {
  const std::vector<float>& reference = out->reference;
  const int width = out->roi.width, height = out->roi.height;
  std::vector<float> squares(reference.size());
  for (size_t i = 0; i < reference.size(); ++i) {
    squares[i] = reference[i] * reference[i];
  }
  std::vector<float> sums, sum_squares, scratch;
  out->window = Moments(*out, squares, window_half, &scratch);
  out->wide_window = Moments(*out, squares, wide_half, &scratch);
  BoxSums(reference, width, height, 1, &scratch, &sums);
  BoxSums(squares, width, height, 1, &scratch, &sum_squares);
  std::vector<float> local(reference.size(), 0.0f);
  for (size_t i = 0; i < local.size(); ++i) {
    local[i] = std::max(0.0f, sum_squares[i] - sums[i] * sums[i] / 9.0f) / 9.0f;
  }
  const int h = window_half;
  BoxSums(local, width, height, h - 1, &scratch, &sums);
  const float inner = static_cast<float>((2 * h - 1) * (2 * h - 1));
  const size_t cores = out->core.size();
  out->centre_variance.resize(cores);
  out->window_local_variance.resize(cores);
  for (size_t c = 0; c < cores; ++c) {
    const size_t i = static_cast<size_t>(out->core[c]);
    out->centre_variance[c] = local[i];
    out->window_local_variance[c] = sums[i] / inner;
  }
}

}  // namespace

ReferenceCore FindReferenceCore(const Calibration& calibration,
                                const Panorama& panorama, const cv::Mat& image,
                                int id, int window_half, int wide_half) {
  ReferenceCore out;
  out.eye = id;
  const double inner = panorama.eye(id).disc_radius - window_half - 1.0;
  FindCore(panorama, image, wide_half, inner, &out);
  if (out.core.empty()) return out;
  AddressUnits(calibration.unit, &out);
  ReferenceSums(window_half, wide_half, &out);
  return out;
}

}  // namespace omma
