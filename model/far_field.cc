#include "model/far_field.h"

#include <stdexcept>

namespace omma {

void FarFieldOptions::Check() const {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("far-field options: " + what);
  };
  if (!(grid_step_px >= 1.0)) fail("grid_step_px: expected >= 1");
  if (window_half < 2 || window_half > 20) fail("window_half: expected 2..20");
  if (search_px < 1 || search_px > 20) fail("search_px: expected 1..20");
  if (!(min_zncc > 0.0 && min_zncc < 1.0)) fail("min_zncc: expected (0, 1)");
  if (!(min_texture_dn >= 0.0)) fail("min_texture_dn: expected >= 0");
  if (max_iterations < 1) fail("max_iterations: expected >= 1");
}

nlohmann::json FarFieldSourceToJson(const FarFieldSource& s) {
  const FarFieldOptions& m = s.matching;
  const FarFieldStats& t = s.stats;
  return {{"image", s.image},
          {"flat", s.flat},
          {"start", s.start},
          {"matching",
           {{"grid_step_px", m.grid_step_px},
            {"window_half", m.window_half},
            {"search_px", m.search_px},
            {"min_zncc", m.min_zncc},
            {"min_texture_dn", m.min_texture_dn},
            {"max_iterations", m.max_iterations}}},
          {"found",
           {{"grid_points", t.grid_points},
            {"candidates", t.candidates},
            {"views_matched", t.matched},
            {"rejected_border", t.rejected_border},
            {"rejected_zncc", t.rejected_zncc},
            {"tracks", t.tracks},
            {"median_sigma_px", t.median_sigma_px},
            {"seconds", t.seconds}}}};
}

FarFieldSource FarFieldSourceFromJson(const JsonNode& node) {
  FarFieldSource s;
  s.image = node.String("image");
  s.flat = node.String("flat");
  s.start = node.String("start");
  const JsonNode m = node["matching"];
  s.matching.grid_step_px = m.NumberAtLeast("grid_step_px", 1.0);
  s.matching.window_half = m.IntIn("window_half", 2, 20);
  s.matching.search_px = m.IntIn("search_px", 1, 20);
  s.matching.min_zncc = m.NumberIn("min_zncc", 0.0, 1.0);
  s.matching.min_texture_dn = m.NumberAtLeast("min_texture_dn", 0.0);
  s.matching.max_iterations = m.IntAtLeast("max_iterations", 1);
  const JsonNode f = node["found"];
  FarFieldStats& t = s.stats;
  t.grid_points = f.IntAtLeast("grid_points", 0);
  t.candidates = f.IntAtLeast("candidates", 0);
  t.matched = f.IntAtLeast("views_matched", 0);
  t.rejected_border = f.IntAtLeast("rejected_border", 0);
  t.rejected_zncc = f.IntAtLeast("rejected_zncc", 0);
  t.tracks = f.IntAtLeast("tracks", 0);
  t.median_sigma_px = f.NumberAtLeast("median_sigma_px", 0.0);
  t.seconds = f.NumberAtLeast("seconds", 0.0);
  node.CheckNoUnknownKeys();
  return s;
}

}  // namespace omma
