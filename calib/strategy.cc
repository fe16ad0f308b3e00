#include "calib/strategy.h"

#include <mutex>
#include <stdexcept>

#include "calib/record_json.h"

namespace omma {

// The built-in strategies, one line each (calib/<name>_strategy.cc).
std::unique_ptr<Strategy> MakeGlobalStrategy();
std::unique_ptr<Strategy> MakeZhangPairsStrategy();

namespace {

struct Registry {
  std::mutex mutex;
  std::vector<std::unique_ptr<Strategy>> strategies;
};

// A new built-in strategy is one line here.
std::vector<std::unique_ptr<Strategy>> BuiltInStrategies() {
  std::vector<std::unique_ptr<Strategy>> strategies;
  strategies.push_back(MakeGlobalStrategy());
  strategies.push_back(MakeZhangPairsStrategy());
  return strategies;
}

Registry& TheRegistry() {
  static Registry* registry = [] {
    auto* r = new Registry;
    r->strategies = BuiltInStrategies();
    return r;
  }();
  return *registry;
}

}  // namespace

std::vector<const Strategy*> Strategies() {
  Registry& registry = TheRegistry();
  std::lock_guard<std::mutex> lock(registry.mutex);
  std::vector<const Strategy*> out;
  for (const std::unique_ptr<Strategy>& s : registry.strategies) {
    out.push_back(s.get());
  }
  return out;
}

std::string StrategyNames() {
  std::string names;
  for (const Strategy* s : Strategies()) {
    names += (names.empty() ? "" : ", ") + s->name();
  }
  return names;
}

const Strategy& FindStrategy(const std::string& name) {
  for (const Strategy* s : Strategies()) {
    if (s->name() == name) return *s;
  }
  throw std::invalid_argument("expected one of " + StrategyNames() +
                              ", got \"" + OneLine(name) + "\"");
}

void RegisterStrategy(std::unique_ptr<Strategy> strategy) {
  for (const Strategy* s : Strategies()) {
    if (s->name() == strategy->name()) {
      throw std::invalid_argument("a strategy called \"" + strategy->name() +
                                  "\" is registered already");
    }
  }
  Registry& registry = TheRegistry();
  std::lock_guard<std::mutex> lock(registry.mutex);
  registry.strategies.push_back(std::move(strategy));
}

const Strategy& RecordedStrategy(const Calibration& calibration) {
  try {
    return FindStrategy(calibration.record.strategy);
  } catch (const std::invalid_argument& e) {
    const std::string file = calibration.record.source.empty()
                                 ? "(calibration)"
                                 : calibration.record.source;
    throw FormatError(file + ": solver.strategy: " + e.what());
  }
}

std::unique_ptr<StrategyOptions> RecordedOptions(
    const Calibration& calibration) {
  const Strategy& strategy = RecordedStrategy(calibration);
  return strategy.OptionsFromJson(
      RecordOptionsNode(calibration, strategy.name()));
}

}  // namespace omma
