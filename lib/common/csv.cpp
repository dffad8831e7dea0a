// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/csv.h"

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unordered_set>

#include "common/error.h"
#include "common/input.h"
#include "common/output.h"

namespace workspan {

namespace {

std::string_view trim(std::string_view s) {
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

// The fields of `line` into `fields` (reused from line to line: no allocation per row).
void split_fields(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

bool is_skipped(std::string_view line) {
  const std::string_view t = trim(line);
  return t.empty() || t.front() == '#';
}

}  // namespace

int CsvTable::column(std::string_view name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return static_cast<int>(i);
  }
  return -1;
}

Eigen::MatrixXd CsvTable::select(const std::vector<std::string>& names) const {
  Eigen::MatrixXd out(values.rows(), static_cast<Eigen::Index>(names.size()));
  for (std::size_t j = 0; j < names.size(); ++j) {
    const int c = column(names[j]);
    assert(c >= 0 && "CsvTable::select: column missing; read_csv's `required` checks this");
    out.col(static_cast<Eigen::Index>(j)) = values.col(c);
  }
  return out;
}

bool parse_finite_double(std::string_view field, double& out) {
  field = trim(field);
  if (field.empty()) return false;
  // from_chars rejects a leading '+'; one is dropped, but a sign after it ('+-1') stays an error
  if (field.front() == '+') {
    field.remove_prefix(1);
    if (field.empty() || field.front() == '-' || field.front() == '+') return false;
  }
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, out);
  return ec == std::errc() && ptr == end && std::isfinite(out);
}

bool past_double_range(std::string_view field) {
  field = trim(field);
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  double v = 0.0;
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, v);
  return ec == std::errc::result_out_of_range && ptr == end;
}

std::string number_fault(std::string_view field) {
  if (past_double_range(field)) {
    // A decimal number past a double's range: strtod says which way (0 or a subnormal when it
    // underflows, infinity when it overflows).
    const std::string text(trim(field));
    const double rounded = std::strtod(text.c_str(), nullptr);
    if (std::fabs(rounded) < 1.0) {
      return "underflows (it is nearer 0 than the smallest double, 4.9e-324: write 0 if 0 is "
             "meant)";
    }
    return "is beyond the range of a double (about +-1.8e308)";
  }
  return "is not a finite number";
}

CsvTable read_csv(const std::filesystem::path& path, const std::vector<std::string>& required) {
  const std::string text = read_input_file(path, "CSV file");
  const std::string where = path.string();
  CsvTable table;
  std::vector<double> data;
  std::unordered_set<std::string_view> names;
  std::vector<std::string_view> fields;
  std::size_t line_number = 0;
  bool have_header = false;
  // A UTF-8 byte order mark (spreadsheet programs write one) is not part of the first name.
  const std::size_t first = std::string_view(text).substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  for (std::size_t pos = first; pos < text.size();) {
    const std::size_t newline = text.find('\n', pos);
    const std::size_t stop = newline == std::string::npos ? text.size() : newline;
    const std::string_view line(text.data() + pos, stop - pos);
    pos = stop + 1;
    ++line_number;
    if (line.size() > kMaxLineBytes) {
      throw InputError(where + ":" + std::to_string(line_number) + ": the line has " +
                       std::to_string(line.size()) + " bytes, more than the limit of " +
                       std::to_string(kMaxLineBytes) + "; is this a CSV file of numbers?");
    }
    if (is_skipped(line)) continue;
    if (!have_header) {
      const std::size_t commas =
          static_cast<std::size_t>(std::count(line.begin(), line.end(), ','));
      if (commas + 1 > kMaxCsvColumns) {
        throw InputError(where + ":" + std::to_string(line_number) + ": the header names " +
                         std::to_string(commas + 1) + " columns, more than the limit of " +
                         std::to_string(kMaxCsvColumns) + "; keep the columns you need");
      }
    }
    split_fields(line, fields);
    if (!have_header) {
      for (std::size_t i = 0; i < fields.size(); ++i) {
        if (fields[i].empty()) {
          throw InputError(where + ":" + std::to_string(line_number) + ": column " +
                           std::to_string(i + 1) + " of the header has no name; name every column");
        }
        // A NUL in a name was carried into every CSV written from the file (a NUL in a value
        // is refused as no number).
        if (const std::size_t nul = fields[i].find('\0'); nul != std::string_view::npos) {
          throw InputError(where + ":" + std::to_string(line_number) + ": column " +
                           std::to_string(i + 1) +
                           " of the header holds a NUL byte; remove it from the name");
        }
        if (!names.insert(fields[i]).second) {
          throw InputError(where + ":" + std::to_string(line_number) + ": column '" +
                           std::string(fields[i]) +
                           "' is named twice in the header; give each column its own name");
        }
        table.columns.emplace_back(fields[i]);
      }
      for (const std::string& name : required) {
        if (table.column(name) < 0) {
          std::string have;
          for (const std::string& c : table.columns) have += (have.empty() ? "" : ",") + c;
          throw InputError(where + ":" + std::to_string(line_number) + ": no column '" + name +
                           "' in the header (" + have + "); the header must name it");
        }
      }
      have_header = true;
      // At most one row per remaining line, and a row of k numbers takes at least 2k bytes:
      // reserve once (capped at 512 MB, untouched until used) instead of growing and copying.
      const std::size_t rest = text.size() - std::min(pos, text.size());
      const auto lines_left =
          static_cast<std::size_t>(
              std::count(text.end() - static_cast<std::ptrdiff_t>(rest), text.end(), '\n')) +
          1;
      const std::size_t cols = table.columns.size();
      const std::size_t rows_bound = std::min(lines_left, rest / (2 * cols) + 1);
      data.reserve(std::min(rows_bound * cols, std::size_t{1} << 26));
      continue;
    }
    if (fields.size() != table.columns.size()) {
      throw InputError(where + ":" + std::to_string(line_number) + ": " +
                       std::to_string(fields.size()) + " fields where the header names " +
                       std::to_string(table.columns.size()) +
                       "; every row needs one value per column");
    }
    for (std::size_t i = 0; i < fields.size(); ++i) {
      double v = 0.0;
      if (!parse_finite_double(fields[i], v)) {
        throw InputError(where + ":" + std::to_string(line_number) + ":" + std::to_string(i + 1) +
                         ": '" + std::string(fields[i]) + "' in column '" + table.columns[i] +
                         "' " + number_fault(fields[i]) + "; fix or remove the row");
      }
      data.push_back(v);
    }
  }
  if (!have_header) {
    throw InputError("'" + where +
                     "' is empty; a CSV file needs a header line such as x,y,z and data rows");
  }
  const auto cols = static_cast<Eigen::Index>(table.columns.size());
  const auto rows = static_cast<Eigen::Index>(data.size()) / cols;
  if (rows == 0) {
    throw InputError("'" + where + "' has a header but no data rows; add at least one row");
  }
  table.values =
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          data.data(), rows, cols);
  return table;
}

void write_csv(const std::filesystem::path& path, const std::vector<std::string>& columns,
               const Eigen::Ref<const Eigen::MatrixXd>& values) {
  assert(values.cols() == static_cast<Eigen::Index>(columns.size()));
  ChunkedWriter w(path);
  std::string& text = w.text;
  for (std::size_t j = 0; j < columns.size(); ++j) text += (j ? "," : "") + columns[j];
  text += '\n';
  // Each number straight into the text, the shortest form format_double writes, without a
  // string per number (most of them are longer than the small-string buffer).
  for (Eigen::Index i = 0; i < values.rows(); ++i) {
    for (Eigen::Index j = 0; j < values.cols(); ++j) {
      if (j) text += ',';
      append_double(text, values(i, j));
    }
    text += '\n';
    w.row_done();
  }
  w.finish();
}

Eigen::MatrixX3d read_csv_points(const std::filesystem::path& path) {
  return read_csv(path, {"x", "y", "z"}).select({"x", "y", "z"});
}

void write_csv_points(const std::filesystem::path& path,
                      const Eigen::Ref<const Eigen::MatrixX3d>& P) {
  write_csv(path, {"x", "y", "z"}, P);
}

}  // namespace workspan
