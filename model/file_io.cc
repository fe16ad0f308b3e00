#include "model/file_io.h"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace omma {
namespace {

std::string TypeName(const nlohmann::json& value) {
  return value.is_null() ? "null" : value.type_name();
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::string& content) {
  const std::string temporary =
      path + ".tmp-" + std::to_string(static_cast<long>(::getpid()));
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw FormatError(path + ": cannot write (" + std::strerror(errno) + ")");
    }
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      std::remove(temporary.c_str());
      throw FormatError(path + ": write failed (" + std::strerror(errno) + ")");
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temporary.c_str());
    throw FormatError(path + ": cannot rename into place (" + reason + ")");
  }
}

AtomicDirectory::AtomicDirectory(const std::string& path)
    : path_(path),
      temporary_(path + ".tmp-" +
                 std::to_string(static_cast<long>(::getpid()))) {
  std::error_code error;
  std::filesystem::remove_all(temporary_, error);
  if (!std::filesystem::create_directory(temporary_, error)) {
    throw FormatError(path + ": cannot create the output folder (" +
                      (error ? error.message() : "already exists") + ")");
  }
}

AtomicDirectory::~AtomicDirectory() {
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove_all(temporary_, ignored);
  }
}

std::string AtomicDirectory::FilePath(const std::string& name) const {
  return temporary_ + "/" + name;
}

void AtomicDirectory::Commit() {
  namespace fs = std::filesystem;
  std::error_code error;
  const std::string old =
      path_ + ".old-" + std::to_string(static_cast<long>(::getpid()));
  const bool had_old = fs::exists(path_, error);
  if (had_old) {
    if (!fs::is_directory(path_, error)) {
      throw FormatError(path_ + ": exists and is not a folder; not replaced");
    }
    fs::rename(path_, old, error);
    if (error) {
      throw FormatError(path_ + ": cannot replace the old folder (" +
                        error.message() + ")");
    }
  }
  fs::rename(temporary_, path_, error);
  if (error) {
    const std::string reason = error.message();
    if (had_old) fs::rename(old, path_, error);
    throw FormatError(path_ + ": cannot move the output into place (" + reason +
                      ")");
  }
  committed_ = true;
  if (had_old) fs::remove_all(old, error);
}

std::string ReadFileToString(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw FormatError(path + ": cannot open (" + std::strerror(errno) + ")");
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

nlohmann::json ReadJsonFile(const std::string& path) {
  const std::string text = ReadFileToString(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw FormatError(path + ": not valid JSON (" + e.what() + ")");
  }
}

void WriteJsonFile(const std::string& path, const nlohmann::json& value) {
  WriteFileAtomically(path, value.dump(2) + "\n");
}

JsonNode::JsonNode(const nlohmann::json& value, std::string file,
                   std::string path)
    : value_(value), file_(std::move(file)), path_(std::move(path)) {}

JsonNode JsonNode::Root(const nlohmann::json& value, const std::string& file) {
  return JsonNode(value, file, "");
}

void JsonNode::Fail(const std::string& expected) const {
  throw FormatError(file_ + ": " + (path_.empty() ? "(top level)" : path_) +
                    ": " + expected);
}

bool JsonNode::Has(const std::string& key) const {
  return value_.is_object() && value_.contains(key);
}

JsonNode JsonNode::operator[](const std::string& key) const {
  const std::string child = path_.empty() ? key : path_ + "." + key;
  if (!value_.is_object()) Fail("expected an object, got " + TypeName(value_));
  const auto it = value_.find(key);
  if (it == value_.end()) {
    throw FormatError(file_ + ": " + child + ": missing required key");
  }
  return JsonNode(*it, file_, child);
}

JsonNode JsonNode::operator[](size_t index) const {
  if (!value_.is_array()) Fail("expected an array, got " + TypeName(value_));
  const std::string child = path_ + "[" + std::to_string(index) + "]";
  if (index >= value_.size()) {
    throw FormatError(file_ + ": " + child + ": missing array element");
  }
  return JsonNode(value_[index], file_, child);
}

size_t JsonNode::Size() const {
  if (!value_.is_array()) Fail("expected an array, got " + TypeName(value_));
  return value_.size();
}

double JsonNode::Number() const {
  if (!value_.is_number()) Fail("expected a number, got " + TypeName(value_));
  const double x = value_.get<double>();
  if (!std::isfinite(x)) Fail("expected a finite number");
  return x;
}

int JsonNode::Int() const {
  if (!value_.is_number_integer()) {
    Fail("expected an integer, got " + (value_.is_number()
                                            ? std::string("a fractional number")
                                            : TypeName(value_)));
  }
  const bool in_range =
      value_.is_number_unsigned()
          ? value_.get<uint64_t>() <= static_cast<uint64_t>(INT32_MAX)
          : value_.get<int64_t>() >= INT32_MIN &&
                value_.get<int64_t>() <= INT32_MAX;
  if (!in_range) Fail("expected an integer in the 32-bit range");
  return static_cast<int>(value_.get<int64_t>());
}

bool JsonNode::Bool() const {
  if (!value_.is_boolean())
    Fail("expected true or false, got " + TypeName(value_));
  return value_.get<bool>();
}

std::string JsonNode::String() const {
  if (!value_.is_string()) Fail("expected a string, got " + TypeName(value_));
  return value_.get<std::string>();
}

std::vector<double> JsonNode::Numbers(size_t expected_size) const {
  if (!value_.is_array() || value_.size() != expected_size) {
    Fail("expected an array of " + std::to_string(expected_size) + " numbers");
  }
  std::vector<double> out;
  out.reserve(expected_size);
  for (size_t i = 0; i < expected_size; ++i) out.push_back((*this)[i].Number());
  return out;
}

double JsonNode::Number(const std::string& key) const {
  return (*this)[key].Number();
}

double JsonNode::NumberAtLeast(const std::string& key, double min) const {
  const JsonNode node = (*this)[key];
  const double x = node.Number();
  if (x < min) {
    std::ostringstream s;
    s << "expected a number >= " << min << ", got " << x;
    node.Fail(s.str());
  }
  return x;
}

double JsonNode::NumberAbove(const std::string& key, double min) const {
  const JsonNode node = (*this)[key];
  const double x = node.Number();
  if (!(x > min)) {
    std::ostringstream s;
    s << "expected a number > " << min << ", got " << x;
    node.Fail(s.str());
  }
  return x;
}

double JsonNode::NumberIn(const std::string& key, double min,
                          double max) const {
  const JsonNode node = (*this)[key];
  const double x = node.Number();
  if (x < min || x > max) {
    std::ostringstream s;
    s << "expected a number in [" << min << ", " << max << "], got " << x;
    node.Fail(s.str());
  }
  return x;
}

int JsonNode::IntAtLeast(const std::string& key, int min) const {
  const JsonNode node = (*this)[key];
  const int x = node.Int();
  if (x < min) {
    node.Fail("expected an integer >= " + std::to_string(min) + ", got " +
              std::to_string(x));
  }
  return x;
}

int JsonNode::IntIn(const std::string& key, int min, int max) const {
  const JsonNode node = (*this)[key];
  const int x = node.Int();
  if (x < min || x > max) {
    node.Fail("expected an integer in [" + std::to_string(min) + ", " +
              std::to_string(max) + "], got " + std::to_string(x));
  }
  return x;
}

std::string JsonNode::String(const std::string& key) const {
  return (*this)[key].String();
}

void JsonNode::CheckFormat(const std::string& expected_format,
                           int max_version) const {
  const std::string format = String("format");
  if (format != expected_format) {
    (*this)["format"].Fail("expected \"" + expected_format + "\", got \"" +
                           format + "\"");
  }
  IntIn("version", 1, max_version);
}

}  // namespace omma
