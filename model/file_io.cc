#include "model/file_io.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <unordered_set>

namespace omma {
namespace {

namespace fs = std::filesystem;

// omma's files nest a few levels; anything deeper is not one of them, and
// the limit keeps every recursive walk of a document bounded.
constexpr int kMaxJsonDepth = 64;

std::string TypeName(const nlohmann::json& value) {
  return value.is_null() ? "null" : value.type_name();
}

std::string ProcessSuffix() {
  return std::to_string(static_cast<long>(::getpid()));
}

// "out/" and "out" name the same folder; the temporary must sit beside it.
std::string WithoutTrailingSlashes(std::string path) {
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  return path;
}

// The absolute path with links and "..", "." resolved as far as it exists.
fs::path Resolved(const std::string& path) {
  std::error_code error;
  const fs::path absolute = fs::absolute(path, error);
  if (error) return fs::path(path).lexically_normal();
  fs::path canonical = fs::weakly_canonical(absolute, error);
  if (error) return absolute.lexically_normal();
  return canonical;
}

bool SamePath(const fs::path& a, const fs::path& b) {
  if (a == b) return true;
  std::error_code error;
  return fs::exists(a, error) && fs::exists(b, error) &&
         fs::equivalent(a, b, error);
}

// Whether `inner` lies strictly below the folder `outer`.
bool IsBelow(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return i != inner.end();
}

// The key path a JSON parse has reached, tracked through the parser's
// callback, and the keys seen so far in every open object (duplicates are
// errors: nlohmann::json would keep the last one silently).
class ParsePosition {
 public:
  explicit ParsePosition(const std::string& source) : source_(source) {}

  bool Event(int depth, nlohmann::json::parse_event_t event,
             const nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        if (depth >= kMaxJsonDepth) {
          throw FormatError(
              source_ + ": " + Where(true) + "nested deeper than " +
              std::to_string(kMaxJsonDepth) + " levels; not an omma file");
        }
        NextElement();
        frames_.push_back({event == Event::array_start, -1, "", {}});
        break;
      case Event::key: {
        Frame& top = frames_.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second) {
          throw FormatError(source_ + ": " + Where(false) +
                            "duplicate key (each key may appear once)");
        }
        break;
      }
      case Event::object_end:
      case Event::array_end:
        frames_.pop_back();
        break;
      case Event::value:
        NextElement();
        break;
    }
    return true;
  }

  // "a.b[3]: " where the parser stopped (`pending`: inside an array, at the
  // element after the last complete one); empty at the top level.
  std::string Where(bool pending) const {
    std::string path;
    for (size_t i = 0; i < frames_.size(); ++i) {
      const Frame& f = frames_[i];
      const bool last = i + 1 == frames_.size();
      if (f.array) {
        const long index = f.index + (last && pending ? 1 : 0);
        if (index >= 0) path += "[" + std::to_string(index) + "]";
      } else if (!f.key.empty()) {
        path += (path.empty() ? "" : ".") + f.key;
      }
    }
    return path.empty() ? "" : path + ": ";
  }

 private:
  struct Frame {
    bool array = false;
    long index = -1;  // arrays: the last element begun
    std::string key;  // objects: the last key read
    std::set<std::string> keys;
  };
  void NextElement() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
  }

  const std::string& source_;
  std::vector<Frame> frames_;
};

// nlohmann's "[json.exception.parse_error.101] parse error at line 1,
// column 2: syntax error ..." without the library's tag.
std::string WithoutLibraryTag(const std::string& message) {
  if (message.rfind("[json.exception.", 0) == 0) {
    const size_t end = message.find("] ");
    if (end != std::string::npos) return message.substr(end + 2);
  }
  return message;
}

void CheckFiniteAt(const nlohmann::json& value, const std::string& source,
                   const std::string& path, int depth) {
  if (depth > kMaxJsonDepth) return;
  if (value.is_number_float() && !std::isfinite(value.get<double>())) {
    throw FormatError(source + ": " + (path.empty() ? "(top level)" : path) +
                      ": a non-finite number (" +
                      FormatNumber(value.get<double>()) +
                      ") cannot be written; the computation failed");
  }
  if (value.is_object()) {
    for (const auto& [key, child] : value.items()) {
      CheckFiniteAt(child, source, path.empty() ? key : path + "." + key,
                    depth + 1);
    }
  } else if (value.is_array()) {
    for (size_t i = 0; i < value.size(); ++i) {
      CheckFiniteAt(value[i], source, path + "[" + std::to_string(i) + "]",
                    depth + 1);
    }
  }
}

}  // namespace

// --- Numbers ---------------------------------------------------------------

NumberRange NumberRange::Any() { return NumberRange(); }

NumberRange NumberRange::AtLeast(double min) {
  NumberRange r;
  r.min_ = min;
  return r;
}

NumberRange NumberRange::Above(double min) {
  NumberRange r = AtLeast(min);
  r.min_open_ = true;
  return r;
}

NumberRange NumberRange::In(double min, double max) {
  NumberRange r = AtLeast(min);
  r.max_ = max;
  return r;
}

NumberRange NumberRange::AboveAtMost(double min, double max) {
  NumberRange r = In(min, max);
  r.min_open_ = true;
  return r;
}

bool NumberRange::Contains(double x) const {
  if (!std::isfinite(x)) return false;
  const bool above_min = min_open_ ? x > min_ : x >= min_;
  const bool below_max = max_open_ ? x < max_ : x <= max_;
  return above_min && below_max;
}

std::string NumberRange::Describe(const std::string& noun) const {
  const bool has_min = std::isfinite(min_);
  const bool has_max = std::isfinite(max_);
  if (has_min && has_max) {
    return noun + " in " + (min_open_ ? "(" : "[") + FormatNumber(min_) + ", " +
           FormatNumber(max_) + (max_open_ ? ")" : "]");
  }
  if (has_min) {
    return noun + (min_open_ ? " > " : " >= ") + FormatNumber(min_);
  }
  if (has_max) {
    return noun + (max_open_ ? " < " : " <= ") + FormatNumber(max_);
  }
  return noun == "a number" ? "a finite number" : noun;
}

std::string NumberProblem(double x, const NumberRange& range,
                          const std::string& noun) {
  if (range.Contains(x)) return "";
  return "expected " + range.Describe(noun) + ", got " + FormatNumber(x);
}

std::string IntegerProblem(long long x, long long min, long long max) {
  if (x >= min && x <= max) return "";
  // The bounds of int itself are no bounds to a reader.
  const bool has_min = min > INT32_MIN;
  const bool has_max = max < INT32_MAX;
  const std::string range =
      has_min && has_max
          ? "in [" + std::to_string(min) + ", " + std::to_string(max) + "]"
      : has_min ? ">= " + std::to_string(min)
      : has_max ? "<= " + std::to_string(max)
                : "in the 32-bit range";
  return "expected an integer " + range + ", got " + std::to_string(x);
}

std::string FormatNumber(double x) {
  if (std::isfinite(x) && x == std::floor(x) && std::abs(x) < 1e15) {
    return std::to_string(static_cast<long long>(x));  // 200000, not 2e+05
  }
  char text[64];
  const auto result = std::to_chars(text, text + sizeof(text), x);
  return std::string(text, result.ptr);
}

std::string IdRanges(std::vector<int> ids) {
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::string text;
  for (size_t begin = 0; begin < ids.size();) {
    size_t end = begin + 1;  // [begin, end): consecutive ids
    while (end < ids.size() && ids[end] == ids[end - 1] + 1) ++end;
    const auto add = [&](const std::string& item) {
      text += (text.empty() ? "" : ", ") + item;
    };
    if (end - begin >= 3) {
      add(std::to_string(ids[begin]) + "-" + std::to_string(ids[end - 1]));
    } else {
      for (size_t k = begin; k < end; ++k) add(std::to_string(ids[k]));
    }
    begin = end;
  }
  return text;
}

// --- Outputs ---------------------------------------------------------------

namespace {

// Throws unless `path` is absent, empty, or holds a file of kind `written`.
void CheckReplaceable(const std::string& path, const std::string& written) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) return;
  // The first bytes tell every kind but JSON's format: a large image or
  // point cloud is not read whole.
  std::ifstream in(path, std::ios::binary);
  std::string existing(4096, '\0');
  in.read(existing.data(), static_cast<std::streamsize>(existing.size()));
  existing.resize(static_cast<size_t>(in.gcount()));
  const size_t first = existing.find_first_not_of(" \t\r\n");
  if (first != std::string::npos &&
      (existing[first] == '{' || existing[first] == '[')) {
    existing.append(std::istreambuf_iterator<char>(in),
                    std::istreambuf_iterator<char>());
  }
  const std::string kind = FileKind(existing);
  if (kind != "nothing" && kind != written) {
    throw FormatError(path + ": exists and holds " + kind +
                      "; not replaced by " + written +
                      " (remove it or choose another path)");
  }
}

}  // namespace

void CheckOutputAgainstInputs(const std::string& out,
                              const std::vector<std::string>& inputs) {
  const fs::path target = Resolved(WithoutTrailingSlashes(out));
  for (const std::string& input : inputs) {
    if (input.empty()) continue;
    const fs::path source = Resolved(WithoutTrailingSlashes(input));
    if (SamePath(target, source)) {
      throw FormatError(out + ": is an input of this command (" + input +
                        "); inputs are never overwritten, choose another "
                        "output path");
    }
    if (IsBelow(source, target)) {
      throw FormatError(out + ": holds the input " + input +
                        "; writing the output there would replace it, "
                        "choose another output path");
    }
  }
}

std::string OmmaFileKind(const std::string& format) {
  return "an " + format + " file";
}

void CheckOutputExtension(const std::string& path,
                          const std::vector<std::string>& extensions) {
  std::string extension = fs::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  std::string expected;
  for (const std::string& e : extensions) {
    if (extension == e) return;
    expected += (expected.empty() ? "" : " or ") + e;
  }
  throw FormatError(
      path + ": expected a file name ending in " + expected +
      " (the format written there), got " +
      (extension.empty() ? "no extension" : "\"" + extension + "\""));
}

void CheckOutputFile(const std::string& path, const std::string& kind) {
  if (path.empty()) throw FormatError("(empty path): expected an output file");
  std::error_code error;
  if (fs::is_directory(path, error)) {
    throw FormatError(path + ": is a folder, expected the path of a file");
  }
  fs::path folder = fs::path(path).parent_path();
  if (folder.empty()) folder = ".";
  if (!fs::exists(folder, error)) {
    throw FormatError(path + ": cannot write, the folder " + folder.string() +
                      " does not exist");
  }
  if (!fs::is_directory(folder, error)) {
    throw FormatError(path + ": cannot write, " + folder.string() +
                      " is not a folder");
  }
  if (::access(folder.c_str(), W_OK) != 0) {
    throw FormatError(path + ": cannot write into " + folder.string() + " (" +
                      std::strerror(errno) + ")");
  }
  if (!kind.empty()) CheckReplaceable(path, kind);
}

std::string FileKind(const std::string& content) {
  const size_t first = content.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "nothing";
  const auto starts = [&](const char* magic, size_t size) {
    return content.compare(0, size, magic, size) == 0;
  };
  if (starts("\x89PNG", 4)) return "a PNG image";
  if (starts("%PDF", 4)) return "a PDF document";
  if (starts("II*\0", 4) || starts("MM\0*", 4)) return "a TIFF image";
  if (starts("ply\n", 4)) return "a PLY point cloud";
  if (content[first] == '<') return "markup";
  if (content[first] != '{' && content[first] != '[') {
    const std::string header = content.substr(0, content.find('\n'));
    const bool csv_header = header.find(',') != std::string::npos &&
                            header.find_first_not_of(
                                "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQ"
                                "RSTUVWXYZ0123456789_,") == std::string::npos &&
                            header.find(",,") == std::string::npos &&
                            header.front() != ',' && header.back() != ',';
    return csv_header ? "a CSV table with columns " + header : "text";
  }
  const nlohmann::json json = nlohmann::json::parse(content, nullptr, false);
  if (json.is_object() && json.contains("format") &&
      json["format"].is_string()) {
    return "an " + json["format"].get<std::string>() + " file";
  }
  return "a JSON file";
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  CheckReplaceable(path, FileKind(content));
  const std::string temporary = path + ".tmp-" + ProcessSuffix();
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

namespace {

// The marker's first line: "omma output: <kind>".
constexpr char kMarkerKindPrefix[] = "omma output: ";

}  // namespace

std::string OutputFolderKind(const std::string& path) {
  std::ifstream in(fs::path(path) / kOutputMarker);
  std::string first;
  if (!in || !std::getline(in, first)) return "";
  const std::string prefix = kMarkerKindPrefix;
  return first.compare(0, prefix.size(), prefix) == 0
             ? first.substr(prefix.size())
             : "";
}

AtomicDirectory::AtomicDirectory(const std::string& path,
                                 const std::string& kind, bool replace_existing,
                                 const std::vector<std::string>& inputs)
    : path_(WithoutTrailingSlashes(path)),
      kind_(kind),
      temporary_(path_ + ".tmp-" + ProcessSuffix()),
      replace_existing_(replace_existing) {
  if (path_.empty())
    throw FormatError("(empty path): expected an output folder");
  CheckOutputAgainstInputs(path_, inputs);
  std::error_code error;
  if (fs::exists(path_, error)) {
    if (!fs::is_directory(path_, error)) {
      throw FormatError(path_ + ": exists and is not a folder; not replaced");
    }
    if (!fs::exists(fs::path(path_) / kOutputMarker, error)) {
      throw FormatError(path_ +
                        ": exists and was not written by omma (it has no " +
                        kOutputMarker +
                        " marker); not replaced: choose another path or "
                        "remove it");
    }
    const std::string existing = OutputFolderKind(path_);
    if (existing != kind_) {
      throw FormatError(
          path_ + ": exists and holds " +
          (existing.empty() ? std::string("an omma output of unrecorded kind")
                            : "an omma " + existing) +
          ", not an omma " + kind_ +
          "; never replaced, with or without --force: choose another path or "
          "remove it");
    }
    if (!replace_existing_) {
      throw FormatError(path_ + ": exists (an earlier omma " + kind_ +
                        "); --force replaces it");
    }
  }
  fs::remove_all(temporary_, error);
  if (!fs::create_directory(temporary_, error)) {
    throw FormatError(path_ + ": cannot create the output folder (" +
                      (error ? error.message() : "already exists") + ")");
  }
  WriteFileAtomically(FilePath(kOutputMarker),
                      kMarkerKindPrefix + kind_ +
                          "\nThis folder was written by omma; omma replaces "
                          "it only with another " +
                          kind_ + ", and only when given --force.\n");
}

AtomicDirectory::~AtomicDirectory() {
  if (!committed_) {
    std::error_code ignored;
    fs::remove_all(temporary_, ignored);
  }
}

std::string AtomicDirectory::FilePath(const std::string& name) const {
  return temporary_ + "/" + name;
}

void AtomicDirectory::Commit() {
  std::error_code error;
  const std::string old = path_ + ".old-" + ProcessSuffix();
  const bool had_old = fs::exists(path_, error);
  if (had_old) {
    if (!fs::is_directory(path_, error)) {
      throw FormatError(path_ + ": exists and is not a folder; not replaced");
    }
    if (!replace_existing_ || OutputFolderKind(path_) != kind_) {
      throw FormatError(path_ +
                        ": appeared while omma was writing it; not replaced");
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

// --- Inputs ----------------------------------------------------------------

std::string ReadFileToString(const std::string& path) {
  std::error_code error;
  if (fs::is_directory(path, error)) {
    throw FormatError(path + ": is a folder, expected a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw FormatError(path + ": cannot open (" + std::strerror(errno) + ")");
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) {
    throw FormatError(path + ": cannot read (" + std::strerror(errno) + ")");
  }
  return buffer.str();
}

nlohmann::json ParseJson(const std::string& text, const std::string& source) {
  ParsePosition position(source);
  try {
    return nlohmann::json::parse(
        text, [&position](int depth, nlohmann::json::parse_event_t event,
                          nlohmann::json& parsed) {
          return position.Event(depth, event, parsed);
        });
  } catch (const nlohmann::json::out_of_range& e) {  // e.g. 1e400
    throw FormatError(source + ": " + position.Where(true) +
                      "number out of range (" + WithoutLibraryTag(e.what()) +
                      "); expected a number within double range");
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(source + ": " + position.Where(true) +
                      "not valid JSON (" + WithoutLibraryTag(e.what()) + ")");
  }
}

nlohmann::json ReadJsonFile(const std::string& path) {
  return ParseJson(ReadFileToString(path), path);
}

void WriteJsonFile(const std::string& path, const nlohmann::json& value) {
  WriteFileAtomically(path, value.dump(2) + "\n");
}

void CheckAllFinite(const nlohmann::json& value, const std::string& source) {
  CheckFiniteAt(value, source, "", 0);
}

// --- JsonNode --------------------------------------------------------------

struct JsonNode::ReadLog {
  std::unordered_set<const nlohmann::json*> read;   // reached by a key/index
  std::unordered_set<const nlohmann::json*> whole;  // taken as a whole
};

JsonNode::JsonNode(const nlohmann::json& value, std::string file,
                   std::string path)
    : JsonNode(value, std::move(file), std::move(path), nullptr) {}

JsonNode::JsonNode(const nlohmann::json& value, std::string file,
                   std::string path, std::shared_ptr<ReadLog> log)
    : value_(value),
      file_(std::move(file)),
      path_(std::move(path)),
      log_(std::move(log)) {}

JsonNode JsonNode::Root(const nlohmann::json& value, const std::string& file) {
  return JsonNode(value, file, "", std::make_shared<ReadLog>());
}

JsonNode JsonNode::RootAt(const nlohmann::json& value, const std::string& file,
                          const std::string& path) {
  return JsonNode(value, file, path, std::make_shared<ReadLog>());
}

void JsonNode::MarkRead(const nlohmann::json& child) const {
  if (log_) log_->read.insert(&child);
}

void JsonNode::Fail(const std::string& expected) const {
  throw FormatError(file_ + ": " + (path_.empty() ? "(top level)" : path_) +
                    ": " + expected);
}

void JsonNode::FailBelow(const std::string& message) const {
  throw FormatError(file_ + ": " + (path_.empty() ? "" : path_ + ".") +
                    message);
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
  MarkRead(*it);
  return JsonNode(*it, file_, child, log_);
}

JsonNode JsonNode::operator[](size_t index) const {
  if (!value_.is_array()) Fail("expected an array, got " + TypeName(value_));
  const std::string child = path_ + "[" + std::to_string(index) + "]";
  if (index >= value_.size()) {
    throw FormatError(file_ + ": " + child + ": missing array element");
  }
  MarkRead(value_[index]);
  return JsonNode(value_[index], file_, child, log_);
}

size_t JsonNode::Size() const {
  if (!value_.is_array()) Fail("expected an array, got " + TypeName(value_));
  return value_.size();
}

double JsonNode::Number() const { return Number(NumberRange::Any()); }

double JsonNode::Number(const NumberRange& range) const {
  if (!value_.is_number()) Fail("expected a number, got " + TypeName(value_));
  const double x = value_.get<double>();
  const std::string problem = NumberProblem(x, range);
  if (!problem.empty()) Fail(problem);
  return x;
}

int JsonNode::Int() const { return Int(INT32_MIN, INT32_MAX); }

int JsonNode::Int(int min, int max) const {
  if (!value_.is_number_integer()) {
    Fail("expected an integer, got " + (value_.is_number()
                                            ? std::string("a fractional number")
                                            : TypeName(value_)));
  }
  if (value_.is_number_unsigned() &&
      value_.get<uint64_t>() > static_cast<uint64_t>(INT64_MAX)) {
    Fail(IntegerProblem(INT64_MAX, min, max));
  }
  const long long x = value_.get<int64_t>();
  const std::string problem = IntegerProblem(x, min, max);
  if (!problem.empty()) Fail(problem);
  return static_cast<int>(x);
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

double JsonNode::Number(const std::string& key,
                        const NumberRange& range) const {
  return (*this)[key].Number(range);
}

double JsonNode::NumberAtLeast(const std::string& key, double min) const {
  return Number(key, NumberRange::AtLeast(min));
}

double JsonNode::NumberAbove(const std::string& key, double min) const {
  return Number(key, NumberRange::Above(min));
}

double JsonNode::NumberIn(const std::string& key, double min,
                          double max) const {
  return Number(key, NumberRange::In(min, max));
}

int JsonNode::IntAtLeast(const std::string& key, int min) const {
  return (*this)[key].Int(min, INT32_MAX);
}

int JsonNode::IntIn(const std::string& key, int min, int max) const {
  return (*this)[key].Int(min, max);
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

const nlohmann::json& JsonNode::Raw() const {
  if (log_) log_->whole.insert(&value_);
  return value_;
}

void JsonNode::CheckNoUnknownKeys() const {
  if (!log_ || log_->whole.count(&value_)) return;
  if (value_.is_object()) {
    std::string known;
    for (const auto& [key, child] : value_.items()) {
      if (log_->read.count(&child)) known += (known.empty() ? "" : ", ") + key;
    }
    for (const auto& [key, child] : value_.items()) {
      const std::string path = path_.empty() ? key : path_ + "." + key;
      if (!log_->read.count(&child)) {
        throw FormatError(file_ + ": " + path + ": unknown key" +
                          (known.empty()
                               ? std::string(" (this object takes none here)")
                               : " (read here: " + known + ")") +
                          "; see docs/formats.md");
      }
      JsonNode(child, file_, path, log_).CheckNoUnknownKeys();
    }
  } else if (value_.is_array()) {
    for (size_t i = 0; i < value_.size(); ++i) {
      if (!log_->read.count(&value_[i])) continue;
      JsonNode(value_[i], file_, path_ + "[" + std::to_string(i) + "]", log_)
          .CheckNoUnknownKeys();
    }
  }
}

FormatError::FormatError(const std::string& message)
    : std::runtime_error(OneLine(message)) {}

std::string OneLine(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f) {
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else {
      char escaped[8];
      std::snprintf(escaped, sizeof(escaped), "\\x%02x", u);
      out += escaped;
    }
  }
  return out;
}

nlohmann::json NumberOrNull(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

nlohmann::json FiniteOrNull(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

std::string FileStem(const std::string& path) {
  return fs::path(path).stem().string();
}

}  // namespace omma
