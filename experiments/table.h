// SPDX-License-Identifier: GPL-3.0-or-later
// The tables of the experiments: one list of rows, written as a CSV file (for a script: every
// digit, one value a field) and as a Markdown table (for a reader: rounded, two values to a
// cell, words). A column is in both or in one of the two; a cell holds its CSV field and its
// Markdown text, the same text unless given apart.
//
// CSV: the headers of the CSV columns joined by ',', then a line a row; a field of a quoted
// column is written in double quotes (a quote in it doubled), the others as they are.
// Markdown: "| header | ... |", the alignment line ("|---|---:|"), then "| cell | ... |" a row;
// the text goes in as it is (markdown_escape for a '|' in it).
#pragma once

#include <cmath>
#include <concepts>
#include <string>
#include <utility>
#include <vector>

#include "common/format.h"

namespace workspan::experiments {

/// The Markdown cell of a value that is not there (a row that did not run, a NaN).
inline std::string dash() {
  return "–";
}

/// A fraction as a Markdown percentage: exactly 0 as "0" (so that a tiny fraction is not read as
/// none), one too small for `digits` decimals in scientific notation, a non-finite one as dash().
inline std::string percent(double f, int digits = 1) {
  if (!std::isfinite(f)) return dash();
  if (f == 0.0) return "0";
  if (std::abs(100.0 * f) < std::pow(10.0, -digits)) return format_sci(100.0 * f, 0) + " %";
  return format_percent(f, digits);
}

/// One column: its header in each output, "" where it is not in that output.
struct Column {
  std::string csv;       ///< CSV header; "" for a column of the Markdown table only
  std::string markdown;  ///< Markdown header; "" for a column of the CSV only
  bool right = false;    ///< Markdown: right-aligned ("---:")
  bool quoted = false;   ///< CSV: each field in double quotes
};

/// An integer type but bool and char (a count, an index, a seed).
template <class T>
concept Count = std::integral<T> && !std::same_as<T, bool> && !std::same_as<T, char>;

/// One cell: its CSV field and its Markdown text.
struct Cell {
  std::string csv;
  std::string markdown;
  /// false: no field at all in the CSV line, which then has one field fewer than the header
  /// (only tab_map's rows that did not run, which have always been written so)
  bool in_csv = true;

  /// The same text in both.
  Cell(std::string text) : csv(text), markdown(std::move(text)) {}
  Cell(const char* text) : Cell(std::string(text)) {}
  /// A text apiece.
  Cell(std::string csv_text, std::string markdown_text)
      : csv(std::move(csv_text)), markdown(std::move(markdown_text)) {}
  /// A number: in the CSV its shortest exact form (format_double), in Markdown `markdown_text`.
  Cell(double v, std::string markdown_text) : Cell(format_double(v), std::move(markdown_text)) {}
  /// A number in its shortest exact form in both (a cell of a CSV column, mostly).
  Cell(double v) : Cell(format_double(v)) {}
  /// A count, in decimal in both.
  template <Count T>
  Cell(T n) : Cell(std::to_string(n)) {}
};

/// Columns and rows: #rows by columns.size() cells.
struct Table {
  std::vector<Column> columns;
  std::vector<std::vector<Cell>> rows{};
};

/// Append one row of columns.size() cells (std::logic_error otherwise).
void add_row(Table& t, std::vector<Cell> row);

/// The CSV text: the header line of the CSV columns, then one line per row.
std::string csv_text(const Table& t);

/// The Markdown table: the header line of the Markdown columns, the alignment line, then one
/// line per row.
std::string markdown_text(const Table& t);

/// `text` with a backslash before each '|', for a Markdown cell.
std::string markdown_escape(const std::string& text);

}  // namespace workspan::experiments
