// The configuration of a synthetic camera unit and its calibration
// dataset: what varies between simulated units. Every realism knob has a
// documented default (docs/simulator.md); configs/paper-default.json
// spells them all out.
//
// File format "omma.synthetic_config", version 1. Every key listed below is
// required; a missing key, a wrong type or an out-of-range value is an
// error naming the file and the key.
#ifndef OMMA_DATASETS_SYNTHETIC_SYNTHETIC_CONFIG_H_
#define OMMA_DATASETS_SYNTHETIC_SYNTHETIC_CONFIG_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "datasets-synthetic/printed_sheet.h"
#include "datasets-synthetic/sensor_model.h"
#include "model/board.h"
#include "model/lens_models.h"
#include "model/shell_layout.h"

namespace omma {

// A Gaussian spread: value = mean + sigma * N(0, 1).
struct Spread {
  double mean = 0.0;
  double sigma = 0.0;
};

struct IntrinsicSpread {
  double focal_px = 1550.0;
  double focal_sigma_rel = 0.01;          // fx, fy relative, 1 sigma
  double aspect_sigma_rel = 0.001;        // fy / fx - 1, 1 sigma
  double principal_point_sigma_px = 3.0;  // about the sub-image centre
  Spread k1{-0.1, 0.03};
  Spread k2{0.3, 0.1};
  Spread p1{0.0, 1.5e-3};
  Spread p2{0.0, 1.5e-3};
  Spread k3{0.0, 0.0};
};

// Manufacturing spread of each eye's pose about its nominal shell pose.
struct ManufacturingSpread {
  double position_sigma_mm = 0.2;    // per axis
  double axis_tilt_sigma_deg = 0.3;  // per tilt axis
  double roll_sigma_deg = 0.5;
};

// One pose set of the paper's procedure: the board at this distance and
// tilt, swept over the field in several exposures.
struct PoseSet {
  double distance_mm = 2200.0;  // rig origin to the board centre
  double tilt_x_deg = 0.0;      // about the board's x axis
  double tilt_y_deg = 0.0;      // about the board's y axis
  double roll_deg = 0.0;        // about the board normal
};

struct ExposurePlanConfig {
  std::vector<PoseSet> pose_sets;
  int target_exposures = 200;
  int max_exposures = 240;
  int min_markers_per_view = 50;  // a qualifying view sees >= this many
                                  // whole markers
  int min_qualifying_per_eye = 15;
  // Candidate aims: a lattice of directions at pitch / aim_subdivision.
  int aim_subdivision = 3;
};

struct ObservationConfig {
  double noise_px = 0.25;           // per coordinate, 1 sigma
  double max_obliquity_deg = 75.0;  // view ray against the board normal
  double outlier_fraction = 0.0;    // gross outliers among the corners
  double outlier_min_px = 3.0;      // gross offset magnitude, uniform in
  double outlier_max_px = 20.0;     // [min, max], random direction
  double dropout_fraction = 0.0;    // corners missed by the detector
  // Corners given a wrong id, as real detectors do: a chosen corner
  // swaps its id with a grid neighbour's in the same view (both rows then
  // wrong), or takes the neighbour's id when that one is not seen. The key
  // "wrong_id_fraction" may be absent (0).
  double wrong_id_fraction = 0.0;
};

// Systematic effects: what limits real calibrations more than noise.
struct RealismConfig {
  BoardWarp board_warp{0.0, 0.0};  // printed board sag (mm)
  double thin_prism_sigma = 0.0;   // s1..s4 of every true eye, 1 sigma
  double rational_sigma = 0.0;     // k4..k6 of every true eye, 1 sigma
  // The mean of k4 (k5, k6 have mean 0): over a narrow field a rational
  // term matters only when k4 r^2 is a sizeable fraction of 1, which a
  // zero-mean spread cannot reach without folding some eyes. May be absent.
  double rational_k4_mean = 0.0;
  // When set, every true eye is the least-squares fit in this lens model
  // of the eye drawn above (model/lens_fit.h), so that a unit of any
  // registered model can be simulated.
  std::optional<LensModelId> true_lens_model;
  double detection_bias_sigma_px = 0.0;  // per-eye constant offset, 1 sigma
};

// The sensor chain of the raw images: the spot renderer's defaults, but
// 8 bits (a machine-vision capture; half the disk space of 16 bits).
inline SensorChainConfig RawImageSensorDefaults() {
  SensorChainConfig sensor;
  sensor.bit_depth = 8;
  return sensor;
}

// The raw-image renderer (omma simulate --render; raw_renderer.h). The
// JSON key "render" may be absent (these defaults); when present, every key
// is required.
struct RenderConfig {
  // Electrons of white paper at a sub-image centre, over the background
  // (2/3 of the full well: white reads 170 of 255 DN at the centre).
  double white_e = 20000.0;
  // Printed black and the room beyond the sheet, relative to white paper.
  double black_reflectance = 0.05;
  double surround_reflectance = 0.03;
  // White paper around the printed border (printed_sheet.h); the
  // orientation dot sits in it.
  double paper_margin_mm = PrintedSheet::kDefaultMarginMm;
  // Gaussian PSF of every eye, upright pixels, 1 sigma.
  double psf_sigma_px = 0.8;
  // Relative illumination at the sub-image disc's edge: a cos^4-like
  // falloff 1 / (1 + (rho / rho0)^2)^2 over the distance rho from the disc
  // centre, rho0 chosen to reach this value at the radius; 1 turns it off.
  double vignetting_edge = 0.6;
  // Samples per pixel side where an edge of the pattern crosses the pixel
  // (other pixels take one sample: they are one shade).
  int supersampling = 8;
  // A marker is decodable when its four corners lie this far inside the
  // disc (images/corners_decodable.csv): about a quarter of a marker, the
  // image a corner's saddle needs around it; nearer the field stop the
  // stop's edge would be in any refinement window.
  double decodable_margin_px = 8.0;
  SensorChainConfig sensor = RawImageSensorDefaults();

  // Throws std::invalid_argument naming the first bad field.
  void Check() const;
};

nlohmann::json RenderConfigToJson(const RenderConfig& config);

struct SyntheticConfig {
  std::string name;
  uint64_t seed = 1;
  ShellConfig shell;
  SensorConfig sensor;
  IntrinsicSpread intrinsics;
  ManufacturingSpread manufacturing;
  int board_rows = 15;
  int board_cols = 22;
  double board_pitch_mm = 50.8;
  ExposurePlanConfig exposures;
  ObservationConfig observations;
  RealismConfig realism;
  RenderConfig render;
  nlohmann::json source;  // the config as read, kept in the manifest

  Board MakeBoard() const {
    return Board(board_rows, board_cols, board_pitch_mm);
  }
};

SyntheticConfig SyntheticConfigFromJson(const nlohmann::json& json,
                                        const std::string& file);
SyntheticConfig ReadSyntheticConfig(const std::string& path);

// Independent random streams per purpose, so that e.g. changing the noise
// does not change the unit: seed_seq{seed, stream}.
enum class RandomStream : uint32_t {
  kUnit = 1,
  kObservations = 2,
  kSpots = 3,
  kRawImages = 4,
  kFlatField = 5,
  kWrongIds = 6,
  kScenes = 7,
};
uint64_t StreamSeed(uint64_t seed, RandomStream stream);

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_SYNTHETIC_CONFIG_H_
