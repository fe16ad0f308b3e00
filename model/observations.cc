#include "model/observations.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <tuple>

#include "model/file_io.h"

namespace omma {
namespace {

constexpr const char* kHeader = "exposure,eye,grid_row,grid_col,x_px,y_px";
constexpr const char* kColumns[6] = {"exposure", "eye",  "grid_row",
                                     "grid_col", "x_px", "y_px"};

[[noreturn]] void FailAt(const std::string& source, size_t line,
                         const std::string& what) {
  throw FormatError(source + ": line " + std::to_string(line) + ": " + what);
}

}  // namespace

bool ObservationLess(const Observation& a, const Observation& b) {
  return std::tie(a.exposure, a.eye, a.grid_row, a.grid_col) <
         std::tie(b.exposure, b.eye, b.grid_row, b.grid_col);
}

std::string ObservationsToCsv(const std::vector<Observation>& unsorted) {
  std::vector<Observation> observations = unsorted;
  std::stable_sort(observations.begin(), observations.end(), ObservationLess);
  std::string out = std::string(kHeader) + "\n";
  out.reserve(out.size() + observations.size() * 40);
  char line[128];
  for (const Observation& o : observations) {
    const int n =
        std::snprintf(line, sizeof(line), "%d,%d,%d,%d,%.6f,%.6f\n", o.exposure,
                      o.eye, o.grid_row, o.grid_col, o.pixel.x(), o.pixel.y());
    out.append(line, static_cast<size_t>(n));
  }
  return out;
}

void WriteObservations(const std::string& path,
                       const std::vector<Observation>& observations) {
  WriteFileAtomically(path, ObservationsToCsv(observations));
}

std::vector<Observation> ReadObservations(const std::string& path) {
  return ParseObservations(ReadFileToString(path), path);
}

std::vector<Observation> ParseObservations(const std::string& text,
                                           const std::string& source_name) {
  const char* cursor = text.data();
  const char* const end = text.data() + text.size();
  const auto line_end = [&](const char* from) {
    const void* nl = std::memchr(from, '\n', static_cast<size_t>(end - from));
    return nl ? static_cast<const char*>(nl) : end;
  };
  const char* header_end = line_end(cursor);
  std::string header(cursor, header_end);
  if (!header.empty() && header.back() == '\r') header.pop_back();
  if (header != kHeader) {
    FailAt(source_name, 1,
           std::string("expected the header \"") + kHeader + "\", got \"" +
               header.substr(0, 80) + "\"");
  }
  cursor = header_end == end ? end : header_end + 1;

  std::vector<Observation> observations;
  observations.reserve(static_cast<size_t>(end - cursor) / 36 + 1);
  size_t line = 1;
  while (cursor < end) {
    ++line;
    const char* stop = line_end(cursor);
    const char* row_end = stop;
    if (row_end > cursor && row_end[-1] == '\r') --row_end;
    if (row_end == cursor) {  // blank line
      cursor = stop == end ? end : stop + 1;
      continue;
    }
    Observation o;
    int* integers[4] = {&o.exposure, &o.eye, &o.grid_row, &o.grid_col};
    double* reals[2] = {&o.pixel.x(), &o.pixel.y()};
    const char* p = cursor;
    for (int column = 0; column < 6; ++column) {
      std::from_chars_result result;
      if (column < 4) {
        result = std::from_chars(p, row_end, *integers[column]);
      } else {
        result = std::from_chars(p, row_end, *reals[column - 4]);
      }
      if (result.ec != std::errc() || (column < 4 && *integers[column] < 0) ||
          (column >= 4 && !std::isfinite(*reals[column - 4]))) {
        FailAt(source_name, line,
               std::string("column ") + kColumns[column] + ": expected " +
                   (column < 4 ? "a non-negative integer" : "a finite number"));
      }
      p = result.ptr;
      const char expected = column < 5 ? ',' : '\0';
      if (column < 5) {
        if (p >= row_end || *p != expected) {
          FailAt(source_name, line,
                 std::string("expected 6 comma-separated columns (") + kHeader +
                     ")");
        }
        ++p;
      } else if (p != row_end) {
        FailAt(source_name, line, "unexpected text after column y_px");
      }
    }
    observations.push_back(o);
    cursor = stop == end ? end : stop + 1;
  }
  return observations;
}

}  // namespace omma
