// Replays the checked-in corpus (tests/fuzz/corpus/<target>/*) through
// every fuzz target in the ordinary build (ctest fuzz.replay): each input
// must give a result or one FormatError line. Every target needs a corpus
// folder and every folder a target. Argument: the corpus folder.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/fuzz/fuzz_targets.h"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc != 2) {
    std::fprintf(stderr, "usage: omma_fuzz_replay CORPUS_DIR\n");
    return 2;
  }
  const fs::path corpus = argv[1];
  int failures = 0;
  int inputs = 0;
  for (const fs::directory_entry& folder : fs::directory_iterator(corpus)) {
    const std::string name = folder.path().filename().string();
    if (omma::fuzz::FindFuzzTarget(name) == nullptr) {
      std::fprintf(stderr, "FAIL: corpus folder %s names no target\n",
                   name.c_str());
      ++failures;
    }
  }
  for (const omma::fuzz::FuzzTarget& target : omma::fuzz::FuzzTargets()) {
    const fs::path folder = corpus / target.name;
    std::vector<fs::path> files;
    if (fs::is_directory(folder)) {
      for (const fs::directory_entry& e : fs::directory_iterator(folder)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) {
      std::fprintf(stderr, "FAIL: target %s has no corpus in %s\n",
                   target.name.c_str(), folder.c_str());
      ++failures;
    }
    for (const fs::path& file : files) {
      std::ifstream in(file, std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
      const std::string problem = omma::fuzz::RunFuzzTarget(target, bytes);
      ++inputs;
      if (!problem.empty()) {
        std::fprintf(stderr, "FAIL: %s on %s: %s\n", target.name.c_str(),
                     file.c_str(), problem.c_str());
        ++failures;
      }
    }
  }
  std::printf("fuzz replay: %d inputs through %zu targets, %d failures\n",
              inputs, omma::fuzz::FuzzTargets().size(), failures);
  return failures == 0 ? 0 : 1;
}
