#include "model/observations.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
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

namespace {

// Column `column` of a row, [p, field_end), into `o`; the problem, or ""
// when the field is good.
std::string ParseField(int column, const char* p, const char* field_end,
                       Observation& o) {
  int* integers[4] = {&o.exposure, &o.eye, &o.grid_row, &o.grid_col};
  double* reals[2] = {&o.pixel.x(), &o.pixel.y()};
  const auto quoted = [&] {
    return "\"" + std::string(p, field_end).substr(0, 40) + "\"";
  };
  if (column < 4) {
    const std::from_chars_result result =
        std::from_chars(p, field_end, *integers[column]);
    if (result.ec == std::errc::result_out_of_range) {
      return "expected a non-negative 32-bit integer, got " + quoted();
    }
    if (result.ec != std::errc() || result.ptr != field_end ||
        *integers[column] < 0) {
      return "expected a non-negative integer, got " + quoted();
    }
    return "";
  }
  const std::from_chars_result result =
      std::from_chars(p, field_end, *reals[column - 4]);
  if (result.ec != std::errc() || result.ptr != field_end) {
    return "expected a number, got " + quoted();
  }
  return NumberProblem(
      *reals[column - 4],
      NumberRange::In(-kMaxPixelCoordinate, kMaxPixelCoordinate));
}

// One non-blank row [p, row_end) of line `line`.
Observation ParseRow(const char* p, const char* row_end,
                     const std::string& source_name, size_t line) {
  Observation o;
  for (int column = 0; column < 6; ++column) {
    // The field: up to the next comma (or the end of the row).
    const void* comma = std::memchr(p, ',', static_cast<size_t>(row_end - p));
    const char* field_end = comma ? static_cast<const char*>(comma) : row_end;
    if (column < 5 && comma == nullptr) {
      FailAt(source_name, line,
             "expected 6 comma-separated columns (" + std::string(kHeader) +
                 "), got " + std::to_string(column + 1));
    }
    if (column == 5 && comma != nullptr) {
      FailAt(source_name, line,
             "expected 6 comma-separated columns (" + std::string(kHeader) +
                 "), got more");
    }
    const std::string problem = ParseField(column, p, field_end, o);
    if (!problem.empty()) {
      FailAt(source_name, line,
             std::string("column ") + kColumns[column] + ": " + problem);
    }
    p = field_end + (column < 5 ? 1 : 0);
  }
  return o;
}

// One observation per (exposure, eye, corner): a repeated row would count
// twice in every fit. `lines[i]` is observation i's line.
void RequireNoRepeats(const std::vector<Observation>& observations,
                      const std::vector<size_t>& lines,
                      const std::string& source_name) {
  std::vector<size_t> order(observations.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return ObservationLess(observations[a], observations[b]);
  });
  for (size_t k = 1; k < order.size(); ++k) {
    const Observation& a = observations[order[k - 1]];
    const Observation& b = observations[order[k]];
    if (!ObservationLess(a, b)) {
      FailAt(source_name, lines[order[k]],
             "exposure " + std::to_string(b.exposure) + ", eye " +
                 std::to_string(b.eye) + ", grid corner (" +
                 std::to_string(b.grid_row) + ", " +
                 std::to_string(b.grid_col) + ") repeats line " +
                 std::to_string(lines[order[k - 1]]) +
                 " (one observation per corner, eye and exposure)");
    }
  }
}

}  // namespace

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
  std::vector<size_t> lines;  // the line of each observation
  observations.reserve(static_cast<size_t>(end - cursor) / 36 + 1);
  lines.reserve(observations.capacity());
  for (size_t line = 2; cursor < end; ++line) {
    const char* stop = line_end(cursor);
    const char* row_end = stop;
    if (row_end > cursor && row_end[-1] == '\r') --row_end;
    if (row_end != cursor) {  // not a blank line
      observations.push_back(ParseRow(cursor, row_end, source_name, line));
      lines.push_back(line);
    }
    cursor = stop == end ? end : stop + 1;
  }
  RequireNoRepeats(observations, lines, source_name);
  return observations;
}

}  // namespace omma
