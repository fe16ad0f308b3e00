#include "calib/views.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "model/file_io.h"

namespace omma {

int View::Find(int corner_id) const {
  const auto it =
      std::lower_bound(corner_ids.begin(), corner_ids.end(), corner_id);
  return it != corner_ids.end() && *it == corner_id
             ? static_cast<int>(it - corner_ids.begin())
             : -1;
}

namespace {

// Distinct board corners never image within half a pixel of each other
// (adjacent corners are a pitch apart, tens of pixels): a view whose
// corners all lie that close to their mean is a broken detection, and no
// camera fits it.
constexpr double kMinViewSpreadPx = 0.5;

bool Degenerate(const View& view) {
  if (view.pixels.size() < 2) return false;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : view.pixels) mean += p;
  mean /= static_cast<double>(view.pixels.size());
  for (const Eigen::Vector2d& p : view.pixels) {
    if ((p - mean).norm() >= kMinViewSpreadPx) return false;
  }
  return true;
}

}  // namespace

ViewIndex::ViewIndex(const Board& board,
                     const std::vector<Observation>& observations,
                     int eye_count)
    : board_(board), by_eye_(eye_count) {
  std::map<std::pair<int, int>, View> views;  // (eye, exposure)
  for (const Observation& o : observations) {
    View& view = views[{o.eye, o.exposure}];
    view.eye = o.eye;
    view.exposure = o.exposure;
    view.corner_ids.push_back(board.CornerId(o.grid_row, o.grid_col));
    view.pixels.push_back(o.pixel);
  }
  for (auto& [key, view] : views) {
    // Sort corners (observations are usually sorted already).
    std::vector<size_t> order(view.corner_ids.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    // (A named reference: C++17 lambdas cannot capture structured bindings,
    // which clang enforces.)
    const std::vector<int>& ids = view.corner_ids;
    std::sort(order.begin(), order.end(),
              [&ids](size_t a, size_t b) { return ids[a] < ids[b]; });
    View sorted;
    sorted.eye = view.eye;
    sorted.exposure = view.exposure;
    for (size_t i : order) {
      if (!sorted.corner_ids.empty() &&
          sorted.corner_ids.back() == view.corner_ids[i]) {
        continue;  // a duplicate corner keeps its first observation
      }
      sorted.corner_ids.push_back(view.corner_ids[i]);
      sorted.pixels.push_back(view.pixels[i]);
    }
    if (Degenerate(sorted)) {
      ++degenerate_views_;
      continue;
    }
    for (int r = 0; r < board.rows(); ++r) {
      for (int c = 0; c < board.cols(); ++c) {
        bool whole = true;
        for (int corner : board.MarkerCorners(r, c)) {
          whole &= sorted.Find(corner) >= 0;
        }
        sorted.whole_markers += whole;
      }
    }
    by_eye_[key.first - 1].push_back(std::move(sorted));
  }
}

const View* ViewIndex::Find(int eye, int exposure) const {
  const std::vector<View>& views = ViewsOfEye(eye);
  const auto it =
      std::lower_bound(views.begin(), views.end(), exposure,
                       [](const View& v, int e) { return v.exposure < e; });
  return it != views.end() && it->exposure == exposure ? &*it : nullptr;
}

double ReprojectionSum::Rms() const {
  return corners > 0 ? std::sqrt(sum_squared / (2.0 * corners)) : 0.0;
}

ReprojectionSum ReprojectView(const EyeIntrinsics& intrinsics,
                              const Pose& eye_from_board, const View& view,
                              const Board& board) {
  ReprojectionSum sum;
  for (size_t i = 0; i < view.corner_ids.size(); ++i) {
    const std::optional<Eigen::Vector2d> pixel = intrinsics.Project(
        eye_from_board * board.CornerPoint(view.corner_ids[i]));
    if (!pixel) continue;
    sum.sum_squared += (*pixel - view.pixels[i]).squaredNorm();
    ++sum.corners;
  }
  return sum;
}

EyeSupport SupportOfEye(const ViewIndex& index, int eye,
                        const std::vector<char>& posed, int min_view_corners) {
  EyeSupport support;
  for (const View& view : index.ViewsOfEye(eye)) {
    if (view.exposure < 0 || view.exposure >= static_cast<int>(posed.size()) ||
        !posed[view.exposure]) {
      continue;
    }
    const int corners = static_cast<int>(view.corner_ids.size());
    support.corners += corners;
    support.views += corners >= min_view_corners;
  }
  return support;
}

std::vector<int> CommonCorners(const View& a, const View& b) {
  std::vector<int> common;
  std::set_intersection(a.corner_ids.begin(), a.corner_ids.end(),
                        b.corner_ids.begin(), b.corner_ids.end(),
                        std::back_inserter(common));
  return common;
}

std::vector<std::vector<int>> ConnectedEyeGroups(const ViewIndex& index,
                                                 const std::vector<int>& eyes,
                                                 int min_view_corners) {
  // Union-find over the eyes (by position in `eyes`); each exposure links
  // its eyes to the first that saw it.
  std::vector<size_t> parent(eyes.size());
  std::iota(parent.begin(), parent.end(), size_t{0});
  const auto root = [&](size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::map<int, size_t> first_eye_of_exposure;
  for (size_t i = 0; i < eyes.size(); ++i) {
    for (const View& view : index.ViewsOfEye(eyes[i])) {
      if (static_cast<int>(view.corner_ids.size()) < min_view_corners) continue;
      const auto [at, inserted] =
          first_eye_of_exposure.emplace(view.exposure, i);
      if (!inserted) parent[root(i)] = root(at->second);
    }
  }
  std::map<size_t, std::vector<int>> by_root;
  for (size_t i = 0; i < eyes.size(); ++i) by_root[root(i)].push_back(eyes[i]);
  std::vector<std::vector<int>> groups;
  for (auto& [r, group] : by_root) {
    std::sort(group.begin(), group.end());
    groups.push_back(std::move(group));
  }
  std::sort(groups.begin(), groups.end());
  return groups;
}

std::string SeparateGroupsProblem(const ViewIndex& index,
                                  const std::vector<int>& eyes, int gauge_eye,
                                  int min_view_corners) {
  const std::vector<std::vector<int>> groups =
      ConnectedEyeGroups(index, eyes, min_view_corners);
  if (groups.size() <= 1) return "";
  std::string list;
  for (size_t k = 0; k < groups.size(); ++k) {
    const bool gauge =
        std::binary_search(groups[k].begin(), groups[k].end(), gauge_eye);
    list += (k > 0 ? "; " : "") + std::string("eyes ") + IdRanges(groups[k]) +
            (gauge ? " (with the gauge's eye " + std::to_string(gauge_eye) + ")"
                   : "");
  }
  return "the eyes do not connect through shared board views (two eyes "
         "connect when both see >= " +
         std::to_string(min_view_corners) +
         " corners in one exposure), and without the shell prior nothing "
         "places one group against another: " +
         std::to_string(groups.size()) + " groups: " + list;
}

}  // namespace omma
