#include "model/file_io.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/model/test_dir.h"

namespace omma {
namespace {

// The message of the FormatError `f` throws ("" and a test failure when it
// does not throw).
template <typename F>
std::string FormatErrorOf(F f) {
  try {
    f();
  } catch (const FormatError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no FormatError";
  return "";
}

TEST(FileIoTest, WriteFileAtomicallyWritesAndReplaces) {
  const ScopedTestDir dir;
  const std::string path = dir.File("out.txt");
  WriteFileAtomically(path, "first\n");
  EXPECT_EQ(ReadFileToString(path), "first\n");
  WriteFileAtomically(path, std::string("second\0binary", 13));
  EXPECT_EQ(ReadFileToString(path), std::string("second\0binary", 13));
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"out.txt"});
}

// An --out naming another command's file does not destroy it: a file is
// replaced only by one of its own kind.
TEST(FileIoTest, AFileIsReplacedOnlyByOneOfItsKind) {
  const ScopedTestDir dir;
  const std::string path = dir.File("truth.json");
  const std::string truth = R"({"format": "omma.truth", "version": 1})";
  WriteFileAtomically(path, truth);
  const std::string rerun = R"({"format": "omma.truth", "version": 1, "x": 2})";
  WriteFileAtomically(path, rerun);  // the same format: a rerun replaces it
  EXPECT_EQ(ReadFileToString(path), rerun);
  EXPECT_EQ(FormatErrorOf([&] {
              WriteFileAtomically(path, R"({"format": "omma.measurement"})");
            }),
            path +
                ": exists and holds an omma.truth file; not replaced by an "
                "omma.measurement file (remove it or choose another path)");
  EXPECT_NE(FormatErrorOf([&] {
              WriteFileAtomically(path, "\x89PNG\r\n");
            }).find("not replaced by a PNG image"),
            std::string::npos);
  EXPECT_EQ(ReadFileToString(path), rerun);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"truth.json"});
  const std::string empty = dir.File("empty.json");
  WriteFileAtomically(empty, "");
  WriteFileAtomically(empty, truth);  // nothing to lose
  EXPECT_EQ(ReadFileToString(empty), truth);
  EXPECT_EQ(FileKind("ply\nformat ascii 1.0\n"), "a PLY point cloud");
  EXPECT_EQ(FileKind("[1, 2]"), "a JSON file");
  // A CSV table is known by its header: one omma command's table replaces
  // its own earlier output, never another table or a text.
  EXPECT_EQ(FileKind("eye,exposure\n1,2\n"),
            "a CSV table with columns eye,exposure");
  EXPECT_EQ(FileKind("notes, written by hand\n"), "text");
  EXPECT_EQ(FileKind("a,,b\n"), "text");
  const std::string table = dir.File("points.csv");
  WriteFileAtomically(table, "point,x_mm\n1,2\n");
  WriteFileAtomically(table, "point,x_mm\n1,3\n");  // a rerun
  EXPECT_TRUE(Contains(
      FormatErrorOf([&] { WriteFileAtomically(table, "eye,x_px\n1,2\n"); }),
      "not replaced by a CSV table with columns eye,x_px"));
  EXPECT_NO_THROW(CheckOutputFile(table, FileKind("point,x_mm\n")));
  EXPECT_TRUE(Contains(
      FormatErrorOf([&] { CheckOutputFile(table, OmmaFileKind("omma.x")); }),
      "exists and holds a CSV table with columns point,x_mm; not replaced by "
      "an omma.x file"));
  EXPECT_EQ(ReadFileToString(table), "point,x_mm\n1,3\n");
}

TEST(FileIoTest, WriteIntoMissingFolderThrowsNamingThePath) {
  const ScopedTestDir dir;
  const std::string path = dir.File("no-such-folder/out.json");
  const std::string message =
      FormatErrorOf([&] { WriteFileAtomically(path, "{}"); });
  EXPECT_TRUE(Contains(message, path)) << message;
  EXPECT_TRUE(dir.Entries().empty());
}

TEST(FileIoTest, WriteUnderARegularFileThrowsAndLeavesNoTemporary) {
  // A "folder" that is a file: fails for root too, unlike permissions.
  const ScopedTestDir dir;
  const std::string file = dir.File("plain");
  WriteFileAtomically(file, "x");
  const std::string path = file + "/out.json";
  const std::string message =
      FormatErrorOf([&] { WriteFileAtomically(path, "{}"); });
  EXPECT_TRUE(Contains(message, path)) << message;
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"plain"});
}

TEST(FileIoTest, WriteIntoReadOnlyFolderThrowsAndLeavesNoTemporary) {
  if (::geteuid() == 0) {
    GTEST_SKIP() << "root writes into read-only folders";
  }
  const ScopedTestDir dir;
  const std::string folder = dir.File("read-only");
  std::filesystem::create_directory(folder);
  ASSERT_EQ(::chmod(folder.c_str(), 0555), 0);
  const std::string path = folder + "/out.json";
  const std::string message =
      FormatErrorOf([&] { WriteFileAtomically(path, "{}"); });
  ::chmod(folder.c_str(), 0755);
  EXPECT_TRUE(Contains(message, path)) << message;
  EXPECT_TRUE(std::filesystem::is_empty(folder));
}

TEST(FileIoTest, FailedRenameRemovesTheTemporaryAndKeepsTheTarget) {
  // The target is a non-empty folder: the temporary is written, the rename
  // fails, and neither a temporary nor a changed target is left.
  const ScopedTestDir dir;
  const std::string target = dir.File("result");
  std::filesystem::create_directory(target);
  WriteFileAtomically(target + "/keep.txt", "kept");
  const std::string message =
      FormatErrorOf([&] { WriteFileAtomically(target, "new content"); });
  EXPECT_TRUE(Contains(message, target)) << message;
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"result"});
  EXPECT_EQ(ReadFileToString(target + "/keep.txt"), "kept");
}

TEST(AtomicDirectoryTest, CommitMovesTheWholeFolderIntoPlace) {
  const ScopedTestDir dir;
  const std::string target = dir.File("dataset");
  {
    AtomicDirectory out(target, "dataset", false, {});
    WriteFileAtomically(out.FilePath("a.json"), "{}");
    WriteFileAtomically(out.FilePath("b.csv"), "x");
    EXPECT_FALSE(std::filesystem::exists(target));  // nothing before Commit
    out.Commit();
  }
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"dataset"});
  EXPECT_EQ(ReadFileToString(target + "/a.json"), "{}");
  EXPECT_EQ(ReadFileToString(target + "/b.csv"), "x");
}

TEST(AtomicDirectoryTest, CommitReplacesAnOlderFolderOnlyThen) {
  const ScopedTestDir dir;
  const std::string target = dir.File("dataset");
  std::filesystem::create_directory(target);
  WriteFileAtomically(target + "/old.txt", "old");
  WriteFileAtomically(target + "/" + kOutputMarker, "omma output: dataset\n");
  {
    AtomicDirectory out(target, "dataset", /*replace_existing=*/true, {});
    WriteFileAtomically(out.FilePath("new.txt"), "new");
    EXPECT_EQ(ReadFileToString(target + "/old.txt"), "old");
    out.Commit();
  }
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"dataset"});
  EXPECT_FALSE(std::filesystem::exists(target + "/old.txt"));
  EXPECT_EQ(ReadFileToString(target + "/new.txt"), "new");
}

TEST(AtomicDirectoryTest, AFailedRunLeavesTheOldFolderAndNoTemporary) {
  const ScopedTestDir dir;
  const std::string target = dir.File("dataset");
  std::filesystem::create_directory(target);
  WriteFileAtomically(target + "/old.txt", "old");
  WriteFileAtomically(target + "/" + kOutputMarker, "omma output: dataset\n");
  try {
    AtomicDirectory out(target, "dataset", /*replace_existing=*/true, {});
    WriteFileAtomically(out.FilePath("half.txt"), "half");
    throw std::runtime_error("the run failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"dataset"});
  EXPECT_EQ(ReadFileToString(target + "/old.txt"), "old");
  EXPECT_FALSE(std::filesystem::exists(target + "/half.txt"));
}

TEST(AtomicDirectoryTest, ErrorsNameThePath) {
  const ScopedTestDir dir;
  const std::string orphan = dir.File("no-such-parent/dataset");
  EXPECT_TRUE(Contains(
      FormatErrorOf([&] { AtomicDirectory out(orphan, "dataset", false, {}); }),
      orphan));
  // A file in the way is not replaced.
  const std::string file = dir.File("dataset");
  WriteFileAtomically(file, "a file");
  const std::string message = FormatErrorOf([&] {
    AtomicDirectory out(file, "dataset", false, {});
    out.Commit();
  });
  EXPECT_TRUE(Contains(message, file)) << message;
  EXPECT_EQ(ReadFileToString(file), "a file");
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"dataset"});
}

TEST(FileIoTest, ReadErrorsNameThePath) {
  const ScopedTestDir dir;
  const std::string missing = dir.File("missing.json");
  EXPECT_TRUE(
      Contains(FormatErrorOf([&] { ReadFileToString(missing); }), missing));
  EXPECT_TRUE(Contains(FormatErrorOf([&] { ReadJsonFile(missing); }), missing));
  const std::string broken = dir.File("broken.json");
  WriteFileAtomically(broken, "{\n  \"a\": 1,\n  \"b\": ]\n}\n");
  const std::string message = FormatErrorOf([&] { ReadJsonFile(broken); });
  EXPECT_TRUE(Contains(message, broken + ": ")) << message;
  EXPECT_TRUE(Contains(message, "line 3")) << message;
}

TEST(FileIoTest, JsonFilesArePrettyPrintedAndRoundTrip) {
  const ScopedTestDir dir;
  const std::string path = dir.File("value.json");
  const nlohmann::json value = {
      {"format", "x"}, {"third", 1.0 / 3.0}, {"list", {1, 2, 3}}};
  WriteJsonFile(path, value);
  const std::string text = ReadFileToString(path);
  EXPECT_EQ(text, value.dump(2) + "\n");
  EXPECT_EQ(ReadJsonFile(path), value);
  EXPECT_EQ(ReadJsonFile(path)["third"].get<double>(), 1.0 / 3.0);
}

class JsonNodeTest : public ::testing::Test {
 protected:
  JsonNodeTest()
      : json_(nlohmann::json::parse(R"({
          "format": "omma.test", "version": 1,
          "name": "unit", "flag": true, "count": 3, "half": 0.5,
          "eyes": [{"fx": 1550.0}, {"fx": "big"}, {"fx": null}],
          "pair": [1.0, 2.0], "nested": {"deep": {"value": 7}}
        })")),
        root_(JsonNode::Root(json_, "t.json")) {}

  std::string ErrorOf(const std::function<void()>& f) {
    return FormatErrorOf(f);
  }

  nlohmann::json json_;
  JsonNode root_;
};

TEST_F(JsonNodeTest, ReadsValuesOfTheRightType) {
  EXPECT_EQ(root_.String("name"), "unit");
  EXPECT_TRUE(root_["flag"].Bool());
  EXPECT_EQ(root_["count"].Int(), 3);
  EXPECT_EQ(root_.Number("half"), 0.5);
  EXPECT_EQ(root_.Number("count"), 3.0);  // integers are numbers
  EXPECT_EQ(root_["eyes"].Size(), 3u);
  EXPECT_EQ(root_["eyes"][0].Number("fx"), 1550.0);
  EXPECT_EQ(root_["pair"].Numbers(2), (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(root_["nested"]["deep"]["value"].Int(), 7);
  EXPECT_EQ(root_["nested"]["deep"].path(), "nested.deep");
  EXPECT_EQ(root_["eyes"][2].path(), "eyes[2]");
  EXPECT_TRUE(root_.Has("name"));
  EXPECT_FALSE(root_.Has("nope"));
  EXPECT_FALSE(root_["name"].Has("x"));  // not an object: no keys
  EXPECT_NO_THROW(root_.CheckFormat("omma.test", 1));
  EXPECT_EQ(root_.IntIn("count", 1, 3), 3);
  EXPECT_EQ(root_.NumberAtLeast("half", 0.5), 0.5);
}

TEST_F(JsonNodeTest, ErrorsNameFileKeyPathAndExpectation) {
  const struct {
    std::function<void()> f;
    std::string expected;
  } cases[] = {
      {[&] { root_["missing"]; }, "t.json: missing: missing required key"},
      {[&] { root_["nested"]["deep"]["gone"]; },
       "t.json: nested.deep.gone: missing required key"},
      {[&] { root_["eyes"][1].Number("fx"); },
       "t.json: eyes[1].fx: expected a number, got string"},
      {[&] { root_["eyes"][2].Number("fx"); },
       "t.json: eyes[2].fx: expected a number, got null"},
      {[&] { root_["eyes"][3]; }, "t.json: eyes[3]: missing array element"},
      {[&] { root_["name"][0]; },
       "t.json: name: expected an array, got string"},
      {[&] { root_["name"]["x"]; },
       "t.json: name: expected an object, got string"},
      {[&] { root_["half"].Int(); },
       "t.json: half: expected an integer, got a fractional number"},
      {[&] { root_["name"].Bool(); }, "t.json: name: expected true or false"},
      {[&] { root_["count"].String(); },
       "t.json: count: expected a string, got number"},
      {[&] { root_["pair"].Numbers(3); },
       "t.json: pair: expected an array of 3 numbers"},
      {[&] { root_.IntIn("count", 4, 9); },
       "t.json: count: expected an integer in [4, 9], got 3"},
      {[&] { root_.IntAtLeast("count", 5); },
       "t.json: count: expected an integer >= 5, got 3"},
      {[&] { root_.NumberAbove("half", 0.5); },
       "t.json: half: expected a number > 0.5"},
      {[&] { root_.NumberAtLeast("half", 1.0); },
       "t.json: half: expected a number >= 1"},
      {[&] { root_.NumberIn("half", 1.0, 2.0); },
       "t.json: half: expected a number in [1, 2]"},
      {[&] { root_.CheckFormat("omma.other", 1); },
       "t.json: format: expected \"omma.other\", got \"omma.test\""},
      {[&] { root_.Fail("expected something"); },
       "t.json: (top level): expected something"},
      {[&] { root_["name"].Size(); }, "t.json: name: expected an array"},
  };
  for (const auto& c : cases) {
    const std::string message = ErrorOf(c.f);
    EXPECT_TRUE(Contains(message, c.expected))
        << "expected: " << c.expected << "\nmessage:  " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST_F(JsonNodeTest, VersionMustBeInRange) {
  json_["version"] = 3;
  EXPECT_TRUE(
      Contains(ErrorOf([&] { root_.CheckFormat("omma.test", 2); }),
               "t.json: version: expected an integer in [1, 2], got 3"));
  json_["version"] = 0;
  EXPECT_TRUE(Contains(ErrorOf([&] { root_.CheckFormat("omma.test", 2); }),
                       "t.json: version: "));
  json_.erase("version");
  EXPECT_TRUE(Contains(ErrorOf([&] { root_.CheckFormat("omma.test", 2); }),
                       "t.json: version: missing required key"));
}

TEST_F(JsonNodeTest, NonFiniteNumbersAreRejected) {
  // JSON text cannot hold them, but a document built in code can.
  json_["half"] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(Contains(ErrorOf([&] { root_.Number("half"); }),
                       "t.json: half: expected a finite number"));
  json_["half"] = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(Contains(ErrorOf([&] { root_.Number("half"); }),
                       "t.json: half: expected a finite number"));
}

}  // namespace
}  // namespace omma

namespace omma {
namespace {

TEST(JsonIntegerTest, IntegersOutsideThe32BitRangeAreRejected) {
  const nlohmann::json json = {{"rings", 4294967302LL}, {"small", -3}};
  const JsonNode root = JsonNode::Root(json, "unit.json");
  EXPECT_EQ(root["small"].Int(), -3);
  try {
    root["rings"].Int();
    FAIL() << "a 33-bit integer was read as an int";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("unit.json: rings"), std::string::npos)
        << e.what();
  }
}

TEST(AtomicDirectoryTest, AFolderOmmaDidNotWriteIsNeverReplaced) {
  const ScopedTestDir dir;
  const std::string target = dir.File("photos");
  std::filesystem::create_directory(target);
  WriteFileAtomically(target + "/mine.txt", "precious");
  const std::string message =
      FormatErrorOf([&] { AtomicDirectory out(target, "dataset", true, {}); });
  EXPECT_TRUE(Contains(message, target + ": exists and was not written by "
                                         "omma"))
      << message;
  EXPECT_EQ(ReadFileToString(target + "/mine.txt"), "precious");
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"photos"});
}

TEST(AtomicDirectoryTest, AnEarlierOutputIsReplacedOnlyWithForce) {
  const ScopedTestDir dir;
  const std::string target = dir.File("out");
  {
    AtomicDirectory out(target, "dataset", false, {});
    WriteFileAtomically(out.FilePath("a.txt"), "first");
    out.Commit();
  }
  EXPECT_TRUE(std::filesystem::exists(target + "/" + kOutputMarker));
  const std::string message =
      FormatErrorOf([&] { AtomicDirectory o(target, "dataset", false, {}); });
  EXPECT_TRUE(Contains(message, "--force")) << message;
  EXPECT_EQ(ReadFileToString(target + "/a.txt"), "first");
  {
    AtomicDirectory out(target + "/", "dataset", /*replace_existing=*/true, {});
    WriteFileAtomically(out.FilePath("a.txt"), "second");
    out.Commit();
  }
  EXPECT_EQ(ReadFileToString(target + "/a.txt"), "second");
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"out"});
}

TEST(AtomicDirectoryTest, ForceReplacesOnlyAnOutputOfTheSameKind) {
  const ScopedTestDir dir;
  const std::string target = dir.File("d");
  {
    AtomicDirectory out(target, "dataset", false, {});
    WriteFileAtomically(out.FilePath("manifest.json"), "{}");
    out.Commit();
  }
  EXPECT_EQ(OutputFolderKind(target), "dataset");
  // An inspection over a dataset: refused with or without --force.
  for (const bool force : {false, true}) {
    const std::string message = FormatErrorOf(
        [&] { AtomicDirectory out(target, "inspection", force, {}); });
    EXPECT_TRUE(Contains(message, target + ": exists and holds an omma "
                                           "dataset, not an omma inspection"))
        << message;
  }
  EXPECT_EQ(ReadFileToString(target + "/manifest.json"), "{}");
  // A marker of an earlier omma (no kind) is never replaced either.
  WriteFileAtomically(target + "/" + kOutputMarker, "written by omma\n");
  EXPECT_EQ(OutputFolderKind(target), "");
  EXPECT_TRUE(Contains(
      FormatErrorOf([&] { AtomicDirectory out(target, "dataset", true, {}); }),
      "unrecorded kind"));
  EXPECT_EQ(ReadFileToString(target + "/manifest.json"), "{}");
}

TEST(AtomicDirectoryTest, AFolderThatHoldsAnInputIsNeverReplaced) {
  const ScopedTestDir dir;
  const std::string target = dir.File("ins");
  {
    AtomicDirectory out(target, "inspection", false, {});
    out.Commit();
  }
  const std::string calibration = target + "/g.json";
  WriteFileAtomically(calibration, "{}");
  for (const bool force : {false, true}) {
    const std::string message = FormatErrorOf([&] {
      AtomicDirectory out(target, "inspection", force, {calibration});
    });
    EXPECT_TRUE(Contains(message, target + ": holds the input " + calibration))
        << message;
  }
  EXPECT_EQ(ReadFileToString(calibration), "{}");
}

TEST(OutputGuardTest, AnOutputMayNeitherBeNorHoldAnInput) {
  const ScopedTestDir dir;
  const std::string data = dir.File("d");
  std::filesystem::create_directory(data);
  const std::string input = data + "/observations.csv";
  WriteFileAtomically(input, "x");
  std::filesystem::create_symlink(data, dir.File("link"));
  // The same file by another spelling, through a link, or the folder that
  // holds it.
  for (const std::string& out :
       {input, data + "/./observations.csv", dir.File("link/observations.csv"),
        data, data + "/", dir.File("link"), dir.path()}) {
    const std::string message = FormatErrorOf([&] {
      CheckOutputAgainstInputs(out, {data, input});
    });
    EXPECT_TRUE(Contains(message, out + ": ")) << message;
  }
  // A new file beside the inputs is fine.
  EXPECT_NO_THROW(
      CheckOutputAgainstInputs(data + "/calib.json", {data, input}));
  EXPECT_NO_THROW(CheckOutputAgainstInputs(dir.File("e"), {data, input, ""}));
  EXPECT_EQ(ReadFileToString(input), "x");
}

TEST(OutputGuardTest, AnOutputFileNeedsAWritableFolder) {
  const ScopedTestDir dir;
  EXPECT_NO_THROW(CheckOutputFile(dir.File("new.json")));
  EXPECT_TRUE(Contains(
      FormatErrorOf([&] { CheckOutputFile(dir.File("no/such/x.json")); }),
      "does not exist"));
  EXPECT_TRUE(Contains(FormatErrorOf([&] { CheckOutputFile(dir.path()); }),
                       "is a folder"));
}

TEST(NumberRangeTest, AdmitsFiniteNumbersInRangeAndDescribesTheRange) {
  EXPECT_TRUE(NumberRange::Any().Contains(-1e300));
  EXPECT_FALSE(
      NumberRange::Any().Contains(std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(NumberRange::Any().Contains(std::nan("")));
  EXPECT_FALSE(NumberRange::Above(0.0).Contains(0.0));
  EXPECT_TRUE(NumberRange::AtLeast(0.0).Contains(0.0));
  EXPECT_TRUE(NumberRange::AboveAtMost(0.0, 1.0).Contains(1.0));
  EXPECT_FALSE(NumberRange::In(0.0, 1.0).Contains(1.5));
  EXPECT_EQ(NumberProblem(0.5, NumberRange::In(0.0, 1.0)), "");
  EXPECT_EQ(NumberProblem(2.0, NumberRange::AboveAtMost(0.0, 1.0)),
            "expected a number in (0, 1], got 2");
  EXPECT_EQ(NumberProblem(std::nan(""), NumberRange::Above(0.2)),
            "expected a number > 0.2, got nan");
  EXPECT_EQ(NumberRange::Any().Describe(), "a finite number");
  EXPECT_EQ(FormatNumber(0.2), "0.2");
  EXPECT_EQ(FormatNumber(1e300), "1e+300");
  EXPECT_EQ(IntegerProblem(3, 5, INT32_MAX), "expected an integer >= 5, got 3");
}

TEST(FileIoTest, IdRangesJoinRunsOfThreeOrMore) {
  EXPECT_EQ(IdRanges({}), "");
  EXPECT_EQ(IdRanges({7}), "7");
  EXPECT_EQ(IdRanges({9, 8, 1, 2, 3, 5, 3}), "1-3, 5, 8, 9");
  EXPECT_EQ(IdRanges({4, 5, 6, 7, 10, 11, 12}), "4-7, 10-12");
}

TEST(ParseJsonTest, ErrorsNameTheSourceAndTheKey) {
  const struct {
    std::string text;
    std::string expected;
  } cases[] = {
      {R"({"a": {"b": 1e400}})", "t.json: a.b: number out of range"},
      {R"({"a": [1, 2, 1e400]})", "t.json: a[2]: number out of range"},
      {R"({"a": 1, "a": 2})", "t.json: a: duplicate key"},
      {R"({"a": [1, }})", "t.json: a[1]: not valid JSON"},
      {"", "t.json: not valid JSON"},
      {std::string(100, '[') + std::string(100, ']'), "nested deeper than 64"},
  };
  for (const auto& c : cases) {
    const std::string message =
        FormatErrorOf([&] { ParseJson(c.text, "t.json"); });
    EXPECT_TRUE(Contains(message, c.expected))
        << "expected: " << c.expected << "\nmessage:  " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_FALSE(Contains(message, "[json.exception")) << message;
  }
  EXPECT_EQ(ParseJson(R"({"a": [1, {"b": 2}]})", "t.json")["a"][1]["b"], 2);
}

TEST(JsonNodeKeysTest, UnreadKeysAreErrorsUnlessTakenWhole) {
  const nlohmann::json json = nlohmann::json::parse(
      R"({"rings": 2, "ringz": 3, "solver": {"any": 1},
          "list": [{"x": 1, "y": 2}]})");
  const JsonNode root = JsonNode::Root(json, "c.json");
  root.IntIn("rings", 1, 20);
  root["solver"].Raw();
  root["list"][0].Number("x");
  const std::string message = FormatErrorOf([&] { root.CheckNoUnknownKeys(); });
  EXPECT_TRUE(Contains(message, "c.json: list[0].y: unknown key")) << message;
  root["list"][0].Number("y");
  const std::string typo = FormatErrorOf([&] { root.CheckNoUnknownKeys(); });
  EXPECT_TRUE(Contains(typo, "c.json: ringz: unknown key")) << typo;
  EXPECT_TRUE(Contains(typo, "rings")) << typo;  // what was read there
  root["ringz"].Int();
  EXPECT_NO_THROW(root.CheckNoUnknownKeys());
}

TEST(CheckAllFiniteTest, NamesTheKeyOfANonFiniteNumber) {
  const nlohmann::json good = {{"a", {1.0, 2.0}}, {"b", "text"}};
  EXPECT_NO_THROW(CheckAllFinite(good, "x.json"));
  const nlohmann::json bad = {{"a", {1.0, std::nan("")}}};
  EXPECT_TRUE(Contains(FormatErrorOf([&] { CheckAllFinite(bad, "x.json"); }),
                       "x.json: a[1]: a non-finite number"));
}

TEST(FileIoTest, NumberOrNullAndFileStem) {
  EXPECT_EQ(NumberOrNull(2.5), nlohmann::json(2.5));
  EXPECT_TRUE(NumberOrNull(std::nullopt).is_null());
  EXPECT_EQ(FileStem("a/b/calib-global.json"), "calib-global");
  EXPECT_EQ(FileStem("plain"), "plain");
}

// A key or text quoted from an input may hold control characters; the
// message stays one line (found by scripts/fuzz: a key with a newline).
TEST(FileIoTest, FormatErrorsStayOneLine) {
  const FormatError e("a.json: x\ny\t\x01: unknown key");
  EXPECT_STREQ(e.what(), "a.json: x\\ny\\t\\x01: unknown key");
  try {
    ParseJson("{\"a\\nb\": nul}", "k.json");
    ADD_FAILURE() << "expected a FormatError";
  } catch (const FormatError& error) {
    EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace omma
