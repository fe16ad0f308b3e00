#include "datasets-synthetic/synthetic_config.h"

#include <random>
#include <stdexcept>
#include <string>

#include "model/camera_unit.h"
#include "model/file_io.h"
#include "model/unit_design.h"

namespace omma {
namespace {

Spread SpreadFromJson(const JsonNode& node) {
  return {node.Number("mean"), node.NumberAtLeast("sigma", 0.0)};
}

IntrinsicSpread IntrinsicSpreadFromJson(const JsonNode& node) {
  IntrinsicSpread s;
  // The design the simulator writes holds it (UnitDesign's range).
  s.focal_px =
      node.NumberIn("focal_px", kMinNominalFocalPx, kMaxNominalFocalPx);
  s.focal_sigma_rel = node.NumberIn("focal_sigma_rel", 0.0, 0.5);
  s.aspect_sigma_rel = node.NumberIn("aspect_sigma_rel", 0.0, 0.5);
  s.principal_point_sigma_px =
      node.NumberAtLeast("principal_point_sigma_px", 0.0);
  s.k1 = SpreadFromJson(node["k1"]);
  s.k2 = SpreadFromJson(node["k2"]);
  s.p1 = SpreadFromJson(node["p1"]);
  s.p2 = SpreadFromJson(node["p2"]);
  s.k3 = SpreadFromJson(node["k3"]);
  return s;
}

ManufacturingSpread ManufacturingFromJson(const JsonNode& node) {
  ManufacturingSpread m;
  m.position_sigma_mm = node.NumberAtLeast("position_sigma_mm", 0.0);
  m.axis_tilt_sigma_deg = node.NumberIn("axis_tilt_sigma_deg", 0.0, 10.0);
  m.roll_sigma_deg = node.NumberIn("roll_sigma_deg", 0.0, 30.0);
  return m;
}

ExposurePlanConfig ExposurePlanFromJson(const JsonNode& node) {
  ExposurePlanConfig e;
  const JsonNode sets = node["pose_sets"];
  if (sets.Size() == 0) sets.Fail("expected at least one pose set");
  for (size_t i = 0; i < sets.Size(); ++i) {
    const JsonNode s = sets[i];
    PoseSet set;
    set.distance_mm = s.NumberAbove("distance_mm", 0.0);
    set.tilt_x_deg = s.NumberIn("tilt_x_deg", -80.0, 80.0);
    set.tilt_y_deg = s.NumberIn("tilt_y_deg", -80.0, 80.0);
    set.roll_deg = s.NumberIn("roll_deg", -180.0, 180.0);
    e.pose_sets.push_back(set);
  }
  e.target_exposures = node.IntAtLeast("target_exposures", 1);
  e.max_exposures = node.IntAtLeast("max_exposures", e.target_exposures);
  e.min_markers_per_view = node.IntAtLeast("min_markers_per_view", 1);
  e.min_qualifying_per_eye = node.IntAtLeast("min_qualifying_per_eye", 1);
  e.aim_subdivision = node.IntIn("aim_subdivision", 1, 10);
  return e;
}

// Pixel errors a simulated corner may carry. Larger ones are no corner
// detector's: they would put corners far outside their sub-image, where
// every later command rightly refuses them (docs/simulator.md).
constexpr double kMaxCornerNoisePx = 10.0;
constexpr double kMaxOutlierPx = 100.0;

ObservationConfig ObservationsFromJson(const JsonNode& node) {
  ObservationConfig o;
  o.noise_px = node.NumberIn("noise_px", 0.0, kMaxCornerNoisePx);
  o.max_obliquity_deg = node.NumberIn("max_obliquity_deg", 1.0, 89.0);
  o.outlier_fraction = node.NumberIn("outlier_fraction", 0.0, 0.5);
  o.outlier_min_px = node.NumberIn("outlier_min_px", 0.0, kMaxOutlierPx);
  o.outlier_max_px =
      node.NumberIn("outlier_max_px", o.outlier_min_px, kMaxOutlierPx);
  o.dropout_fraction = node.NumberIn("dropout_fraction", 0.0, 0.9);
  if (node.Has("wrong_id_fraction")) {
    o.wrong_id_fraction = node.NumberIn("wrong_id_fraction", 0.0, 0.5);
  }
  return o;
}

RealismConfig RealismFromJson(const JsonNode& node) {
  RealismConfig r;
  r.board_warp = BoardWarpFromJson(node["board_warp"]);
  r.thin_prism_sigma = node.NumberAtLeast("thin_prism_sigma", 0.0);
  r.rational_sigma = node.NumberAtLeast("rational_sigma", 0.0);
  if (node.Has("rational_k4_mean")) {
    // A pincushion k4 < 0 narrows the field the disc sees; a barrel
    // k4 > 0 folds the image back inside the disc from about 16.6 on the
    // paper's eyes (docs/calibration.md, "Rational terms").
    r.rational_k4_mean = node.NumberIn("rational_k4_mean", -1e3, 1e3);
  }
  if (node.Has("true_lens_model")) {
    const std::string name = node.String("true_lens_model");
    r.true_lens_model = LensModelId::FromName(name);
    if (!r.true_lens_model) {
      node["true_lens_model"].Fail("expected one of " +
                                   LensModelId::NameList() + ", got \"" + name +
                                   "\"");
    }
  }
  r.detection_bias_sigma_px =
      node.NumberIn("detection_bias_sigma_px", 0.0, kMaxCornerNoisePx);
  return r;
}

RenderConfig RenderFromJson(const JsonNode& node) {
  RenderConfig r;
  r.white_e = node.NumberAbove("white_e", 0.0);
  r.black_reflectance = node.NumberIn("black_reflectance", 0.0, 1.0);
  r.surround_reflectance = node.NumberIn("surround_reflectance", 0.0, 1.0);
  r.paper_margin_mm = node.NumberAtLeast("paper_margin_mm", 0.0);
  r.psf_sigma_px = node.NumberIn("psf_sigma_px", 0.0, 10.0);
  r.vignetting_edge = node.NumberIn("vignetting_edge", 0.01, 1.0);
  r.supersampling = node.IntIn("supersampling", 1, 16);
  r.decodable_margin_px = node.NumberAtLeast("decodable_margin_px", 0.0);
  r.sensor = SensorChainFromJson(node);
  return r;
}

void CheckIn(const char* name, double value, double min, double max) {
  if (!(value >= min && value <= max)) {
    throw std::invalid_argument(
        "render config: " + std::string(name) + ": expected a number in [" +
        std::to_string(min) + ", " + std::to_string(max) + "], got " +
        std::to_string(value));
  }
}

}  // namespace

void RenderConfig::Check() const {
  CheckIn("white_e", white_e, 1e-9, 1e12);
  CheckIn("black_reflectance", black_reflectance, 0.0, 1.0);
  CheckIn("surround_reflectance", surround_reflectance, 0.0, 1.0);
  CheckIn("paper_margin_mm", paper_margin_mm, 0.0, 1e6);
  CheckIn("psf_sigma_px", psf_sigma_px, 0.0, 10.0);
  CheckIn("vignetting_edge", vignetting_edge, 0.01, 1.0);
  CheckIn("supersampling", supersampling, 1, 16);
  CheckIn("decodable_margin_px", decodable_margin_px, 0.0, 1e6);
  sensor.Check("render config");
}

nlohmann::json RenderConfigToJson(const RenderConfig& config) {
  nlohmann::json json = {{"white_e", config.white_e},
                         {"black_reflectance", config.black_reflectance},
                         {"surround_reflectance", config.surround_reflectance},
                         {"paper_margin_mm", config.paper_margin_mm},
                         {"psf_sigma_px", config.psf_sigma_px},
                         {"vignetting_edge", config.vignetting_edge},
                         {"supersampling", config.supersampling},
                         {"decodable_margin_px", config.decodable_margin_px}};
  AddSensorChainJson(config.sensor, &json);
  return json;
}

SyntheticConfig SyntheticConfigFromJson(const nlohmann::json& json,
                                        const std::string& file) {
  const JsonNode root = JsonNode::Root(json, file);
  root.CheckFormat("omma.synthetic_config", 1);
  SyntheticConfig c;
  c.name = root.String("name");
  const JsonNode seed = root["seed"];
  if (!seed.Raw().is_number_unsigned()) {
    seed.Fail("expected a non-negative integer");
  }
  c.seed = seed.Raw().get<uint64_t>();
  c.shell = ShellConfigFromJson(root["shell"]);
  c.sensor = SensorConfigFromJson(root["sensor"]);
  try {
    ShellLayout layout(c.shell, c.sensor);
  } catch (const std::invalid_argument& e) {
    root.FailBelow(e.what());
  }
  c.intrinsics = IntrinsicSpreadFromJson(root["intrinsics"]);
  c.manufacturing = ManufacturingFromJson(root["manufacturing"]);
  const JsonNode board = root["board"];
  c.board_rows = board.IntAtLeast("rows", 1);
  c.board_cols = board.IntAtLeast("cols", 1);
  c.board_pitch_mm = board.NumberAbove("pitch_mm", 0.0);
  try {
    c.MakeBoard();
  } catch (const std::invalid_argument& e) {
    board.Fail(e.what());
  }
  c.exposures = ExposurePlanFromJson(root["exposures"]);
  c.observations = ObservationsFromJson(root["observations"]);
  c.realism = RealismFromJson(root["realism"]);
  if (root.Has("render")) c.render = RenderFromJson(root["render"]);
  root.CheckNoUnknownKeys();
  c.source = json;
  return c;
}

SyntheticConfig ReadSyntheticConfig(const std::string& path) {
  return SyntheticConfigFromJson(ReadJsonFile(path), path);
}

uint64_t StreamSeed(uint64_t seed, RandomStream stream) {
  std::seed_seq sequence{static_cast<uint32_t>(seed),
                         static_cast<uint32_t>(seed >> 32),
                         static_cast<uint32_t>(stream)};
  uint32_t words[2];
  sequence.generate(words, words + 2);
  return (static_cast<uint64_t>(words[0]) << 32) | words[1];
}

}  // namespace omma
