#include "core/csv.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include "core/error.h"
#include "core/io.h"

namespace sagitta {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> SplitCells(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      cells.push_back(Trim(line.substr(start)));
      break;
    }
    cells.push_back(Trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
  return cells;
}

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

bool IsMissingToken(std::string_view cell) {
  return cell.empty() || cell == "NaN" || cell == "nan" || cell == "NAN";
}

// Parses a complete decimal number; false on any trailing garbage or a non-finite value.
bool ParseDouble(std::string_view cell, double* value) {
  if (!cell.empty() && cell.front() == '+') cell.remove_prefix(1);
  const char* end = cell.data() + cell.size();
  auto [ptr, ec] = std::from_chars(cell.data(), end, *value);
  return ec == std::errc() && ptr == end && std::isfinite(*value);
}

}  // namespace

TimeSeries ParseTimeSeriesCsv(const std::string& text, const std::string& source,
                              const CsvReadOptions& options) {
  std::vector<std::string_view> lines;
  {
    std::string_view all(text);
    std::size_t start = 0;
    while (start < all.size()) {
      std::size_t nl = all.find('\n', start);
      if (nl == std::string_view::npos) nl = all.size();
      lines.push_back(all.substr(start, nl - start));
      start = nl + 1;
    }
    while (!lines.empty() && Trim(lines.back()).empty()) lines.pop_back();
  }
  if (lines.empty()) throw InputError(Cat(source, ": empty file, expected a CSV header line"));
  if (text.find('"') != std::string::npos) {
    throw InputError(Cat(source, ": quoted CSV cells are not supported"));
  }

  const std::vector<std::string_view> header = SplitCells(lines[0]);
  std::set<std::string_view> seen;
  int time_col = -1, frame_col = -1;
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (header[c].empty()) throw InputError(Cat(source, ":1: column ", c + 1, " has an empty name"));
    if (!seen.insert(header[c]).second) {
      throw InputError(Cat(source, ":1: duplicate column '", header[c], "'"));
    }
    if (header[c] == "time_s") time_col = static_cast<int>(c);
    if (header[c] == "frame") frame_col = static_cast<int>(c);
  }
  if (time_col < 0) throw InputError(Cat(source, ":1: missing required column 'time_s'"));
  if (options.require_frame && (frame_col != 0 || time_col != 1)) {
    throw InputError(Cat(source, ":1: header must start with 'frame,time_s'"));
  }
  for (const std::string& req : options.required_columns) {
    if (!seen.count(req)) throw InputError(Cat(source, ":1: missing required column '", req, "'"));
  }
  const std::size_t nrows = lines.size() - 1;
  if (nrows < options.min_rows) {
    throw InputError(Cat(source, ": ", nrows, " data rows, need at least ", options.min_rows));
  }

  std::vector<bool> is_text(header.size(), false);
  for (std::size_t c = 0; c < header.size(); ++c) {
    for (const std::string& suf : options.text_suffixes) {
      if (EndsWith(header[c], suf)) is_text[c] = true;
    }
  }
  std::vector<std::vector<double>> num(header.size());
  std::vector<std::vector<std::string>> txt(header.size());
  std::vector<long long> frames;
  std::vector<double> times;
  const double nan = std::numeric_limits<double>::quiet_NaN();

  for (std::size_t r = 0; r < nrows; ++r) {
    const std::size_t line_no = r + 2;
    const std::vector<std::string_view> cells = SplitCells(lines[r + 1]);
    if (cells.size() != header.size()) {
      throw InputError(Cat(source, ":", line_no, ": ", cells.size(), " cells, header has ",
                           header.size()));
    }
    for (std::size_t c = 0; c < header.size(); ++c) {
      const std::string_view cell = cells[c];
      if (is_text[c]) {
        txt[c].emplace_back(cell);
        continue;
      }
      double v = nan;
      if (IsMissingToken(cell)) {
        if (!options.allow_missing || static_cast<int>(c) == time_col ||
            static_cast<int>(c) == frame_col) {
          throw InputError(Cat(source, ":", line_no, ": column '", header[c],
                               "': missing value"));
        }
      } else if (!ParseDouble(cell, &v)) {
        throw InputError(Cat(source, ":", line_no, ": column '", header[c], "': '", cell,
                             "' is not a finite number"));
      }
      if (static_cast<int>(c) == time_col) {
        if (!times.empty() && !(v > times.back())) {
          throw InputError(Cat(source, ":", line_no, ": column 'time_s': ", cell,
                               " is not greater than the previous time ", times.back()));
        }
        times.push_back(v);
      } else if (static_cast<int>(c) == frame_col) {
        if (v != std::floor(v) || std::fabs(v) > 1e15) {
          throw InputError(Cat(source, ":", line_no, ": column 'frame': '", cell,
                               "' is not an integer"));
        }
        frames.push_back(static_cast<long long>(v));
      } else {
        num[c].push_back(v);
      }
    }
  }

  TimeSeries ts(std::move(times), std::move(frames));
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (static_cast<int>(c) == time_col || static_cast<int>(c) == frame_col) continue;
    if (is_text[c]) {
      ts.AddTextColumn(std::string(header[c]), std::move(txt[c]));
    } else {
      ts.AddColumn(std::string(header[c]), std::move(num[c]));
    }
  }
  return ts;
}

TimeSeries ReadTimeSeriesCsv(const std::filesystem::path& path, const CsvReadOptions& options) {
  return ParseTimeSeriesCsv(ReadTextFile(path), path.string(), options);
}

std::string FormatTimeSeriesCsv(const TimeSeries& ts, const CsvWriteOptions& options) {
  const std::vector<std::string> names = ts.ColumnNames();
  std::string out;
  if (ts.has_frame()) out += "frame,";
  out += "time_s";
  for (const std::string& n : names) out += "," + n;
  out += "\n";
  char buf[64];
  auto num = [&](double v) {
    if (std::isnan(v)) return;
    SAGITTA_CHECK(std::isfinite(v), "non-finite value written to CSV");
    std::snprintf(buf, sizeof buf, "%.*g", options.significant_digits, v == 0.0 ? 0.0 : v);
    out += buf;
  };
  for (std::size_t r = 0; r < ts.rows(); ++r) {
    if (ts.has_frame()) out += std::to_string(ts.frame()[r]) + ",";
    num(ts.time_s()[r]);
    for (const std::string& n : names) {
      out += ",";
      if (ts.IsText(n)) {
        out += ts.TextColumn(n)[r];
      } else {
        num(ts.Column(n)[r]);
      }
    }
    out += "\n";
  }
  return out;
}

void WriteTimeSeriesCsv(const std::filesystem::path& path, const TimeSeries& ts,
                        const CsvWriteOptions& options) {
  AtomicWriteFile(path, FormatTimeSeriesCsv(ts, options));
}

}  // namespace sagitta
