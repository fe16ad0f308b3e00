// File-format plumbing shared by every omma file: JSON with "format" and
// "version" keys validated on load, errors that name the file, the key and
// what was expected, one validation layer for numbers, and writes that go
// to a temporary name and are renamed, never over an input.
#ifndef OMMA_MODEL_FILE_IO_H_
#define OMMA_MODEL_FILE_IO_H_

#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace omma {

// Every user-facing input or output problem. what() is one line:
// "<file>: <key>: <what was expected>". Keys and text quoted from an input
// may hold control characters (a key with a newline in it): they are
// written escaped ("\n", "\x01"), so the message stays one line.
class FormatError : public std::runtime_error {
 public:
  explicit FormatError(const std::string& message);
};

// `text` with its control characters escaped: "\n", "\r", "\t", else
// "\xNN".
std::string OneLine(const std::string& text);

// ---------------------------------------------------------------------------
// Numbers: the one validation layer of every loader and every flag. A value
// is admissible when it is finite and inside its range; an integer also
// when it fits its type (the parsers report overflow).

// An interval of admissible numbers; each end closed, open or absent.
class NumberRange {
 public:
  static NumberRange Any();                                // any finite number
  static NumberRange AtLeast(double min);                  // [min, inf)
  static NumberRange Above(double min);                    // (min, inf)
  static NumberRange In(double min, double max);           // [min, max]
  static NumberRange AboveAtMost(double min, double max);  // (min, max]

  bool Contains(double x) const;  // false for NaN and infinities
  // "a finite number", "a number >= 0", "a number in (0, 1]", ...;
  // `noun` may be "an integer".
  std::string Describe(const std::string& noun = "a number") const;

 private:
  double min_ = -std::numeric_limits<double>::infinity();
  double max_ = std::numeric_limits<double>::infinity();
  bool min_open_ = false;
  bool max_open_ = false;
};

// Empty when `x` is admissible, else "expected <range>, got <x>".
std::string NumberProblem(double x, const NumberRange& range,
                          const std::string& noun = "a number");
// Empty when min <= x <= max, else "expected an integer in [min, max], got x".
std::string IntegerProblem(long long x, long long min, long long max);
// The shortest text that reads back as `x` ("0.2", "1e+300", "inf", "nan"),
// integers below 1e15 in full ("200000").
std::string FormatNumber(double x);
// Ids for a message, ascending, runs of three or more as ranges:
// {1, 2, 3, 5, 8, 9} -> "1-3, 5, 8, 9".
std::string IdRanges(std::vector<int> ids);

// ---------------------------------------------------------------------------
// Outputs.

// A JSON number, or null where there is no value.
nlohmann::json NumberOrNull(const std::optional<double>& value);
// A JSON number, or null for a non-finite value (NaN: "does not exist").
nlohmann::json FiniteOrNull(double value);

// The file's name without its folder and extension: "a/b.json" -> "b".
std::string FileStem(const std::string& path);

// The marker file AtomicDirectory writes into every folder: a folder
// without it was not written by omma and is never replaced.
inline constexpr char kOutputMarker[] = ".omma-output";

// Throws FormatError unless writing `out` leaves every input of the command
// untouched: `out` must not be an input (the same file or folder, by any
// spelling or link), nor a folder that holds one (replacing it would delete
// the input). Call it before any long work.
void CheckOutputAgainstInputs(const std::string& out,
                              const std::vector<std::string>& inputs);

// Throws FormatError naming the path unless a file can be written there:
// its folder exists and `path` is not itself a folder; with `kind` (what
// the command will write, as FileKind names it: OmmaFileKind("omma.
// calibration"), FileKind(csv_header)), an existing file there must be of
// that kind (WriteFileAtomically's rule, checked early). Call it before
// any long work, so that a bad --out fails at once.
void CheckOutputFile(const std::string& path, const std::string& kind = "");
// FileKind of an omma JSON file of `format`: "an omma.calibration file".
std::string OmmaFileKind(const std::string& format);
// Throws FormatError naming the path unless it ends in one of `extensions`
// (".png"; compared without case): a file's name says what it holds, and
// the commands that write images write the format their name says.
void CheckOutputExtension(const std::string& path,
                          const std::vector<std::string>& extensions);

// Writes `content` to `path` via "<path>.tmp-<pid>" and rename(2), so a
// failed run never leaves a half-written or clobbered file. An existing
// file is replaced only by one of its own kind (FileKind: an omma JSON
// file only by the same format, a PNG by a PNG, text by text), so that an
// --out that names some other command's file (a dataset's truth.json, an
// image) does not destroy it. Throws FormatError naming the path when the
// folder is not writable or the file is of another kind.
void WriteFileAtomically(const std::string& path, const std::string& content);
// What a file's bytes hold, for WriteFileAtomically: "an omma.truth file"
// (a JSON object with that "format"), "a JSON file", "a PNG image", "a PDF
// document", "a TIFF image", "a PLY point cloud", "markup" (< first), "a
// CSV table with columns a,b,c" (text whose first line is a header of two
// or more names of letters, digits and underscores), "text", or "nothing"
// (empty).
std::string FileKind(const std::string& content);

// A folder written as a whole: files go into "<path>.tmp-<pid>/", and
// Commit() moves it to <path>, replacing an older folder of that name only
// then. Destroying it uncommitted removes the temporary folder, so a failed
// run leaves neither a partial folder nor a clobbered old one. Every folder
// it writes holds kOutputMarker, which names what the folder holds (its
// `kind`: "dataset", "inspection", ...).
//
// One rule for every command that writes a folder, checked by the
// constructor before any work: the folder is never one of the command's
// `inputs`, nor a folder that holds one (CheckOutputAgainstInputs), with or
// without --force; an existing folder is replaced only when
// `replace_existing` (the commands' --force) is set and its marker names
// the same kind, so that --force never turns one command's output into
// another's (a dataset into a report).
class AtomicDirectory {
 public:
  // Throws FormatError naming the path when it cannot be created, holds an
  // input, or exists and is not an omma output folder of `kind` that
  // `replace_existing` allows to replace.
  AtomicDirectory(const std::string& path, const std::string& kind,
                  bool replace_existing,
                  const std::vector<std::string>& inputs);
  ~AtomicDirectory();
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;

  // Where to write file `name` before Commit().
  std::string FilePath(const std::string& name) const;
  void Commit();

 private:
  std::string path_;
  std::string kind_;
  std::string temporary_;
  bool replace_existing_ = false;
  bool committed_ = false;
};

// The kind an omma output folder's marker names ("dataset"); "" for a
// folder without a marker or with one an earlier omma wrote (no kind).
std::string OutputFolderKind(const std::string& path);

// ---------------------------------------------------------------------------
// Inputs.

std::string ReadFileToString(const std::string& path);

// Parses JSON text read from `source`. Every error is one FormatError line
// naming the source, the position and the key where parsing stopped
// (syntax errors, numbers beyond double range such as 1e400, duplicate
// keys).
nlohmann::json ParseJson(const std::string& text, const std::string& source);
nlohmann::json ReadJsonFile(const std::string& path);

// Writes JSON pretty-printed with 2-space indent and a trailing newline.
void WriteJsonFile(const std::string& path, const nlohmann::json& value);
// Throws FormatError naming `source` and the first key that holds a
// non-finite number (JSON has none: it would be written as null).
void CheckAllFinite(const nlohmann::json& value, const std::string& source);

// A read-only view of one JSON node that knows where it came from, so that
// every validation error names the file and the full key path, e.g.
//   "unit.json: eyes[3].intrinsics.fx: expected a number, got string".
// Nodes of one document remember which keys were read, so that
// CheckNoUnknownKeys() can reject the rest (a typo never passes silently).
class JsonNode {
 public:
  JsonNode(const nlohmann::json& value, std::string file, std::string path);
  // The root of a document read from `file`.
  static JsonNode Root(const nlohmann::json& value, const std::string& file);
  // A part of a document read on its own (a calibration's solve record),
  // whose keys are tracked from here and named below `path` in messages.
  static JsonNode RootAt(const nlohmann::json& value, const std::string& file,
                         const std::string& path);

  bool Has(const std::string& key) const;
  JsonNode operator[](const std::string& key) const;  // required key
  JsonNode operator[](size_t index) const;            // required element
  size_t Size() const;  // element count of a required array

  double Number() const;  // any finite number
  double Number(const NumberRange& range) const;
  int Int() const;  // any 32-bit integer
  int Int(int min, int max) const;
  bool Bool() const;
  std::string String() const;
  std::vector<double> Numbers(size_t expected_size) const;

  // Convenience accessors for required keys with range checks; the error
  // names the key and the admissible range.
  double Number(const std::string& key) const;
  double Number(const std::string& key, const NumberRange& range) const;
  double NumberAtLeast(const std::string& key, double min) const;
  double NumberAbove(const std::string& key, double min) const;
  double NumberIn(const std::string& key, double min, double max) const;
  int IntAtLeast(const std::string& key, int min) const;
  int IntIn(const std::string& key, int min, int max) const;
  std::string String(const std::string& key) const;

  // Checks "format" == expected_format and 1 <= "version" <= max_version.
  void CheckFormat(const std::string& expected_format, int max_version) const;
  // Throws FormatError naming the first key below this node that no
  // accessor read (Raw() counts as reading the whole subtree). Call it
  // after reading everything.
  void CheckNoUnknownKeys() const;

  [[noreturn]] void Fail(const std::string& expected) const;
  // For a message that starts with a key below this node ("sensor: ...",
  // as model/shell_layout.h's checks write them): "<file>: <path>.<message>".
  [[noreturn]] void FailBelow(const std::string& message) const;
  // The JSON value itself; counts as reading all of it.
  const nlohmann::json& Raw() const;
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }

 private:
  struct ReadLog;
  JsonNode(const nlohmann::json& value, std::string file, std::string path,
           std::shared_ptr<ReadLog> log);
  void MarkRead(const nlohmann::json& child) const;

  const nlohmann::json& value_;
  std::string file_;
  std::string path_;
  std::shared_ptr<ReadLog> log_;  // null: keys are not tracked
};

}  // namespace omma

#endif  // OMMA_MODEL_FILE_IO_H_
