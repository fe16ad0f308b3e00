// Calibration strategies as data: a registry of {name, what it can
// calibrate, its options record, calibrate}. Every command that
// calibrates or re-solves (omma calibrate, inspect's cross-validation)
// finds the strategy here by name, and a calibration's solve record
// (model/calibration.h SolveRecord) names the strategy and holds its
// options, so that a re-solve uses exactly the options that made it.
//
// Adding a strategy is one file (a Strategy subclass and its options
// record, as calib/global_strategy.cc) and one line (BuiltInStrategies()
// in calib/strategy.cc); a program or a test can also add one at run time
// with RegisterStrategy().
#ifndef OMMA_CALIB_STRATEGY_H_
#define OMMA_CALIB_STRATEGY_H_

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "calib/coverage.h"
#include "model/calibration.h"
#include "model/dataset.h"
#include "model/far_field.h"
#include "model/file_io.h"
#include "model/lens_models.h"

namespace omma {

// A strategy's options record, type-erased: the strategy's own typed
// struct behind it (TypedOptions below).
class StrategyOptions {
 public:
  virtual ~StrategyOptions() = default;
  // The record, every field (what the calibration file holds).
  virtual nlohmann::json ToJson() const = 0;
  // The lens model every eye is calibrated in.
  virtual LensModelId lens_model() const = 0;
  virtual std::unique_ptr<StrategyOptions> Clone() const = 0;
};

// What a strategy gives and needs.
struct StrategyTraits {
  // Every eye's eye_from_rig in one rig frame (kRig), or pair extrinsics.
  bool rig = true;
  // Parameter covariances (the predicted errors and the cross-validation's
  // prediction need them).
  bool covariance = true;
  // The triangulation its calibrations are measured with by default
  // (measure/triangulation.h's names): the one the strategy was made for,
  // written into each calibration's record (SolveRecord::triangulation).
  std::string triangulation = "nview";
};

// How a run goes, beside the options: nothing here changes the optimum.
struct StrategyRun {
  int threads = 1;
  std::function<void(const std::string&)> progress;
  bool verbose = false;  // the solver's own per-iteration log, on stdout
  // Far-field tracks to solve beside the corners, and where they came
  // from; only strategies whose CanUseFarField() is true take them.
  std::vector<FarFieldTrack> far_field;
  std::optional<FarFieldSource> far_field_source;
};

class Strategy {
 public:
  virtual ~Strategy() = default;
  virtual std::string name() const = 0;     // "global", "zhang-pairs"
  virtual std::string summary() const = 0;  // one line for --help
  virtual StrategyTraits traits() const = 0;
  virtual bool CanUseFarField() const { return false; }
  // The options record with every default, for `lens_model`.
  virtual std::unique_ptr<StrategyOptions> DefaultOptions(
      LensModelId lens_model) const = 0;
  // The record read back whole: every key required, none unknown
  // (FormatError naming the file and key).
  virtual std::unique_ptr<StrategyOptions> OptionsFromJson(
      const JsonNode& node) const = 0;
  // What the dataset cannot determine, before any solve
  // (calib/coverage.h). Throws std::invalid_argument for bad options.
  virtual CalibrationCoverage Coverage(
      const Dataset& dataset, const StrategyOptions& options) const = 0;
  // The calibration, its record filled (strategy, options, summary).
  virtual Calibration Calibrate(const Dataset& dataset,
                                const StrategyOptions& options,
                                const StrategyRun& run) const = 0;
};

// The registered strategies: the built-in ones, then those registered at
// run time, in that order.
std::vector<const Strategy*> Strategies();
// "global, zhang-pairs" for messages and --help.
std::string StrategyNames();
// The strategy called `name`; std::invalid_argument listing the names.
const Strategy& FindStrategy(const std::string& name);
// Adds a strategy (its name must be new).
void RegisterStrategy(std::unique_ptr<Strategy> strategy);

// The options of the calibration's record, read back whole by the
// strategy that made it. Throws FormatError naming the calibration's file
// when there is no record (a file before records) or its options do not
// read.
std::unique_ptr<StrategyOptions> RecordedOptions(
    const Calibration& calibration);
// The strategy of the calibration's record.
const Strategy& RecordedStrategy(const Calibration& calibration);

// A strategy's typed options struct as StrategyOptions, with the
// functions that write its record and tell its lens model.
template <typename Options>
class TypedOptions : public StrategyOptions {
 public:
  using ToJsonFunction = nlohmann::json (*)(const Options&);
  using LensModelFunction = LensModelId (*)(const Options&);
  TypedOptions(Options options, ToJsonFunction to_json,
               LensModelFunction lens_model)
      : options(std::move(options)),
        to_json_(to_json),
        lens_model_(lens_model) {}
  nlohmann::json ToJson() const override { return to_json_(options); }
  LensModelId lens_model() const override { return lens_model_(options); }
  std::unique_ptr<StrategyOptions> Clone() const override {
    return std::make_unique<TypedOptions>(*this);
  }

  Options options;

 private:
  ToJsonFunction to_json_;
  LensModelFunction lens_model_;
};

// The typed struct behind `options`; std::invalid_argument when the
// options are another strategy's.
template <typename Options>
const Options& OptionsOf(const StrategyOptions& options) {
  const auto* typed = dynamic_cast<const TypedOptions<Options>*>(&options);
  if (typed == nullptr) {
    throw std::invalid_argument("options of another strategy");
  }
  return typed->options;
}

}  // namespace omma

#endif  // OMMA_CALIB_STRATEGY_H_
