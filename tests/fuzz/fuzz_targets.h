// Fuzz targets: every loader of omma, and the CALTag detector, fed
// arbitrary bytes. A loader must answer bad input with a FormatError (one
// line naming the source and the key); the detector must return a result.
// Anything else (another exception, a crash, a hang, a sanitizer report)
// is a bug. The same targets run under libFuzzer (fuzz_main.cc,
// scripts/fuzz) and replay the checked-in corpus in the ordinary build
// (replay_main.cc, ctest fuzz.replay).
#ifndef OMMA_TESTS_FUZZ_FUZZ_TARGETS_H_
#define OMMA_TESTS_FUZZ_FUZZ_TARGETS_H_

#include <functional>
#include <string>
#include <vector>

namespace omma::fuzz {

struct FuzzTarget {
  std::string name;  // also the corpus folder: tests/fuzz/corpus/<name>/
  std::function<void(const std::string& bytes)> run;
};

// Every target, in a fixed order.
const std::vector<FuzzTarget>& FuzzTargets();
// Null when there is no target of that name.
const FuzzTarget* FindFuzzTarget(const std::string& name);

// Runs `target` on `bytes`: "" when the outcome is admissible (a result, or
// a FormatError of one line), else what went wrong.
std::string RunFuzzTarget(const FuzzTarget& target, const std::string& bytes);

}  // namespace omma::fuzz

#endif  // OMMA_TESTS_FUZZ_FUZZ_TARGETS_H_
