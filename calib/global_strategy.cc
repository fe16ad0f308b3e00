// The global strategy (calib/global_ba.h) in the registry.
#include <memory>

#include "calib/coverage.h"
#include "calib/global_ba.h"
#include "calib/strategy.h"

namespace omma {
namespace {

using GlobalStrategyOptions = TypedOptions<GlobalOptions>;

LensModelId GlobalLensModel(const GlobalOptions& options) {
  return options.problem.lens_model;
}

class GlobalStrategy : public Strategy {
 public:
  std::string name() const override { return "global"; }
  std::string summary() const override {
    return "one bundle adjustment over all eyes, anchored on the shell";
  }
  StrategyTraits traits() const override {
    return {true, true, kGlobalTriangulation};
  }
  bool CanUseFarField() const override { return true; }
  std::unique_ptr<StrategyOptions> DefaultOptions(
      LensModelId lens_model) const override {
    GlobalOptions options;
    options.problem.lens_model = lens_model;
    return Wrap(options);
  }
  std::unique_ptr<StrategyOptions> OptionsFromJson(
      const JsonNode& node) const override {
    return Wrap(GlobalOptionsFromJson(node));
  }
  CalibrationCoverage Coverage(const Dataset& dataset,
                               const StrategyOptions& options) const override {
    return GlobalCoverage(dataset, OptionsOf<GlobalOptions>(options).problem);
  }
  Calibration Calibrate(const Dataset& dataset, const StrategyOptions& options,
                        const StrategyRun& run) const override {
    GlobalOptions global = OptionsOf<GlobalOptions>(options);
    global.solve.threads = run.threads;
    global.solve.verbose = run.verbose;
    return CalibrateGlobal(dataset, global.problem, global.solve, run.progress,
                           run.far_field, run.far_field_source);
  }

 private:
  static std::unique_ptr<StrategyOptions> Wrap(const GlobalOptions& options) {
    return std::make_unique<GlobalStrategyOptions>(
        options, &GlobalOptionsToJson, &GlobalLensModel);
  }
};

}  // namespace

std::unique_ptr<Strategy> MakeGlobalStrategy() {
  return std::make_unique<GlobalStrategy>();
}

}  // namespace omma
