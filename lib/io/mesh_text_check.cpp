// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/mesh_text_check.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/csv.h"
#include "common/error.h"

namespace workspan {

namespace {

struct Token {
  std::string text;
  std::size_t column;  // 1-based
};

std::vector<Token> tokens(const std::string& line) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i >= line.size() || line[i] == '#') break;
    const std::size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    out.push_back({line.substr(start, i - start), start + 1});
  }
  return out;
}

[[noreturn]] void fail(const std::filesystem::path& path, std::size_t line, std::size_t column,
                       const std::string& what) {
  throw InputError(path.string() + ":" + std::to_string(line) + ":" + std::to_string(column) +
                   ": " + what);
}

bool parse_index(const std::string& s, long long& out) {
  double v = 0;
  if (!parse_finite_double(s, v) || v != static_cast<double>(static_cast<long long>(v)))
    return false;
  out = static_cast<long long>(v);
  return true;
}

void check_off(const std::filesystem::path& path, std::ifstream& in) {
  std::string line;
  std::size_t number = 0;
  std::vector<Token> pending;  // tokens of the current line still to read
  std::size_t pending_line = 0;
  // Reads the next token (across lines, skipping comments); false at the end of the file.
  const auto next = [&](Token& t) {
    while (pending.empty()) {
      if (!std::getline(in, line)) return false;
      ++number;
      pending = tokens(line);
      pending_line = number;
      std::reverse(pending.begin(), pending.end());
    }
    t = pending.back();
    pending.pop_back();
    return true;
  };
  Token t;
  if (!next(t)) return;
  if (t.text != "OFF") return;  // COFF, NOFF, binary OFF ...: left to assimp
  long long counts[3] = {0, 0, 0};
  for (long long& c : counts) {
    if (!next(t)) fail(path, number, 1, "the file ends before the vertex, face and edge counts");
    if (!parse_index(t.text, c) || c < 0) {
      fail(path, pending_line, t.column,
           "'" + t.text + "' is not a count; write three whole numbers after OFF");
    }
  }
  pending.clear();
  for (long long v = 0; v < counts[0]; ++v) {
    for (int k = 0; k < 3; ++k) {
      if (!next(t))
        fail(path, number, 1,
             "the file ends after " + std::to_string(v) + " of " + std::to_string(counts[0]) +
                 " vertices");
      double x = 0;
      if (!parse_finite_double(t.text, x))
        fail(path, pending_line, t.column,
             "'" + t.text + "' is not a finite number (vertex " + std::to_string(v + 1) + ")");
    }
    pending.clear();  // a colour may follow the coordinates
  }
  for (long long f = 0; f < counts[1]; ++f) {
    long long n = 0;
    if (!next(t))
      fail(path, number, 1,
           "the file ends after " + std::to_string(f) + " of " + std::to_string(counts[1]) +
               " faces");
    if (!parse_index(t.text, n) || n < 3)
      fail(path, pending_line, t.column,
           "'" + t.text + "' is not a face's vertex count (3 or more)");
    for (long long k = 0; k < n; ++k) {
      long long index = 0;
      if (!next(t)) fail(path, number, 1, "the file ends inside face " + std::to_string(f + 1));
      if (!parse_index(t.text, index) || index < 0 || index >= counts[0]) {
        fail(path, pending_line, t.column,
             "face index '" + t.text + "' is not a vertex (0 to " + std::to_string(counts[0] - 1) +
                 ")");
      }
    }
    pending.clear();  // colours may follow the indices on a face's line
  }
}

void check_obj(const std::filesystem::path& path, std::ifstream& in) {
  std::string line;
  std::size_t number = 0;
  long long vertices = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::vector<Token> t = tokens(line);
    if (t.empty()) continue;
    if (t[0].text == "v") {
      if (t.size() < 4) fail(path, number, t[0].column, "a vertex needs three coordinates");
      for (std::size_t k = 1; k < 4; ++k) {
        double x = 0;
        if (!parse_finite_double(t[k].text, x))
          fail(path, number, t[k].column, "'" + t[k].text + "' is not a finite number");
      }
      ++vertices;
    } else if (t[0].text == "f") {
      if (t.size() < 4) fail(path, number, t[0].column, "a face needs at least three vertices");
      for (std::size_t k = 1; k < t.size(); ++k) {
        const std::string index_text = t[k].text.substr(0, t[k].text.find('/'));
        long long index = 0;
        // OBJ counts from 1; negative indices count back from the latest vertex.
        if (!parse_index(index_text, index) || index == 0 || index > vertices ||
            -index > vertices) {
          fail(path, number, t[k].column,
               "face index '" + index_text + "' is not one of the " + std::to_string(vertices) +
                   " vertices defined so far");
        }
      }
    }
  }
}

}  // namespace

void locate_text_mesh_error(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return;
  const std::string ext = path.extension().string();
  if (ext == ".off" || ext == ".OFF") check_off(path, in);
  if (ext == ".obj" || ext == ".OBJ") check_obj(path, in);
}

}  // namespace workspan
