#include "model/observations.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "model/file_io.h"
#include "tests/model/test_dir.h"

namespace omma {
namespace {

// Written with 6 decimals: at most 5e-7 px off, far below corner noise.
constexpr double kPixelTolerance = 1e-6;
constexpr const char* kHeader = "exposure,eye,grid_row,grid_col,x_px,y_px";

std::vector<Observation> RandomObservations(int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> exposure(0, 199);
  std::uniform_int_distribution<int> eye(1, 127);
  std::uniform_int_distribution<int> row(0, 15);
  std::uniform_int_distribution<int> col(0, 22);
  std::uniform_real_distribution<double> pixel(-2.0, 384.0);
  // Distinct (exposure, eye, corner): a file holds each once.
  std::set<std::tuple<int, int, int, int>> keys;
  std::vector<Observation> observations;
  while (static_cast<int>(observations.size()) < count) {
    Observation o;
    o.exposure = exposure(rng);
    o.eye = eye(rng);
    o.grid_row = row(rng);
    o.grid_col = col(rng);
    o.pixel = {pixel(rng), pixel(rng)};
    if (keys.insert({o.exposure, o.eye, o.grid_row, o.grid_col}).second) {
      observations.push_back(o);
    }
  }
  return observations;
}

void ExpectSameObservations(const std::vector<Observation>& expected,
                            const std::vector<Observation>& actual) {
  ASSERT_EQ(actual.size(), expected.size());
  double worst = 0.0;
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(actual[i].exposure, expected[i].exposure) << "row " << i;
    EXPECT_EQ(actual[i].eye, expected[i].eye) << "row " << i;
    EXPECT_EQ(actual[i].grid_row, expected[i].grid_row) << "row " << i;
    EXPECT_EQ(actual[i].grid_col, expected[i].grid_col) << "row " << i;
    worst = std::max(
        worst, (actual[i].pixel - expected[i].pixel).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, kPixelTolerance);
}

TEST(ObservationsTest, FileRoundTrip) {
  const ScopedTestDir dir;
  const std::string path = dir.File("observations.csv");
  std::vector<Observation> observations = RandomObservations(5000, 41);
  std::sort(observations.begin(), observations.end(), ObservationLess);
  WriteObservations(path, observations);
  ExpectSameObservations(observations, ReadObservations(path));
  const std::string text = ReadFileToString(path);
  EXPECT_EQ(text.substr(0, text.find('\n')), kHeader);
  EXPECT_EQ(dir.Entries(), std::vector<std::string>{"observations.csv"});
}

// A volume like the paper's 200 exposures: parsed whole and right. No
// timing is asserted.
TEST(ObservationsTest, LargeFileRoundTrip) {
  std::vector<Observation> observations = RandomObservations(200000, 42);
  std::sort(observations.begin(), observations.end(), ObservationLess);
  const std::string csv = ObservationsToCsv(observations);
  ExpectSameObservations(observations, ParseObservations(csv, "big.csv"));
}

TEST(ObservationsTest, WritesSixDecimals) {
  Observation o;
  o.exposure = 3;
  o.eye = 127;
  o.grid_row = 2;
  o.grid_col = 15;
  o.pixel = {12.3456789, -0.5};
  EXPECT_EQ(ObservationsToCsv({o}),
            std::string(kHeader) + "\n3,127,2,15,12.345679,-0.500000\n");
}

// observations.h: "Rows are written sorted by (exposure, eye, grid_row,
// grid_col)".
TEST(ObservationsTest, RowsAreWrittenSorted) {
  const ScopedTestDir dir;
  const std::string path = dir.File("observations.csv");
  const std::vector<Observation> unsorted = RandomObservations(100, 43);
  ASSERT_FALSE(
      std::is_sorted(unsorted.begin(), unsorted.end(), ObservationLess));
  WriteObservations(path, unsorted);
  const std::vector<Observation> back = ReadObservations(path);
  EXPECT_TRUE(std::is_sorted(back.begin(), back.end(), ObservationLess));
}

TEST(ObservationsTest, OrderIsExposureEyeRowCol) {
  Observation a;
  Observation b;
  a.exposure = 1;
  b.exposure = 2;
  a.eye = 100;
  b.eye = 1;
  EXPECT_TRUE(ObservationLess(a, b));
  EXPECT_FALSE(ObservationLess(b, a));
  b = a;
  b.grid_col = 1;
  a.grid_row = 0;
  EXPECT_TRUE(ObservationLess(a, b));
  EXPECT_FALSE(ObservationLess(a, a));
}

TEST(ObservationsTest, AcceptsCrlfBlankLinesAndHeaderOnly) {
  const std::string crlf =
      std::string(kHeader) + "\r\n0,1,2,3,4.5,6.25\r\n\r\n7,8,9,10,11,12\r\n";
  const std::vector<Observation> rows = ParseObservations(crlf, "crlf.csv");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].grid_col, 3);
  EXPECT_EQ(rows[0].pixel, Eigen::Vector2d(4.5, 6.25));
  EXPECT_EQ(rows[1].exposure, 7);
  EXPECT_EQ(rows[1].pixel, Eigen::Vector2d(11.0, 12.0));
  EXPECT_TRUE(ParseObservations(std::string(kHeader) + "\n", "h.csv").empty());
  EXPECT_TRUE(ParseObservations(kHeader, "h.csv").empty());
  // No trailing newline on the last row.
  EXPECT_EQ(
      ParseObservations(std::string(kHeader) + "\n0,1,2,3,4,5", "n.csv").size(),
      1u);
}

// Parses `text` as "obs.csv" and returns the error message ("" and a test
// failure when it parses).
std::string ParseError(const std::string& text) {
  try {
    ParseObservations(text, "obs.csv");
  } catch (const FormatError& e) {
    return e.what();
  }
  ADD_FAILURE() << "parsed: " << text;
  return "";
}

TEST(ObservationsTest, ParseErrorsNameTheFileAndLine) {
  const std::string header = std::string(kHeader) + "\n";
  const std::string good = "0,1,2,3,4.5,6.5\n";
  const struct {
    std::string text;
    std::string expected;
  } cases[] = {
      {"exposure,eye,row,col,x,y\n" + good, "obs.csv: line 1: "},
      {"", "obs.csv: line 1: "},
      {header + good + "0,1,2,3,4.5\n", "obs.csv: line 3: "},
      {header + good + "0,1,2,3,4.5,6.5,7\n", "obs.csv: line 3: "},
      {header + "0,1,2,3,abc,6.5\n", "obs.csv: line 2: column x_px"},
      {header + "0,1,2,3,4.5,\n", "obs.csv: line 2: column y_px"},
      {header + "0,-4,2,3,4.5,6.5\n", "obs.csv: line 2: column eye"},
      {header + "-1,4,2,3,4.5,6.5\n", "obs.csv: line 2: column exposure"},
      {header + "0,4,2,-3,4.5,6.5\n", "obs.csv: line 2: column grid_col"},
      {header + "0,4,2,3,nan,6.5\n", "obs.csv: line 2: column x_px"},
      {header + "0,4,2,3,4.5,inf\n", "obs.csv: line 2: column y_px"},
      {header + "0,1.5,2,3,4.5,6.5\n",
       "obs.csv: line 2: column eye: expected a non-negative integer, got "
       "\"1.5\""},
      {header + "0,1,2,3,1e300,6.5\n",
       "obs.csv: line 2: column x_px: expected a number in [-1000000, "
       "1000000], got 1e+300"},
      {header + good + "1,1,2,3,4,5\n" + good,
       "obs.csv: line 4: exposure 0, eye 1, grid corner (2, 3) repeats line "
       "2"},
      {header + "0,99999999999,2,3,4.5,6.5\n", "obs.csv: line 2: column eye"},
      {header + good + "\n" + "x,1,2,3,4,5\n", "obs.csv: line 4: "},
  };
  for (const auto& c : cases) {
    const std::string message = ParseError(c.text);
    EXPECT_TRUE(Contains(message, c.expected))
        << "text: " << c.text << "\nmessage: " << message;
  }
}

TEST(ObservationsTest, ReadErrorsNameThePath) {
  const ScopedTestDir dir;
  const std::string missing = dir.File("missing.csv");
  try {
    ReadObservations(missing);
    FAIL() << "read a missing file";
  } catch (const FormatError& e) {
    EXPECT_TRUE(Contains(e.what(), missing)) << e.what();
  }
  const std::string bad = dir.File("bad.csv");
  WriteFileAtomically(bad, std::string(kHeader) + "\n0,1,2,3\n");
  try {
    ReadObservations(bad);
    FAIL() << "read a bad file";
  } catch (const FormatError& e) {
    EXPECT_TRUE(Contains(e.what(), bad + ": line 2: ")) << e.what();
  }
}

}  // namespace
}  // namespace omma
