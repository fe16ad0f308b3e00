#include "measure/correspondences.h"

#include <charconv>
#include <climits>
#include <sstream>

#include "model/file_io.h"
#include "model/observations.h"

namespace omma {
namespace {

[[noreturn]] void FailAt(const std::string& source, int line,
                         const std::string& what) {
  throw FormatError(source + ": line " + std::to_string(line) + ": " + what);
}

}  // namespace

std::map<int, std::vector<PointView>> ParseCorrespondences(
    const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const bool has_sigma = line == "point,eye,x_px,y_px,sigma_px";
  if (line != "point,eye,x_px,y_px" && !has_sigma) {
    FailAt(source, 1,
           "expected the header point,eye,x_px,y_px[,sigma_px], got \"" +
               line.substr(0, 80) + "\"");
  }
  const char* names[5] = {"point", "eye", "x_px", "y_px", "sigma_px"};
  const size_t columns = has_sigma ? 5 : 4;
  const NumberRange pixel =
      NumberRange::In(-kMaxPixelCoordinate, kMaxPixelCoordinate);
  const NumberRange sigma = NumberRange::AboveAtMost(0.0, 1000.0);
  std::map<int, std::vector<PointView>> points;
  std::map<std::pair<int, int>, int> seen;  // (point, eye) -> line
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::istringstream row(line);
    std::string field;
    while (std::getline(row, field, ',')) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.push_back("");
    if (fields.size() != columns) {
      FailAt(source, line_number,
             "expected " + std::to_string(columns) + " columns (" +
                 (has_sigma ? "point,eye,x_px,y_px,sigma_px"
                            : "point,eye,x_px,y_px") +
                 "), got " + std::to_string(fields.size()));
    }
    double values[5] = {0, 0, 0, 0, kDefaultCorrespondenceSigmaPx};
    for (size_t k = 0; k < columns; ++k) {
      const std::string& f = fields[k];
      const char* end = f.data() + f.size();
      std::string problem;
      if (k < 2) {
        int value = 0;
        const auto result = std::from_chars(f.data(), end, value);
        if (result.ec != std::errc() || result.ptr != end) {
          problem = "expected an integer, got \"" + f.substr(0, 40) + "\"";
        } else {
          problem = IntegerProblem(value, k == 0 ? 0 : 1, INT_MAX);
        }
        values[k] = value;
      } else {
        const auto result = std::from_chars(f.data(), end, values[k]);
        if (result.ec != std::errc() || result.ptr != end) {
          problem = "expected a number, got \"" + f.substr(0, 40) + "\"";
        } else {
          problem = NumberProblem(values[k], k < 4 ? pixel : sigma);
        }
      }
      if (!problem.empty()) {
        FailAt(source, line_number,
               std::string("column ") + names[k] + ": " + problem);
      }
    }
    const int point = static_cast<int>(values[0]);
    const int eye = static_cast<int>(values[1]);
    const auto [it, inserted] =
        seen.emplace(std::pair{point, eye}, line_number);
    if (!inserted) {
      FailAt(source, line_number,
             "point " + std::to_string(point) + ": eye " + std::to_string(eye) +
                 " repeats line " + std::to_string(it->second) +
                 " (one view per eye and point)");
    }
    points[point].push_back({eye, {values[2], values[3]}, values[4]});
  }
  return points;
}

std::map<int, std::vector<PointView>> ReadCorrespondences(
    const std::string& path) {
  return ParseCorrespondences(ReadFileToString(path), path);
}

}  // namespace omma
