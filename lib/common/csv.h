// SPDX-License-Identifier: GPL-3.0-or-later
// CSV tables of numbers, the project's plain exchange format (docs/file-formats.md).
//
// Format: the first line that is not a comment names the columns; every further line holds
// one number per column, separated by commas. Lines starting with '#' are comments and blank
// lines are skipped. Every value must be a finite number. Values are written in the shortest
// form that reads back to the same double, so a write/read round trip is exact.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "common/format.h"  // format_double: the shortest exact form, as CSV files hold it

namespace workspan {

/// Most columns a CSV header may name (a limit against runaway input).
inline constexpr std::size_t kMaxCsvColumns = 10000;

/// A table read from a CSV file.
struct CsvTable {
  std::vector<std::string> columns;  ///< column names in file order
  Eigen::MatrixXd values;            ///< #rows by #columns

  /// Index of column `name`, or -1 when there is none.
  int column(std::string_view name) const;
  /// The named columns side by side: #rows by names.size(). Asserts that they exist.
  Eigen::MatrixXd select(const std::vector<std::string>& names) const;
};

/// Read `path`. Each name in `required` must be a column (in any order), or an InputError
/// names the missing column. Parse errors name the file, line and column. A table with no
/// data row is an error. Limits (common/input.h): a regular file of at most 1 GiB, lines of
/// at most 1 MiB, at most kMaxCsvColumns columns.
CsvTable read_csv(const std::filesystem::path& path, const std::vector<std::string>& required = {});

/// Write `values` (#rows by columns.size()) under the header `columns`. Writes `path`
/// directly: wrap in an OutputTransaction or write_atomically for all-or-nothing output.
void write_csv(const std::filesystem::path& path, const std::vector<std::string>& columns,
               const Eigen::Ref<const Eigen::MatrixXd>& values);

/// Positions from a CSV point file: the columns x,y,z (in any order, others ignored).
/// @return #P by 3 positions (metres)
Eigen::MatrixX3d read_csv_points(const std::filesystem::path& path);

/// Write #P by 3 positions as a CSV point file with the header x,y,z.
void write_csv_points(const std::filesystem::path& path,
                      const Eigen::Ref<const Eigen::MatrixX3d>& P);

/// Parse a whole field as a finite double (surrounding blanks allowed). Returns false on
/// anything else: empty, trailing characters, nan, inf, out of range.
bool parse_finite_double(std::string_view field, double& out);

/// Why parse_finite_double refuses `field`, for a message: "underflows ..." (a decimal number
/// nearer 0 than a double holds, such as 1e-99999), "is beyond the range of a double ..." (such
/// as 1e99999), else "is not a finite number".
std::string number_fault(std::string_view field);

/// Whether `field` is a decimal number past a double's range (one of number_fault's first two
/// cases).
bool past_double_range(std::string_view field);

}  // namespace workspan
