// A fresh folder for one test's files, under ::testing::TempDir().
#ifndef OMMA_TESTS_MODEL_TEST_DIR_H_
#define OMMA_TESTS_MODEL_TEST_DIR_H_

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace omma {

// Named after the running test and the process id, so that tests run in
// parallel (ctest -j, or two build folders at once) never share a folder.
// Created empty; removed with everything in it on destruction.
class ScopedTestDir {
 public:
  ScopedTestDir() {
    const ::testing::TestInfo* info =
        ::testing::UnitTest::GetInstance()->current_test_info();
    std::filesystem::path base(::testing::TempDir());
    path_ = (base / ("omma_model_tests_" + std::to_string(::getpid()) + "_" +
                     info->test_suite_name() + "_" + info->name()))
                .string();
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScopedTestDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScopedTestDir(const ScopedTestDir&) = delete;
  ScopedTestDir& operator=(const ScopedTestDir&) = delete;

  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const {
    return (std::filesystem::path(path_) / name).string();
  }
  // The names of the entries in the folder, sorted.
  std::vector<std::string> Entries() const {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(path_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  std::string path_;
};

// True when `text` contains `part`; for error-message assertions.
inline bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace omma

#endif  // OMMA_TESTS_MODEL_TEST_DIR_H_
