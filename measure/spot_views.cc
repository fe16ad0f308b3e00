#include "measure/spot_views.h"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace omma {

const SubImageSpot* ReferenceSpot(const std::vector<SubImageSpot>& spots,
                                  const CameraUnit& unit) {
  const SubImageSpot* reference = nullptr;
  double nearest = 0.0;
  for (const SubImageSpot& s : spots) {
    if (s.status != SpotStatus::kFound) continue;
    const double d = (s.raw_px - unit.eye(s.eye).sub_image.centre_px).norm();
    if (reference == nullptr || d < nearest) {
      nearest = d;
      reference = &s;
    }
  }
  return reference;
}

std::vector<PointView> ViewsForMethod(const std::vector<SubImageSpot>& spots,
                                      const AddressedUnit& address,
                                      TriangulationMethod method,
                                      double sigma_override_px) {
  std::map<int, const SubImageSpot*> usable;
  for (const SubImageSpot& s : spots) {
    if (s.status == SpotStatus::kFound &&
        (s.eye == address.n2 || !s.at_disc_edge)) {
      usable[s.eye] = &s;
    }
  }
  if (!usable.count(address.n2)) {
    throw std::runtime_error("eye " + std::to_string(address.n2) +
                             ": no spot found in the reference eye");
  }
  const auto view = [&](int eye) {
    const SubImageSpot& s = *usable.at(eye);
    const double sigma = sigma_override_px > 0
                             ? sigma_override_px
                             : std::max(s.sigma_px.maxCoeff(), 1e-3);
    return PointView{eye, s.upright_px, sigma};
  };
  std::vector<PointView> views = {view(address.n2)};
  const std::vector<int> partners = method == TriangulationMethod::kBinocular
                                        ? std::vector<int>{address.n3}
                                        : address.Partners();
  for (int partner : partners) {
    if (usable.count(partner)) views.push_back(view(partner));
  }
  if (method == TriangulationMethod::kNView) {
    for (const auto& [eye, spot] : usable) {
      const bool listed =
          std::any_of(views.begin(), views.end(),
                      [eye = eye](const PointView& v) { return v.eye == eye; });
      if (!listed) views.push_back(view(eye));
    }
  }
  if (views.size() < 2) {
    throw std::runtime_error(address.Describe() +
                             ": the spot is found whole in no partner eye, "
                             "so there is nothing to triangulate with");
  }
  return views;
}

}  // namespace omma
