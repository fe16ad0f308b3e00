// The sensor chain shared by the synthetic renderers (laser spots, raw
// CALTag images): expected electrons per pixel -> noisy digital numbers.
//
// Per pixel, with expected electrons lambda = background_e + signal:
//   photo-electrons ~ Poisson(lambda), plus read noise N(0, read_noise_e^2);
//   the sum e is clipped to [0, full_well_e] (a full pixel reads full well
//   whatever the read noise), converted to linear DN d = e / gain, and
//   encoded as DN = round(M (d / M)^(1 / gamma)) with M = 2^bit_depth - 1
//   (gamma 1: DN = round(e / gain)), clipped to [0, M]. Background light
//   (stray light, dark paper) reaches every pixel, gaps between the
//   sub-image discs included, so every pixel is noisy.
//
// Speed: most pixels of a spot image receive the background only; they are
// drawn from the exact DN distribution of that chain, tabulated once
// (Walker's alias method: one 64-bit random number per pixel). Lit pixels
// draw their photons from Poisson(lambda) below 30 e- and from the Gaussian
// N(lambda, lambda) above (skewness 1/sqrt(lambda) < 0.18).
//
// Random numbers: the sensor is exposed in bands of 64 rows, band b from
// its own std::mt19937_64 seeded with seed_seq{stream seed, b} (lit
// pixels), whose first number seeds the band's SplitMix64 (background-only
// pixels, the cheap generator), so an image is the same for a seed whatever
// the number of threads.
#ifndef OMMA_DATASETS_SYNTHETIC_SENSOR_MODEL_H_
#define OMMA_DATASETS_SYNTHETIC_SENSOR_MODEL_H_

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "model/file_io.h"

namespace cv {
class Mat;
}

namespace omma {

struct SensorChainConfig {
  // Electrons every pixel receives besides its signal (stray light, dark
  // paper, dark current).
  double background_e = 40.0;
  // Read noise, electrons, 1 sigma.
  double read_noise_e = 5.0;
  // Full-well capacity, electrons: every pixel is clipped to it.
  double full_well_e = 30000.0;
  // Conversion gain, electrons per linear DN; 0 picks full_well_e /
  // (2^bit_depth - 1), so the full well reads the largest DN.
  double gain_e_per_dn = 0.0;
  // 16 (CV_16UC1) or 8 (CV_8UC1).
  int bit_depth = 16;
  // False draws no photon noise (read noise still applies; set
  // read_noise_e = 0 as well for a noise-free image, rounded to DN only).
  bool photon_noise = true;
  // Encoding gamma (1: linear, a raw sensor).
  double gamma = 1.0;

  // The gain in use: gain_e_per_dn, or the default above when it is 0.
  double EffectiveGain() const;
  int MaxDn() const { return (1 << bit_depth) - 1; }
  // CV_16UC1 or CV_8UC1.
  int ImageType() const;
  // Throws std::invalid_argument "<context>: <field>: expected ..." for the
  // first bad field.
  void Check(const std::string& context) const;
};

// The chain's keys, added to `object` (the effective gain written out);
// read back from the same object. Every key is required but "gamma"
// (files written before it existed read as gamma 1).
void AddSensorChainJson(const SensorChainConfig& config,
                        nlohmann::json* object);
SensorChainConfig SensorChainFromJson(const JsonNode& node);

// Electrons -> DN as above, without noise.
double ElectronsToDn(double electrons, const SensorChainConfig& config);

// Marks a pixel that receives the background only (no signal).
constexpr double kNoSignal = -1.0;

// Fills signal[0 .. width) for raw row `row`: the expected electrons above
// the background of every lit pixel (>= 0), kNoSignal elsewhere. The
// buffer arrives filled with kNoSignal. Called from several threads at
// once, each row exactly once.
using RowSignal = std::function<void(int row, double* signal)>;

// Exposes a width x height sensor: the chain above applied to the signal
// of every row, random numbers from `stream_seed`. Returns a CV_16UC1 or
// CV_8UC1 image (config.ImageType()). Throws std::invalid_argument for a
// bad config.
cv::Mat ExposeSensor(int width, int height, const SensorChainConfig& config,
                     uint64_t stream_seed, const RowSignal& signal);

}  // namespace omma

#endif  // OMMA_DATASETS_SYNTHETIC_SENSOR_MODEL_H_
