// File-format plumbing shared by every omma file: JSON with "format" and
// "version" keys validated on load, errors that name the file, the key and
// what was expected, and writes that go to a temporary name and are renamed.
#ifndef OMMA_MODEL_FILE_IO_H_
#define OMMA_MODEL_FILE_IO_H_

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace omma {

// Every user-facing input or output problem. what() is one line:
// "<file>: <key>: <what was expected>".
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes `content` to `path` via "<path>.tmp-<pid>" and rename(2), so a
// failed run never leaves a half-written or clobbered file. Throws
// FormatError naming the path when the folder is not writable.
void WriteFileAtomically(const std::string& path, const std::string& content);

// A folder written as a whole: files go into "<path>.tmp-<pid>/", and
// Commit() moves it to <path>, replacing an older folder of that name only
// then. Destroying it uncommitted removes the temporary folder, so a failed
// run leaves neither a partial folder nor a clobbered old one.
class AtomicDirectory {
 public:
  // Throws FormatError naming the path when it cannot be created.
  explicit AtomicDirectory(const std::string& path);
  ~AtomicDirectory();
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;

  // Where to write file `name` before Commit().
  std::string FilePath(const std::string& name) const;
  void Commit();

 private:
  std::string path_;
  std::string temporary_;
  bool committed_ = false;
};

std::string ReadFileToString(const std::string& path);

// Parses a JSON file; syntax errors name the file, line and column.
nlohmann::json ReadJsonFile(const std::string& path);

// Writes JSON pretty-printed with 2-space indent and a trailing newline.
void WriteJsonFile(const std::string& path, const nlohmann::json& value);

// A read-only view of one JSON node that knows where it came from, so that
// every validation error names the file and the full key path, e.g.
//   "unit.json: eyes[3].intrinsics.fx: expected a number, got string".
class JsonNode {
 public:
  JsonNode(const nlohmann::json& value, std::string file, std::string path);
  // The root of a document read from `file`.
  static JsonNode Root(const nlohmann::json& value, const std::string& file);

  bool Has(const std::string& key) const;
  JsonNode operator[](const std::string& key) const;  // required key
  JsonNode operator[](size_t index) const;            // required element
  size_t Size() const;  // element count of a required array

  double Number() const;
  int Int() const;
  bool Bool() const;
  std::string String() const;
  std::vector<double> Numbers(size_t expected_size) const;

  // Convenience accessors for required keys with range checks; the error
  // names the key and the admissible range.
  double Number(const std::string& key) const;
  double NumberAtLeast(const std::string& key, double min) const;
  double NumberAbove(const std::string& key, double min) const;
  double NumberIn(const std::string& key, double min, double max) const;
  int IntAtLeast(const std::string& key, int min) const;
  int IntIn(const std::string& key, int min, int max) const;
  std::string String(const std::string& key) const;

  // Checks "format" == expected_format and 1 <= "version" <= max_version.
  void CheckFormat(const std::string& expected_format, int max_version) const;

  [[noreturn]] void Fail(const std::string& expected) const;
  const nlohmann::json& Raw() const { return value_; }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

 private:
  const nlohmann::json& value_;
  std::string file_;
  std::string path_;
};

}  // namespace omma

#endif  // OMMA_MODEL_FILE_IO_H_
