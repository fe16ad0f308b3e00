// The libFuzzer entry point (built with -DOMMA_FUZZ=ON by clang, run by
// scripts/fuzz): the target is chosen by the environment variable
// OMMA_FUZZ_TARGET; OMMA_FUZZ_TARGET=list prints the targets.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tests/fuzz/fuzz_targets.h"

namespace {
const omma::fuzz::FuzzTarget* target = nullptr;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* name = std::getenv("OMMA_FUZZ_TARGET");
  if (name != nullptr && std::string(name) == "list") {
    for (const auto& t : omma::fuzz::FuzzTargets()) {
      std::printf("%s\n", t.name.c_str());
    }
    std::exit(0);
  }
  target = name ? omma::fuzz::FindFuzzTarget(name) : nullptr;
  if (target == nullptr) {
    std::fprintf(stderr,
                 "omma_fuzz: set OMMA_FUZZ_TARGET to a target "
                 "(OMMA_FUZZ_TARGET=list prints them)\n");
    std::exit(2);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string problem = omma::fuzz::RunFuzzTarget(
      *target, std::string(reinterpret_cast<const char*>(data), size));
  if (!problem.empty()) {
    std::fprintf(stderr, "omma_fuzz %s: %s\n", target->name.c_str(),
                 problem.c_str());
    std::abort();  // libFuzzer keeps the input as a crash
  }
  return 0;
}
