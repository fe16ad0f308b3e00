// The zhang-pairs strategy (calib/zhang_pairs.h) in the registry.
#include <memory>

#include "calib/coverage.h"
#include "calib/strategy.h"
#include "calib/zhang_pairs.h"

namespace omma {
namespace {

using ZhangPairsStrategyOptions = TypedOptions<ZhangPairsOptions>;

LensModelId ZhangPairsLensModel(const ZhangPairsOptions& options) {
  return options.lens_model;
}

class ZhangPairsStrategy : public Strategy {
 public:
  std::string name() const override { return "zhang-pairs"; }
  std::string summary() const override {
    return "the paper's baseline: Zhang per eye, stereo per adjacent pair";
  }
  StrategyTraits traits() const override {
    return {false, false, kZhangPairsTriangulation};
  }
  std::unique_ptr<StrategyOptions> DefaultOptions(
      LensModelId lens_model) const override {
    ZhangPairsOptions options;
    options.lens_model = lens_model;
    return Wrap(options);
  }
  std::unique_ptr<StrategyOptions> OptionsFromJson(
      const JsonNode& node) const override {
    return Wrap(ZhangPairsOptionsFromJson(node));
  }
  CalibrationCoverage Coverage(const Dataset& dataset,
                               const StrategyOptions& options) const override {
    return ZhangPairsCoverage(dataset, OptionsOf<ZhangPairsOptions>(options));
  }
  Calibration Calibrate(const Dataset& dataset, const StrategyOptions& options,
                        const StrategyRun& run) const override {
    ZhangPairsOptions zhang = OptionsOf<ZhangPairsOptions>(options);
    zhang.threads = run.threads;
    return CalibrateZhangPairs(dataset, zhang, run.progress);
  }

 private:
  static std::unique_ptr<StrategyOptions> Wrap(
      const ZhangPairsOptions& options) {
    return std::make_unique<ZhangPairsStrategyOptions>(
        options, &ZhangPairsOptionsToJson, &ZhangPairsLensModel);
  }
};

}  // namespace

std::unique_ptr<Strategy> MakeZhangPairsStrategy() {
  return std::make_unique<ZhangPairsStrategy>();
}

}  // namespace omma
