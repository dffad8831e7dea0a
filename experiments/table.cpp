// SPDX-License-Identifier: GPL-3.0-or-later
#include "experiments/table.h"

#include <stdexcept>
#include <string>

namespace workspan::experiments {

void add_row(Table& t, std::vector<Cell> row) {
  // A row of another length would be read past its end when the table is written.
  if (row.size() != t.columns.size()) {
    throw std::logic_error("table row of " + std::to_string(row.size()) + " cells for " +
                           std::to_string(t.columns.size()) + " columns");
  }
  t.rows.push_back(std::move(row));
}

namespace {

/// `s` in double quotes, each quote in it doubled.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string csv_text(const Table& t) {
  std::string out, separator;
  for (const Column& c : t.columns) {
    if (c.csv.empty()) continue;
    out += separator + c.csv;
    separator = ",";
  }
  out += '\n';
  for (const std::vector<Cell>& row : t.rows) {
    separator.clear();
    for (std::size_t j = 0; j < t.columns.size(); ++j) {
      const Column& c = t.columns[j];
      if (c.csv.empty() || !row[j].in_csv) continue;
      out += separator + (c.quoted ? quoted(row[j].csv) : row[j].csv);
      separator = ",";
    }
    out += '\n';
  }
  return out;
}

std::string markdown_text(const Table& t) {
  std::string header = "|", align = "|";
  for (const Column& c : t.columns) {
    if (c.markdown.empty()) continue;
    header += " " + c.markdown + " |";
    align += c.right ? "---:|" : "---|";
  }
  std::string out = header + "\n" + align + "\n";
  for (const std::vector<Cell>& row : t.rows) {
    out += "|";
    for (std::size_t j = 0; j < t.columns.size(); ++j)
      if (!t.columns[j].markdown.empty()) out += " " + row[j].markdown + " |";
    out += '\n';
  }
  return out;
}

std::string markdown_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace workspan::experiments
