#include "detect/caltag_detector.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <variant>

#include "model/caltag_codes.h"
#include "model/statistics.h"

namespace omma {
namespace {

// ---------------------------------------------------------------------------
// Image preparation.

// Scratch images kept per thread from call to call: allocating
// image-sized buffers anew costs a page fault per page every time.
struct Workspace {
  cv::Mat single_channel, grey, valid, invalid, invalid_integral, smoothed;
  cv::Mat valid_f, weighted, small_weighted, small_valid, sum, count;
  cv::Mat small_mean, mean, dark, bright, smoothed_valid;
};

Workspace& ThreadWorkspace() {
  thread_local Workspace workspace;
  return workspace;
}

// The workspace holds about 32 bytes per pixel; it is kept for images up
// to this size (sub-images, photographs) and released after larger ones.
constexpr size_t kMaxKeptPixels = size_t{1} << 22;

// Releases the thread's workspace on leaving a call on a large image,
// whichever way the call ends.
class WorkspaceGuard {
 public:
  explicit WorkspaceGuard(size_t pixels) : release_(pixels > kMaxKeptPixels) {}
  ~WorkspaceGuard() {
    if (release_) ThreadWorkspace() = Workspace();
  }
  WorkspaceGuard(const WorkspaceGuard&) = delete;
  WorkspaceGuard& operator=(const WorkspaceGuard&) = delete;

 private:
  bool release_;
};

// The image as the detector sees it (headers of the workspace's images).
struct PreparedImage {
  cv::Mat grey;              // CV_32FC1, robust black level 0, white level 1
  cv::Mat valid;             // CV_8UC1, 255 where a pixel may be used
  bool masked = false;       // some pixels are not valid
  cv::Mat invalid_integral;  // CV_32SC1 integral image of (valid == 0)
  cv::Mat smoothed;          // grey with a Gaussian blur, for corner refinement
  bool has_contrast = false;
};

// The image's one grey channel (colour converted), of any accepted depth.
cv::Mat SingleChannel(const cv::Mat& image, Workspace* ws) {
  const int depth = image.depth();
  if (depth != CV_8U && depth != CV_16U && depth != CV_32F) {
    throw std::invalid_argument(
        "DetectCaltag: expected an 8- or 16-bit unsigned or 32-bit float "
        "image, got " +
        cv::typeToString(image.type()));
  }
  switch (image.channels()) {
    case 1:
      return image;
    case 3:
      cv::cvtColor(image, ws->single_channel, cv::COLOR_BGR2GRAY);
      return ws->single_channel;
    case 4:
      cv::cvtColor(image, ws->single_channel, cv::COLOR_BGRA2GRAY);
      return ws->single_channel;
    default:
      throw std::invalid_argument(
          "DetectCaltag: expected 1, 3 or 4 channels, got " +
          std::to_string(image.channels()));
  }
}

float ValueAt(const cv::Mat& image, int y, int x) {
  switch (image.depth()) {
    case CV_8U:
      return image.at<uint8_t>(y, x);
    case CV_16U:
      return image.at<uint16_t>(y, x);
    default:
      return image.at<float>(y, x);
  }
}

// The 1st and 99th percentiles (LowerQuantile) of the valid pixels, on a
// sparse sample.
std::pair<float, float> RobustLevels(const cv::Mat& grey,
                                     const cv::Mat& valid) {
  constexpr double kMaxSamples = 10000;
  const int step = std::max(
      1, static_cast<int>(std::ceil(std::sqrt(grey.total() / kMaxSamples))));
  std::vector<double> samples;
  for (int y = 0; y < grey.rows; y += step) {
    const uint8_t* v = valid.ptr<uint8_t>(y);
    for (int x = 0; x < grey.cols; x += step) {
      if (v[x]) samples.push_back(ValueAt(grey, y, x));
    }
  }
  if (samples.empty()) return {0.0f, 0.0f};
  const auto black = static_cast<float>(LowerQuantile(samples, 0.01));
  const auto white =
      static_cast<float>(LowerQuantile(std::move(samples), 0.99));
  return {black, white};
}

void PrepareMask(const cv::Mat& image, const cv::Mat& mask, Workspace* ws,
                 PreparedImage* prepared) {
  if (mask.empty()) {
    ws->valid.create(image.size(), CV_8UC1);
    ws->valid.setTo(255);
    prepared->valid = ws->valid;
    return;
  }
  if (mask.type() != CV_8UC1 || mask.size() != image.size()) {
    throw std::invalid_argument(
        "DetectCaltag: the mask must be CV_8UC1 of the image's size " +
        std::to_string(image.cols) + " x " + std::to_string(image.rows) +
        ", got " + cv::typeToString(mask.type()) + " " +
        std::to_string(mask.cols) + " x " + std::to_string(mask.rows));
  }
  cv::compare(mask, 0, ws->valid, cv::CMP_NE);
  prepared->valid = ws->valid;
  prepared->masked =
      cv::countNonZero(ws->valid) < static_cast<int>(ws->valid.total());
  if (prepared->masked) {
    cv::compare(mask, 0, ws->invalid, cv::CMP_EQ);
    ws->invalid &= 1;  // 0 or 1
    cv::integral(ws->invalid, ws->invalid_integral, CV_32S);
    prepared->invalid_integral = ws->invalid_integral;
  }
}

// The image for corner refinement: grey with a Gaussian blur of sigma_px,
// normalised by the blurred mask where there is one (a masked convolution),
// so that the dark outside of a sub-image's disc does not bleed in.
void Smooth(double sigma_px, Workspace* ws, PreparedImage* prepared) {
  if (sigma_px <= 0) {
    prepared->smoothed = ws->grey;
    return;
  }
  if (!prepared->masked) {
    cv::GaussianBlur(ws->grey, ws->smoothed, cv::Size(0, 0), sigma_px);
  } else {
    cv::GaussianBlur(ws->weighted, ws->smoothed, cv::Size(0, 0), sigma_px);
    cv::GaussianBlur(ws->valid_f, ws->smoothed_valid, cv::Size(0, 0), sigma_px);
    cv::max(ws->smoothed_valid, 1e-3, ws->smoothed_valid);
    cv::divide(ws->smoothed, ws->smoothed_valid, ws->smoothed);
  }
  prepared->smoothed = ws->smoothed;
}

PreparedImage PrepareImage(const cv::Mat& image, const cv::Mat& mask,
                           const CaltagDetectorOptions& o, Workspace* ws) {
  if (image.empty()) throw std::invalid_argument("DetectCaltag: empty image");
  PreparedImage prepared;
  const cv::Mat single = SingleChannel(image, ws);
  PrepareMask(image, mask, ws, &prepared);
  const auto [black, white] = RobustLevels(single, prepared.valid);
  // A range below 1e-6 of the black level (or of 1) is no picture.
  prepared.has_contrast =
      white - black > 1e-6f * std::max(1.0f, std::abs(black));
  if (!prepared.has_contrast) return prepared;
  single.convertTo(ws->grey, CV_32F, 1.0 / (white - black),
                   -black / (white - black));
  prepared.grey = ws->grey;
  if (prepared.masked) {
    prepared.valid.convertTo(ws->valid_f, CV_32F, 1.0 / 255.0);
    cv::multiply(ws->grey, ws->valid_f, ws->weighted);
  }
  Smooth(o.refinement_smoothing_px, ws, &prepared);
  return prepared;
}

// Whether the pixels within Chebyshev distance `half_px` (rounded up) of
// the pixel nearest to p are all inside the image and valid: a box sum of
// the invalid pixels' integral image.
bool IsClear(const PreparedImage& image, const cv::Point2d& p, double half_px) {
  constexpr double kFar = 1e9;  // also false for NaN
  if (!(std::abs(p.x) < kFar && std::abs(p.y) < kFar)) return false;
  const int half = static_cast<int>(std::ceil(half_px));
  const int x0 = static_cast<int>(std::lround(p.x)) - half;
  const int y0 = static_cast<int>(std::lround(p.y)) - half;
  const int x1 = x0 + 2 * half + 1, y1 = y0 + 2 * half + 1;  // exclusive
  if (x0 < 0 || y0 < 0 || x1 > image.valid.cols || y1 > image.valid.rows) {
    return false;
  }
  if (!image.masked) return true;
  const cv::Mat& sum = image.invalid_integral;
  return sum.at<int>(y1, x1) - sum.at<int>(y0, x1) - sum.at<int>(y1, x0) +
             sum.at<int>(y0, x0) ==
         0;
}

// Bilinear interpolation; callers keep p inside the image.
float Sample(const cv::Mat& grey, const cv::Point2d& p) {
  const int x0 =
      std::clamp(static_cast<int>(std::floor(p.x)), 0, grey.cols - 2);
  const int y0 =
      std::clamp(static_cast<int>(std::floor(p.y)), 0, grey.rows - 2);
  const float fx = static_cast<float>(std::clamp(p.x - x0, 0.0, 1.0));
  const float fy = static_cast<float>(std::clamp(p.y - y0, 0.0, 1.0));
  const float* row0 = grey.ptr<float>(y0) + x0;
  const float* row1 = grey.ptr<float>(y0 + 1) + x0;
  return (1 - fy) * ((1 - fx) * row0[0] + fx * row0[1]) +
         fy * ((1 - fx) * row1[0] + fx * row1[1]);
}

// ---------------------------------------------------------------------------
// Adaptive threshold and quad candidates.

int ThresholdWindow(const cv::Size& size, const CaltagDetectorOptions& o) {
  if (o.threshold_window_px > 0) return o.threshold_window_px;
  return std::max(31, std::min(size.width, size.height) / 5) | 1;
}

// The mean of the valid pixels in a window x window box around each pixel.
// The mean is smooth on the scale of the window: it is computed on the
// image area-averaged by a factor of about window / 16 and interpolated
// back (bilinear), a few times faster than at full resolution.
const cv::Mat& LocalMean(const PreparedImage& image, int window,
                         Workspace* ws) {
  const int factor = std::max(1, window / 16);
  const cv::Size small((image.grey.cols + factor - 1) / factor,
                       (image.grey.rows + factor - 1) / factor);
  const int small_window = std::max(3, (window / factor) | 1);
  const cv::Size box(small_window, small_window);
  const auto shrink = [&](const cv::Mat& full, cv::Mat* out) {
    if (factor > 1) {
      cv::resize(full, *out, small, 0, 0, cv::INTER_AREA);
    } else {
      full.copyTo(*out);
    }
  };
  if (image.masked) {  // PrepareImage made valid_f and weighted
    shrink(ws->weighted, &ws->small_weighted);
    shrink(ws->valid_f, &ws->small_valid);
    cv::boxFilter(ws->small_weighted, ws->sum, CV_32F, box, cv::Point(-1, -1),
                  false);
    cv::boxFilter(ws->small_valid, ws->count, CV_32F, box, cv::Point(-1, -1),
                  false);
    cv::max(ws->count, 1e-3, ws->count);
    cv::divide(ws->sum, ws->count, ws->small_mean);
  } else {
    shrink(image.grey, &ws->small_weighted);
    cv::boxFilter(ws->small_weighted, ws->small_mean, CV_32F, box);
  }
  if (factor == 1) return ws->small_mean;
  cv::resize(ws->small_mean, ws->mean, image.grey.size(), 0, 0,
             cv::INTER_LINEAR);
  return ws->mean;
}

// Dark and bright pixels against the local mean, each eroded by one pixel
// (3 x 3) so that squares that touch at a grid corner become separate
// regions.
void DarkAndBright(const PreparedImage& image, const CaltagDetectorOptions& o,
                   Workspace* ws) {
  const cv::Mat& mean =
      LocalMean(image, ThresholdWindow(image.grey.size(), o), ws);
  const float offset = static_cast<float>(o.threshold_offset);
  ws->dark.create(image.grey.size(), CV_8UC1);
  ws->bright.create(image.grey.size(), CV_8UC1);
  for (int y = 0; y < image.grey.rows; ++y) {
    const float* g = image.grey.ptr<float>(y);
    const float* m = mean.ptr<float>(y);
    const uint8_t* v = image.valid.ptr<uint8_t>(y);
    uint8_t* d = ws->dark.ptr<uint8_t>(y);
    uint8_t* b = ws->bright.ptr<uint8_t>(y);
    for (int x = 0; x < image.grey.cols; ++x) {
      d[x] = (v[x] && g[x] < m[x] - offset) ? 255 : 0;
      b[x] = (v[x] && g[x] > m[x] + offset) ? 255 : 0;
    }
  }
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::erode(ws->dark, ws->dark, kernel);
  cv::erode(ws->bright, ws->bright, kernel);
}

// A quad candidate: four corners in clockwise order on the screen (positive
// shoelace area with y down), starting anywhere.
struct Quad {
  std::array<cv::Point2d, 4> corners;
  bool dark = false;  // a black square with white code cells
};

double SignedArea(const std::array<cv::Point2d, 4>& c) {
  double twice = 0.0;
  for (int i = 0; i < 4; ++i) {
    const cv::Point2d& a = c[i];
    const cv::Point2d& b = c[(i + 1) % 4];
    twice += a.x * b.y - b.x * a.y;
  }
  return 0.5 * twice;
}

double MinSide(const std::array<cv::Point2d, 4>& c) {
  double side = INFINITY;
  for (int i = 0; i < 4; ++i)
    side = std::min(side, cv::norm(c[(i + 1) % 4] - c[i]));
  return side;
}

double MaxSide(const std::array<cv::Point2d, 4>& c) {
  double side = 0.0;
  for (int i = 0; i < 4; ++i)
    side = std::max(side, cv::norm(c[(i + 1) % 4] - c[i]));
  return side;
}

// A line n . p = d with unit normal n.
struct Line {
  cv::Point2d normal;
  double offset = 0.0;
};

std::optional<cv::Point2d> Intersect(const Line& a, const Line& b) {
  const double det = a.normal.x * b.normal.y - a.normal.y * b.normal.x;
  if (std::abs(det) < 1e-9) return std::nullopt;
  return cv::Point2d((a.offset * b.normal.y - b.offset * a.normal.y) / det,
                     (a.normal.x * b.offset - b.normal.x * a.offset) / det);
}

// Least-squares line through the middle part of the contour run from
// index `from` to `to` (cyclic), pushed `outward_px` away from `centre`.
std::optional<Line> FitSide(const std::vector<cv::Point>& contour, int from,
                            int to, const cv::Point2d& centre,
                            double outward_px) {
  constexpr double kTrim = 0.2;  // of the side at each end: rounded corners
  const int n = static_cast<int>(contour.size());
  const int length = ((to - from) % n + n) % n;
  const int skip = static_cast<int>(kTrim * length);
  std::vector<cv::Point2f> points;
  for (int i = skip; i <= length - skip; ++i) {
    points.emplace_back(contour[(from + i) % n]);
  }
  if (points.size() < 4) return std::nullopt;
  cv::Vec4f fit;
  cv::fitLine(points, fit, cv::DIST_L2, 0, 0.01, 0.01);
  Line line;
  line.normal = cv::Point2d(-fit[1], fit[0]);
  line.offset = line.normal.dot(cv::Point2d(fit[2], fit[3]));
  if (line.normal.dot(centre) > line.offset) {  // normal towards the outside
    line.normal = -line.normal;
    line.offset = -line.offset;
  }
  line.offset += outward_px;
  return line;
}

int IndexOf(const std::vector<cv::Point>& contour, const cv::Point& p) {
  return static_cast<int>(std::find(contour.begin(), contour.end(), p) -
                          contour.begin());
}

// The region's boundary pixels lie half a pixel inside its edge, and the
// erosion took another pixel: the fitted sides move out by this much.
constexpr double kEdgeOffsetPx = 1.5;

// A 4-gon approximation of a contour with its sides refitted as lines.
std::optional<std::array<cv::Point2d, 4>> QuadFromContour(
    const std::vector<cv::Point>& contour) {
  constexpr double kApproxFraction = 0.04;  // of the perimeter
  std::vector<cv::Point> polygon;
  cv::approxPolyDP(contour, polygon,
                   kApproxFraction * cv::arcLength(contour, true), true);
  if (polygon.size() != 4 || !cv::isContourConvex(polygon)) {
    return std::nullopt;
  }
  std::array<int, 4> index;
  cv::Point2d centre(0, 0);
  for (int i = 0; i < 4; ++i) {
    index[i] = IndexOf(contour, polygon[i]);
    centre += 0.25 * cv::Point2d(polygon[i]);
  }
  std::array<Line, 4> sides;
  for (int i = 0; i < 4; ++i) {
    const std::optional<Line> side =
        FitSide(contour, index[i], index[(i + 1) % 4], centre, kEdgeOffsetPx);
    if (!side) return std::nullopt;
    sides[i] = *side;
  }
  std::array<cv::Point2d, 4> corners;
  for (int i = 0; i < 4; ++i) {
    const std::optional<cv::Point2d> corner =
        Intersect(sides[(i + 3) % 4], sides[i]);
    // A refitted corner far from the polygon's vertex means a bad fit.
    if (!corner || cv::norm(*corner - cv::Point2d(polygon[i])) >
                       0.25 * cv::arcLength(polygon, true) / 4) {
      return std::nullopt;
    }
    corners[i] = *corner;
  }
  if (SignedArea(corners) < 0) std::reverse(corners.begin(), corners.end());
  return corners;
}

// Outer contours that hold a hole (a marker's code cells), as quads.
std::vector<Quad> FindQuads(const cv::Mat& binary, bool dark,
                            const CaltagDetectorOptions& o) {
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(binary, contours, hierarchy, cv::RETR_CCOMP,
                   cv::CHAIN_APPROX_NONE);
  const double max_side =
      o.max_marker_side_fraction * std::min(binary.cols, binary.rows);
  std::vector<Quad> quads;
  for (size_t i = 0; i < contours.size(); ++i) {
    const bool outer = hierarchy[i][3] < 0;
    const bool has_hole = hierarchy[i][2] >= 0;
    if (!outer || !has_hole) continue;
    const cv::Rect box = cv::boundingRect(contours[i]);
    if (std::max(box.width, box.height) < o.min_marker_side_px) continue;
    if (std::min(box.width, box.height) > 1.5 * max_side) continue;
    const auto corners = QuadFromContour(contours[i]);
    if (!corners) continue;
    if (MinSide(*corners) < o.min_marker_side_px ||
        MaxSide(*corners) > max_side) {
      continue;
    }
    quads.push_back({*corners, dark});
  }
  return quads;
}

// ---------------------------------------------------------------------------
// Decoding.

// Marker cells: (u, v) in [0, 8]^2, u to the right and v down in the
// upright marker, (0, 0) at its top-left corner.
constexpr double kCells = 8.0;

cv::Point2d Apply(const cv::Matx33d& h, double x, double y) {
  const double w = h(2, 0) * x + h(2, 1) * y + h(2, 2);
  return {(h(0, 0) * x + h(0, 1) * y + h(0, 2)) / w,
          (h(1, 0) * x + h(1, 1) * y + h(1, 2)) / w};
}

// Cells (u, v) -> image with corner 0 at the top-left, 1 top-right, ...
cv::Matx33d CellsToImage(const Quad& quad) {
  const std::vector<cv::Point2f> cells = {
      {0, 0}, {kCells, 0}, {kCells, kCells}, {0, kCells}};
  std::vector<cv::Point2f> image;
  for (const cv::Point2d& c : quad.corners) image.emplace_back(c);
  return cv::Matx33d(cv::getPerspectiveTransform(cells, image));
}

bool IsValidCodeword(uint16_t code) {
  return CaltagCrc6(static_cast<uint16_t>(code >> 6)) == (code & 0x3f);
}

// Code table index of every 16-bit word, -1 when not in the table.
const std::vector<int16_t>& CodeIndexByWord() {
  static const std::vector<int16_t> index = [] {
    std::vector<int16_t> table(1 << 16, -1);
    const std::vector<uint16_t>& codes = CaltagCodeTable();
    for (size_t i = 0; i < codes.size(); ++i) {
      table[codes[i]] = static_cast<int16_t>(i);
    }
    return table;
  }();
  return index;
}

struct DecodeResult {
  std::optional<MarkerRejection> rejection;
  CaltagMarker marker;
};

DecodeResult Reject(MarkerRejection reason) { return {reason, {}}; }

// The mean grey level of the four samples at +-0.2 cells around a cell
// centre.
float CellLevel(const cv::Mat& grey, const cv::Matx33d& h, double u, double v) {
  constexpr double kSpread = 0.2;
  float sum = 0.0f;
  for (double du : {-kSpread, kSpread}) {
    for (double dv : {-kSpread, kSpread}) {
      sum += Sample(grey, Apply(h, u + du, v + dv));
    }
  }
  return 0.25f * sum;
}

// The 16 code bits of the quad read with corner 0 at the top-left (bit 15
// = code cell row 0, col 0), or why they cannot be read.
std::variant<uint16_t, MarkerRejection> ReadBits(
    const Quad& quad, const PreparedImage& image,
    const CaltagDetectorOptions& o) {
  const cv::Matx33d h = CellsToImage(quad);
  // The square's own colour: the middle of its two-cell plain border.
  float border = 0.0f;
  int border_samples = 0;
  for (double t = 1.0; t <= 7.0; t += 1.0) {
    for (const cv::Point2d& uv : {cv::Point2d(t, 1), cv::Point2d(t, 7),
                                  cv::Point2d(1, t), cv::Point2d(7, t)}) {
      border += Sample(image.grey, Apply(h, uv.x, uv.y));
      ++border_samples;
    }
  }
  border /= border_samples;
  std::array<float, 16> cells;
  float extreme = border;  // the code cell farthest from the border colour
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      const float level = CellLevel(image.grey, h, 2.5 + c, 2.5 + r);
      cells[4 * r + c] = level;
      if (std::abs(level - border) > std::abs(extreme - border)) {
        extreme = level;
      }
    }
  }
  // A black square's code has white cells, a white square's black ones.
  const float contrast = quad.dark ? extreme - border : border - extreme;
  if (contrast < o.min_marker_contrast) return MarkerRejection::kLowContrast;
  const float threshold = 0.5f * (border + extreme);
  uint16_t bits = 0;
  for (int i = 0; i < 16; ++i) {
    if (std::abs(cells[i] - threshold) < o.min_bit_margin * contrast) {
      return MarkerRejection::kUnclearBits;
    }
    if (cells[i] > threshold) bits |= static_cast<uint16_t>(1u << (15 - i));
  }
  return bits;
}

DecodeResult DecodeQuad(const Quad& quad, const PreparedImage& image,
                        const Board& board, const CaltagDetectorOptions& o) {
  for (const cv::Point2d& c : quad.corners) {
    if (!IsClear(image, c, o.mask_margin_px + 1.0)) {
      return Reject(MarkerRejection::kOutsideImage);
    }
  }
  const auto read = ReadBits(quad, image, o);
  if (const auto* reason = std::get_if<MarkerRejection>(&read)) {
    return Reject(*reason);
  }
  // Reading with corner k at the top-left turns the bits 90 degrees
  // counter-clockwise per step (RotateCode90). A few table codes have a
  // second rotation that passes the CRC, but no code of the table is a
  // rotation of another: exactly one rotation must be on the board.
  uint16_t code = std::get<uint16_t>(read);
  int valid_count = 0;
  int on_board_count = 0;
  int rotation = -1;
  int index = -1;
  for (int k = 0; k < 4; ++k, code = RotateCode90(code)) {
    if (!IsValidCodeword(code)) continue;
    ++valid_count;
    const int table_index = CodeIndexByWord()[code];
    const int marker_index = table_index - board.first_code();
    if (table_index < 0 || marker_index < 0 ||
        marker_index >= board.MarkerCount()) {
      continue;
    }
    ++on_board_count;
    rotation = k;
    index = marker_index;
  }
  if (valid_count == 0) return Reject(MarkerRejection::kNoValidCode);
  if (on_board_count == 0) return Reject(MarkerRejection::kNotOnBoard);
  if (on_board_count > 1) return Reject(MarkerRejection::kSeveralOnBoard);
  DecodeResult result;
  result.marker.row = index / board.cols();
  result.marker.col = index % board.cols();
  if (board.MarkerIsBlack(result.marker.row, result.marker.col) != quad.dark) {
    return Reject(MarkerRejection::kWrongColour);
  }
  // Corner k is the marker's top-left, k + 1 top-right, k + 2 bottom-right,
  // k + 3 bottom-left; Board::MarkerCorners runs BL, BR, TR, TL.
  const int k = rotation;
  result.marker.corners_px = {quad.corners[(k + 3) % 4],
                              quad.corners[(k + 2) % 4],
                              quad.corners[(k + 1) % 4], quad.corners[k]};
  return result;
}

// ---------------------------------------------------------------------------
// Grid geometry: homographies from grid coordinates (x = grid_col,
// y = grid_row, up the board) to image pixels.

cv::Point2d GridPoint(const Board& board, int corner_id) {
  return {static_cast<double>(board.CornerCol(corner_id)),
          static_cast<double>(board.CornerRow(corner_id))};
}

// Translates the centroid to the origin and scales the mean distance to
// sqrt(2) (Hartley's normalisation for the DLT).
cv::Matx33d Normalisation(const std::vector<cv::Point2d>& points) {
  cv::Point2d centroid(0, 0);
  for (const cv::Point2d& p : points) centroid += p;
  centroid *= 1.0 / points.size();
  double mean_distance = 0.0;
  for (const cv::Point2d& p : points) mean_distance += cv::norm(p - centroid);
  mean_distance /= points.size();
  const double s = std::sqrt(2.0) / std::max(mean_distance, 1e-12);
  return {s, 0, -s * centroid.x, 0, s, -s * centroid.y, 0, 0, 1};
}

// Least-squares homography with to ~ H from, by the normalised DLT with
// h33 = 1 in the normalised frames (the centroid of `from` maps to a finite
// point): the normal equations of the 8 other entries, solved by LDLT.
// Needs 4 points or more, no three of four collinear.
std::optional<cv::Matx33d> FitHomography(const std::vector<cv::Point2d>& from,
                                         const std::vector<cv::Point2d>& to) {
  if (from.size() < 4 || from.size() != to.size()) return std::nullopt;
  const cv::Matx33d t_from = Normalisation(from);
  const cv::Matx33d t_to = Normalisation(to);
  Eigen::Matrix<double, 8, 8> ata = Eigen::Matrix<double, 8, 8>::Zero();
  Eigen::Matrix<double, 8, 1> atb = Eigen::Matrix<double, 8, 1>::Zero();
  for (size_t i = 0; i < from.size(); ++i) {
    const cv::Point2d a = Apply(t_from, from[i].x, from[i].y);
    const cv::Point2d b = Apply(t_to, to[i].x, to[i].y);
    Eigen::Matrix<double, 8, 1> row_x, row_y;
    row_x << a.x, a.y, 1, 0, 0, 0, -b.x * a.x, -b.x * a.y;
    row_y << 0, 0, 0, a.x, a.y, 1, -b.y * a.x, -b.y * a.y;
    ata.selfadjointView<Eigen::Lower>().rankUpdate(row_x);
    ata.selfadjointView<Eigen::Lower>().rankUpdate(row_y);
    atb += b.x * row_x + b.y * row_y;
  }
  const Eigen::LDLT<Eigen::Matrix<double, 8, 8>, Eigen::Lower> ldlt(ata);
  const Eigen::VectorXd d = ldlt.vectorD().cwiseAbs();
  if (ldlt.info() != Eigen::Success || !(d.minCoeff() > 1e-10 * d.maxCoeff())) {
    return std::nullopt;
  }
  const Eigen::Matrix<double, 8, 1> h = ldlt.solve(atb);
  const cv::Matx33d normalised(h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7),
                               1.0);
  cv::Matx33d result = t_to.inv() * normalised * t_from;
  if (std::abs(result(2, 2)) < 1e-12) return std::nullopt;
  return result * (1.0 / result(2, 2));
}

// d(image)/d(grid) of the homography at grid point (x, y).
cv::Matx22d Jacobian(const cv::Matx33d& h, double x, double y) {
  const double w = h(2, 0) * x + h(2, 1) * y + h(2, 2);
  const cv::Point2d p = Apply(h, x, y);
  return {(h(0, 0) - p.x * h(2, 0)) / w, (h(0, 1) - p.x * h(2, 1)) / w,
          (h(1, 0) - p.y * h(2, 0)) / w, (h(1, 1) - p.y * h(2, 1)) / w};
}

cv::Point2d Times(const cv::Matx22d& j, double x, double y) {
  return {j(0, 0) * x + j(0, 1) * y, j(1, 0) * x + j(1, 1) * y};
}

// The shorter of the two projected grid steps at a corner, px.
double PitchPx(const cv::Matx22d& j) {
  return std::min(cv::norm(Times(j, 1, 0)), cv::norm(Times(j, 0, 1)));
}

// Distance from a corner to the nearest code cell (a quarter pitch along
// both grid axes into each of the four squares), px.
double CodeDistancePx(const cv::Matx22d& j) {
  double distance = INFINITY;
  for (double sx : {-0.25, 0.25}) {
    for (double sy : {-0.25, 0.25}) {
      distance = std::min(distance, cv::norm(Times(j, sx, sy)));
    }
  }
  return distance;
}

// ---------------------------------------------------------------------------
// Marker consistency.

double MarkerSidePx(const CaltagMarker& m) {
  double sum = 0.0;
  for (int i = 0; i < 4; ++i)
    sum += cv::norm(m.corners_px[(i + 1) % 4] - m.corners_px[i]);
  return 0.25 * sum;
}

// The largest distance of a marker's corners from their positions under h.
double MarkerError(const CaltagMarker& m, const Board& board,
                   const cv::Matx33d& h) {
  const std::array<int, 4> ids = board.MarkerCorners(m.row, m.col);
  double error = 0.0;
  for (int i = 0; i < 4; ++i) {
    const cv::Point2d grid = GridPoint(board, ids[i]);
    error =
        std::max(error, cv::norm(Apply(h, grid.x, grid.y) - m.corners_px[i]));
  }
  return error;
}

void AddMarkerCorners(const CaltagMarker& m, const Board& board,
                      std::vector<cv::Point2d>* grid,
                      std::vector<cv::Point2d>* pixels) {
  const std::array<int, 4> ids = board.MarkerCorners(m.row, m.col);
  for (int i = 0; i < 4; ++i) {
    grid->push_back(GridPoint(board, ids[i]));
    pixels->push_back(m.corners_px[i]);
  }
}

void CountRejection(MarkerRejection reason, int count,
                    CaltagDetectionStats* stats) {
  stats->markers_rejected[static_cast<int>(reason)] += count;
}

// Markers decoded more than once: kept once when the quads agree, else
// dropped.
std::vector<CaltagMarker> RemoveDuplicates(
    const std::vector<CaltagMarker>& decoded, const Board& board,
    const CaltagDetectorOptions& o, CaltagDetectionStats* stats) {
  std::map<int, std::vector<const CaltagMarker*>> by_index;
  for (const CaltagMarker& m : decoded) {
    by_index[board.MarkerIndex(m.row, m.col)].push_back(&m);
  }
  std::vector<CaltagMarker> unique;
  for (const auto& [index, copies] : by_index) {
    const CaltagMarker& first = *copies.front();
    const double tolerance =
        o.marker_consistency_tolerance * MarkerSidePx(first);
    bool agree = true;
    for (const CaltagMarker* other : copies) {
      for (int i = 0; i < 4; ++i) {
        agree &=
            cv::norm(other->corners_px[i] - first.corners_px[i]) <= tolerance;
      }
    }
    if (agree) {
      unique.push_back(first);
      CountRejection(MarkerRejection::kDuplicate,
                     static_cast<int>(copies.size()) - 1, stats);
    } else {
      CountRejection(MarkerRejection::kDuplicate,
                     static_cast<int>(copies.size()), stats);
    }
  }
  return unique;
}

struct ConsistentMarkers {
  std::vector<CaltagMarker> markers;
  cv::Matx33d grid_to_image;
};

// Drops the markers that disagree with the grid-to-image homography of the
// others: RANSAC over all corners, then least-squares refits on the markers
// whose corners all lie within tolerance.
ConsistentMarkers KeepConsistentMarkers(std::vector<CaltagMarker> decoded,
                                        const Board& board,
                                        const CaltagDetectorOptions& o,
                                        CaltagDetectionStats* stats) {
  ConsistentMarkers result;
  decoded = RemoveDuplicates(decoded, board, o, stats);
  const auto give_up = [&](MarkerRejection reason) {
    CountRejection(reason, static_cast<int>(decoded.size()), stats);
    return ConsistentMarkers{};
  };
  if (decoded.empty()) return result;
  if (static_cast<int>(decoded.size()) < o.min_markers) {
    return give_up(MarkerRejection::kTooFewMarkers);
  }
  std::vector<double> sides;
  for (const CaltagMarker& m : decoded) sides.push_back(MarkerSidePx(m));
  const double ransac_px =
      o.marker_consistency_tolerance * UpperMedian(std::move(sides));
  std::vector<cv::Point2d> grid, pixels;
  for (const CaltagMarker& m : decoded)
    AddMarkerCorners(m, board, &grid, &pixels);
  const cv::Mat ransac = cv::findHomography(grid, pixels, cv::RANSAC, ransac_px,
                                            cv::noArray(), 2000, 0.999);
  if (ransac.empty()) return give_up(MarkerRejection::kInconsistent);
  cv::Matx33d h(ransac);
  constexpr int kRefits = 3;
  std::vector<bool> inlier(decoded.size());
  for (int pass = 0; pass < kRefits; ++pass) {
    grid.clear();
    pixels.clear();
    for (size_t i = 0; i < decoded.size(); ++i) {
      const double tolerance =
          o.marker_consistency_tolerance * MarkerSidePx(decoded[i]);
      inlier[i] = MarkerError(decoded[i], board, h) <= tolerance;
      if (inlier[i]) AddMarkerCorners(decoded[i], board, &grid, &pixels);
    }
    if (static_cast<int>(grid.size()) < 4 * o.min_markers) {
      return give_up(MarkerRejection::kTooFewMarkers);
    }
    const std::optional<cv::Matx33d> refit = FitHomography(grid, pixels);
    if (!refit) return give_up(MarkerRejection::kInconsistent);
    h = *refit;
  }
  for (size_t i = 0; i < decoded.size(); ++i) {
    const double tolerance =
        o.marker_consistency_tolerance * MarkerSidePx(decoded[i]);
    if (MarkerError(decoded[i], board, h) <= tolerance) {
      result.markers.push_back(decoded[i]);
    } else {
      CountRejection(MarkerRejection::kInconsistent, 1, stats);
    }
  }
  if (static_cast<int>(result.markers.size()) < o.min_markers) {
    decoded = result.markers;
    return give_up(MarkerRejection::kTooFewMarkers);
  }
  result.grid_to_image = h;
  return result;
}

// ---------------------------------------------------------------------------
// Corner refinement and validation.

// cv::cornerSubPix in a window inside the X of plain-border cells around
// the corner; nullopt when the window leaves the valid pixels or the
// corner moves too far from its estimate.
std::optional<cv::Point2d> RefineCorner(const PreparedImage& image,
                                        const cv::Point2d& estimate,
                                        const cv::Matx22d& j,
                                        const CaltagDetectorOptions& o) {
  // The square window and the pixels its gradients need, one more, must
  // be valid where the refinement starts and ends; near the mask the window
  // shrinks.
  const auto reach = [&](int half) { return half + 1.0 + o.mask_margin_px; };
  const int widest = std::min(
      static_cast<int>(o.refinement_window_fraction * CodeDistancePx(j)),
      o.max_refinement_window_px);
  for (int half = widest; half >= o.min_refinement_window_px; --half) {
    if (!IsClear(image, estimate, reach(half))) continue;
    std::vector<cv::Point2f> corner = {cv::Point2f(estimate)};
    cv::cornerSubPix(
        image.smoothed, corner, cv::Size(half, half), cv::Size(-1, -1),
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 40,
                         1e-3));
    const cv::Point2d refined(corner[0]);
    if (!std::isfinite(refined.x) || !std::isfinite(refined.y) ||
        cv::norm(refined - estimate) > o.max_refinement_shift * PitchPx(j)) {
      return std::nullopt;
    }
    if (IsClear(image, refined, reach(half))) return refined;
  }
  return std::nullopt;
}

bool SquareIsBlack(int row, int col) { return ((row + col) % 2 + 2) % 2 == 1; }

// The board's colours around corner (row, col): on an ellipse (a circle of
// validation_radius pitches on the board) the arcs within 25 degrees of
// each square's diagonal must all show that square's colour, the two
// colours must differ by min_corner_contrast, and the whole ellipse must
// cross between them exactly four times.
bool ValidateCorner(const PreparedImage& image, const cv::Point2d& corner,
                    const cv::Matx22d& j, int row, int col,
                    const CaltagDetectorOptions& o) {
  constexpr int kSamples = 48;
  constexpr double kCoreArc = 25.0 * M_PI / 180.0;  // about each diagonal
  constexpr double kHysteresis = 0.15;              // of the contrast
  std::array<float, kSamples> level;
  std::array<int, kSamples> core;  // 1 black, 2 white, 0 near an edge
  double black_sum = 0.0, white_sum = 0.0;
  int black_count = 0, white_count = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double angle = 2.0 * M_PI * (i + 0.5) / kSamples;
    const double gx = std::cos(angle), gy = std::sin(angle);
    const cv::Point2d p =
        corner + Times(j, o.validation_radius * gx, o.validation_radius * gy);
    if (!IsClear(image, p, 1.0 + o.mask_margin_px)) return false;
    level[i] = Sample(image.grey, p);
    const double from_diagonal =
        std::abs(std::fmod(angle, M_PI / 2.0) - M_PI / 4.0);
    core[i] = 0;
    if (from_diagonal > kCoreArc) continue;
    const bool black =
        SquareIsBlack(row + (gy > 0 ? 0 : -1), col + (gx > 0 ? 0 : -1));
    core[i] = black ? 1 : 2;
    (black ? black_sum : white_sum) += level[i];
    ++(black ? black_count : white_count);
  }
  const double black_level = black_sum / black_count;
  const double white_level = white_sum / white_count;
  const double contrast = white_level - black_level;
  if (contrast < o.min_corner_contrast) return false;
  const double threshold = 0.5 * (black_level + white_level);
  for (int i = 0; i < kSamples; ++i) {
    if (core[i] == 1 && level[i] >= threshold) return false;
    if (core[i] == 2 && level[i] <= threshold) return false;
  }
  // Transitions with hysteresis, starting from a core sample's colour.
  const double band = kHysteresis * contrast;
  int first = 0;
  while (core[first] == 0) ++first;
  bool white = core[first] == 2;
  int transitions = 0;
  for (int step = 1; step <= kSamples; ++step) {
    const float v = level[(first + step) % kSamples];
    if (white && v < threshold - band) {
      white = false;
      ++transitions;
    } else if (!white && v > threshold + band) {
      white = true;
      ++transitions;
    }
  }
  return transitions == 4;
}

// ---------------------------------------------------------------------------
// Corners: from decoded markers, then predicted round by round.

class CornerLocator {
 public:
  CornerLocator(const PreparedImage& image, const Board& board,
                const cv::Matx33d& grid_to_image,
                const CaltagDetectorOptions& o, CaltagDetectionStats* stats)
      : image_(image),
        board_(board),
        grid_to_image_(grid_to_image),
        o_(o),
        stats_(stats),
        support_tried_(board.CornerCount(), -1) {}

  void AddMarkerCorners(const std::vector<CaltagMarker>& markers) {
    std::map<int, std::pair<cv::Point2d, int>> sums;
    for (const CaltagMarker& m : markers) {
      const std::array<int, 4> ids = board_.MarkerCorners(m.row, m.col);
      for (int i = 0; i < 4; ++i) {
        sums[ids[i]].first += m.corners_px[i];
        ++sums[ids[i]].second;
      }
    }
    stats_->corners_from_markers = static_cast<int>(sums.size());
    for (const auto& [id, sum] : sums) {
      support_tried_[id] = kFromMarker;
      const cv::Point2d estimate = sum.first * (1.0 / sum.second);
      const cv::Point2d grid = GridPoint(board_, id);
      TryCorner(id, estimate, Jacobian(grid_to_image_, grid.x, grid.y), false);
    }
  }

  // Predicts missing corners from refined neighbours until a round adds
  // none.
  void AddPredictedCorners() {
    constexpr int kMaxRounds = 20;
    for (int round = 0; round < kMaxRounds; ++round) {
      const size_t before = found_.size();
      for (int id = 0; id < board_.CornerCount(); ++id) {
        if (found_.count(id) || support_tried_[id] == kFromMarker) continue;
        PredictCorner(id);
      }
      if (found_.size() == before) break;
    }
    stats_->corners_predicted = static_cast<int>(predicted_.size());
    stats_->corners_refined = static_cast<int>(refined_.size());
  }

  // Drops the corners farther than max_neighbour_residual pitches from the
  // homography fitted to their refined neighbours: refinements gone astray
  // (in strong noise beside the mask, say) that passed validation.
  void DropNeighbourOutliers() {
    std::vector<int> outliers;
    for (const auto& [id, corner] : found_) {
      std::vector<cv::Point2d> grid, pixels;
      Support(corner.grid_row, corner.grid_col, &grid, &pixels);
      if (static_cast<int>(grid.size()) < o_.min_prediction_support ||
          !SpansTwoByTwo(grid)) {
        continue;
      }
      const std::optional<cv::Matx33d> local = FitHomography(grid, pixels);
      if (!local) continue;
      const cv::Point2d predicted =
          Apply(*local, corner.grid_col, corner.grid_row);
      const double pitch =
          PitchPx(Jacobian(*local, corner.grid_col, corner.grid_row));
      if (cv::norm(predicted - corner.position_px) >
          o_.max_neighbour_residual * pitch) {
        outliers.push_back(id);
      }
    }
    for (int id : outliers) found_.erase(id);
    stats_->corners_off_grid = static_cast<int>(outliers.size());
    stats_->corners_validated = static_cast<int>(found_.size());
  }

  std::vector<CaltagCorner> Corners() const {
    std::vector<CaltagCorner> corners;
    for (const auto& [id, corner] : found_) corners.push_back(corner);
    return corners;
  }

 private:
  static constexpr int kFromMarker = 1 << 20;

  void TryCorner(int id, const cv::Point2d& estimate, const cv::Matx22d& j,
                 bool predicted) {
    const std::optional<cv::Point2d> refined =
        RefineCorner(image_, estimate, j, o_);
    if (!refined) return;
    refined_.insert(id);
    const int row = board_.CornerRow(id), col = board_.CornerCol(id);
    if (!ValidateCorner(image_, *refined, j, row, col, o_)) return;
    found_[id] = CaltagCorner{row, col, *refined, predicted};
  }

  // Refined corners within prediction_radius grid steps of (row, col),
  // itself excluded.
  void Support(int row, int col, std::vector<cv::Point2d>* grid,
               std::vector<cv::Point2d>* pixels) const {
    const int r = o_.prediction_radius;
    for (int dr = -r; dr <= r; ++dr) {
      for (int dc = -r; dc <= r; ++dc) {
        const int nr = row + dr, nc = col + dc;
        if (nr < 0 || nc < 0 || nr > board_.rows() || nc > board_.cols() ||
            (dr == 0 && dc == 0)) {
          continue;
        }
        const auto it = found_.find(board_.CornerId(nr, nc));
        if (it == found_.end()) continue;
        grid->emplace_back(nc, nr);
        pixels->push_back(it->second.position_px);
      }
    }
  }

  // Two rows holding two support corners each, and two such columns: then
  // the support is not one line plus a point, and a homography is fixed.
  static bool SpansTwoByTwo(const std::vector<cv::Point2d>& grid) {
    std::map<double, int> per_row, per_col;
    for (const cv::Point2d& g : grid) {
      ++per_col[g.x];
      ++per_row[g.y];
    }
    const auto lines_with_two = [](const std::map<double, int>& count) {
      int lines = 0;
      for (const auto& [line, n] : count) lines += n >= 2;
      return lines;
    };
    return lines_with_two(per_row) >= 2 && lines_with_two(per_col) >= 2;
  }

  void PredictCorner(int id) {
    const int row = board_.CornerRow(id), col = board_.CornerCol(id);
    const cv::Point2d global = Apply(grid_to_image_, col, row);
    if (!IsClear(image_, global, 0.0)) return;
    std::vector<cv::Point2d> grid, pixels;
    Support(row, col, &grid, &pixels);
    const int support = static_cast<int>(grid.size());
    if (support < o_.min_prediction_support || support <= support_tried_[id]) {
      return;
    }
    support_tried_[id] = support;
    if (!SpansTwoByTwo(grid)) return;
    const std::optional<cv::Matx33d> local = FitHomography(grid, pixels);
    if (!local) return;
    const cv::Point2d estimate = Apply(*local, col, row);
    const cv::Matx22d j = Jacobian(*local, col, row);
    // The prediction must agree with the markers' homography as a marker
    // must: a local fit gone wrong would give a neighbour's id.
    if (cv::norm(estimate - global) >
        o_.marker_consistency_tolerance * PitchPx(j)) {
      return;
    }
    if (!IsClear(image_, estimate, 0.0)) return;
    predicted_.insert(id);
    TryCorner(id, estimate, j, true);
  }

  const PreparedImage& image_;
  const Board& board_;
  const cv::Matx33d grid_to_image_;
  const CaltagDetectorOptions& o_;
  CaltagDetectionStats* stats_;
  std::map<int, CaltagCorner> found_;
  std::set<int> predicted_;  // ids predicted inside the image
  std::set<int> refined_;    // ids whose refinement stayed near
  // Per corner: the support of its last prediction, kFromMarker for the
  // corners of decoded markers (never predicted), -1 when untried.
  std::vector<int> support_tried_;
};

std::vector<Quad> FindAllQuads(const PreparedImage& image,
                               const CaltagDetectorOptions& o, Workspace* ws) {
  DarkAndBright(image, o, ws);
  std::vector<Quad> quads = FindQuads(ws->dark, true, o);
  const std::vector<Quad> white = FindQuads(ws->bright, false, o);
  quads.insert(quads.end(), white.begin(), white.end());
  return quads;
}

}  // namespace

void CaltagDetectorOptions::Check() const {
  const auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(threshold_window_px == 0 ||
              (threshold_window_px >= 3 && threshold_window_px % 2 == 1),
          "threshold_window_px must be 0 (automatic) or odd and >= 3");
  require(threshold_offset >= 0 && threshold_offset < 0.5,
          "threshold_offset must be in [0, 0.5)");
  require(min_marker_side_px >= 4, "min_marker_side_px must be >= 4");
  require(max_marker_side_fraction > 0 && max_marker_side_fraction <= 1,
          "max_marker_side_fraction must be in (0, 1]");
  require(min_marker_contrast > 0 && min_marker_contrast < 1,
          "min_marker_contrast must be in (0, 1)");
  require(min_bit_margin >= 0 && min_bit_margin < 0.5,
          "min_bit_margin must be in [0, 0.5)");
  require(
      marker_consistency_tolerance > 0 && marker_consistency_tolerance < 0.5,
      "marker_consistency_tolerance must be in (0, 0.5)");
  require(min_markers >= 1, "min_markers must be >= 1");
  require(refinement_window_fraction > 0 && refinement_window_fraction <= 1,
          "refinement_window_fraction must be in (0, 1]");
  require(min_refinement_window_px >= 2,
          "min_refinement_window_px must be >= 2");
  require(max_refinement_window_px >= min_refinement_window_px,
          "max_refinement_window_px must be >= min_refinement_window_px");
  require(max_refinement_shift > 0 && max_refinement_shift < 0.5,
          "max_refinement_shift must be in (0, 0.5)");
  require(prediction_radius >= 1, "prediction_radius must be >= 1");
  require(min_prediction_support >= 4, "min_prediction_support must be >= 4");
  require(validation_radius > 0 && validation_radius < 0.25,
          "validation_radius must be in (0, 0.25) pitches");
  require(min_corner_contrast > 0 && min_corner_contrast < 1,
          "min_corner_contrast must be in (0, 1)");
  require(mask_margin_px >= 0, "mask_margin_px must be >= 0");
  require(max_neighbour_residual > 0 && max_neighbour_residual < 0.5,
          "max_neighbour_residual must be in (0, 0.5) pitches");
  require(refinement_smoothing_px >= 0, "refinement_smoothing_px must be >= 0");
}

std::string MarkerRejectionName(MarkerRejection reason) {
  switch (reason) {
    case MarkerRejection::kOutsideImage:
      return "outside the image or mask";
    case MarkerRejection::kLowContrast:
      return "low contrast";
    case MarkerRejection::kUnclearBits:
      return "unclear bits";
    case MarkerRejection::kNoValidCode:
      return "no valid code";
    case MarkerRejection::kSeveralOnBoard:
      return "several rotations on the board";
    case MarkerRejection::kNotOnBoard:
      return "code not on this board";
    case MarkerRejection::kWrongColour:
      return "wrong colour";
    case MarkerRejection::kDuplicate:
      return "duplicate";
    case MarkerRejection::kInconsistent:
      return "inconsistent position";
    case MarkerRejection::kTooFewMarkers:
      return "too few markers";
  }
  return "unknown";
}

int CaltagDetectionStats::MarkersRejected() const {
  int total = 0;
  for (int n : markers_rejected) total += n;
  return total;
}

CaltagDetection DetectCaltag(const cv::Mat& image, const Board& board,
                             const CaltagDetectorOptions& options,
                             const cv::Mat& mask) {
  options.Check();
  CaltagDetection detection;
  CaltagDetectionStats& stats = detection.stats;
  const WorkspaceGuard guard(image.total());
  Workspace& workspace = ThreadWorkspace();
  const PreparedImage prepared = PrepareImage(image, mask, options, &workspace);
  if (!prepared.has_contrast) return detection;
  const std::vector<Quad> quads = FindAllQuads(prepared, options, &workspace);
  stats.quad_candidates = static_cast<int>(quads.size());
  std::vector<CaltagMarker> decoded;
  for (const Quad& quad : quads) {
    const DecodeResult result = DecodeQuad(quad, prepared, board, options);
    if (result.rejection) {
      CountRejection(*result.rejection, 1, &stats);
    } else {
      decoded.push_back(result.marker);
    }
  }
  ConsistentMarkers consistent =
      KeepConsistentMarkers(std::move(decoded), board, options, &stats);
  if (consistent.markers.empty()) return detection;
  std::sort(consistent.markers.begin(), consistent.markers.end(),
            [&](const CaltagMarker& a, const CaltagMarker& b) {
              return board.MarkerIndex(a.row, a.col) <
                     board.MarkerIndex(b.row, b.col);
            });
  stats.markers_decoded = static_cast<int>(consistent.markers.size());
  CornerLocator locator(prepared, board, consistent.grid_to_image, options,
                        &stats);
  locator.AddMarkerCorners(consistent.markers);
  locator.AddPredictedCorners();
  locator.DropNeighbourOutliers();
  detection.corners = locator.Corners();
  detection.markers = std::move(consistent.markers);
  return detection;
}

}  // namespace omma
