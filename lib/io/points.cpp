// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/points.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <istream>
#include <limits>
#include <streambuf>
#include <string>
#include <string_view>
#include <vector>

#include "common/csv.h"
#include "common/error.h"
#include "common/input.h"
#include "common/output.h"
#include "io/mesh_check.h"

namespace workspan {

namespace fs = std::filesystem;

namespace {

std::string lower_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string read_whole_file(const fs::path& path) {
  return read_input_file(path, "point file");
}

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/// Blank-separated tokens of one line.
std::vector<std::string_view> split_blanks(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

/// Walks a text buffer line by line, counting lines from 1.
class LineReader {
 public:
  explicit LineReader(std::string_view text, std::size_t start = 0) : text_(text), pos_(start) {}
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = text_.find('\n', pos_);
    const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
    line = text_.substr(pos_, stop - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = stop + 1;
    ++number_;
    return true;
  }
  std::size_t number() const { return number_; }
  std::size_t position() const { return pos_; }
  void set_number(std::size_t n) { number_ = n; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t number_ = 0;
};

bool is_comment_or_blank(std::string_view line) {
  std::size_t i = 0;
  while (i < line.size() && is_blank(line[i])) ++i;
  return i == line.size() || line[i] == '#';
}

void check_finite_rows(const fs::path& path, const PointSet& s) {
  // No row of a matrix without columns is taken: its data pointer is null, and Eigen's row()
  // offsets it (undefined behaviour; UBSan, tests/fuzz/crashes/ply_points/).
  const bool extras = s.extra.cols() > 0;
  for (Eigen::Index i = 0; i < s.positions.rows(); ++i) {
    if (!s.positions.row(i).allFinite() || (extras && !s.extra.row(i).allFinite())) {
      throw InputError("'" + path.string() + "': point " + std::to_string(i + 1) +
                       " has a NaN or infinite value; remove or fix that point");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// CSV

PointSet read_csv_point_set(const fs::path& path) {
  const CsvTable table = read_csv(path, {"x", "y", "z"});
  PointSet s;
  s.positions = table.select({"x", "y", "z"});
  for (const std::string& c : table.columns) {
    if (c != "x" && c != "y" && c != "z") s.extra_names.push_back(c);
  }
  s.extra = table.select(s.extra_names);
  return s;
}

void write_csv_point_set(const fs::path& path, const PointSet& s) {
  std::vector<std::string> names;
  std::vector<int> source;  // -1..-3: x,y,z; >= 0: extra column
  const int t = s.extra_column("t");
  if (t >= 0) {
    names.push_back("t");
    source.push_back(t);
  }
  for (int k = 0; k < 3; ++k) {
    names.push_back(std::string(1, "xyz"[k]));
    source.push_back(-1 - k);
  }
  for (std::size_t j = 0; j < s.extra_names.size(); ++j) {
    if (static_cast<int>(j) == t) continue;
    names.push_back(s.extra_names[j]);
    source.push_back(static_cast<int>(j));
  }
  Eigen::MatrixXd values(s.positions.rows(), static_cast<Eigen::Index>(names.size()));
  for (std::size_t c = 0; c < source.size(); ++c) {
    const auto col = static_cast<Eigen::Index>(c);
    if (source[c] < 0) {
      values.col(col) = s.positions.col(-1 - source[c]);
    } else {
      values.col(col) = s.extra.col(source[c]);
    }
  }
  write_csv(path, names, values);
}

// ---------------------------------------------------------------------------------------------
// XYZ

PointSet read_xyz_point_set(const fs::path& path) {
  const std::string text = read_whole_file(path);
  const std::string where = path.string();
  std::vector<double> data;
  LineReader lines(text);
  std::string_view line;
  while (lines.next(line)) {
    if (line.size() > kMaxLineBytes) {
      throw InputError(where + ":" + std::to_string(lines.number()) + ": the line has " +
                       std::to_string(line.size()) + " bytes, more than the limit of " +
                       std::to_string(kMaxLineBytes) + "; is this an .xyz file?");
    }
    if (is_comment_or_blank(line)) continue;
    const auto tokens = split_blanks(line);
    if (tokens.size() != 3) {
      throw InputError(where + ":" + std::to_string(lines.number()) + ": " +
                       std::to_string(tokens.size()) +
                       " fields where an .xyz file has 3 (x y z); use a .csv file for more "
                       "columns");
    }
    for (std::size_t k = 0; k < 3; ++k) {
      double v = 0.0;
      if (!parse_finite_double(tokens[k], v)) {
        throw InputError(where + ":" + std::to_string(lines.number()) + ":" +
                         std::to_string(k + 1) + ": '" + std::string(tokens[k]) + "' (" + "xyz"[k] +
                         ") " + number_fault(tokens[k]) + "; fix or remove the line");
      }
      data.push_back(v);
    }
  }
  if (data.empty()) {
    throw InputError("'" + where + "' has no points; an .xyz file needs lines of x y z");
  }
  PointSet s;
  s.positions = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(
      data.data(), static_cast<Eigen::Index>(data.size() / 3), 3);
  s.extra.resize(s.positions.rows(), 0);
  return s;
}

void write_xyz_point_set(const fs::path& path, const PointSet& s) {
  ChunkedWriter w(path);
  std::string& text = w.text;
  for (Eigen::Index i = 0; i < s.positions.rows(); ++i) {
    text += format_double(s.positions(i, 0)) + ' ' + format_double(s.positions(i, 1)) + ' ' +
            format_double(s.positions(i, 2)) + '\n';
    w.row_done();
  }
  w.finish();
}

// ---------------------------------------------------------------------------------------------
// PLY

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool ply_type_from_name(std::string_view name, PlyType& type) {
  static const std::pair<std::string_view, PlyType> names[] = {
      {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
      {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
      {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
      {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
      {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
      {"float64", PlyType::Float64}};
  for (const auto& [n, t] : names) {
    if (n == name) {
      type = t;
      return true;
    }
  }
  return false;
}

std::size_t ply_type_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8:
      return 1;
    case PlyType::Int16:
    case PlyType::UInt16:
      return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 8;
}

const char* ply_type_name(PlyType t) {
  static const char* const names[] = {"char", "uchar", "short", "ushort",
                                      "int",  "uint",  "float", "double"};
  return names[static_cast<int>(t)];
}

/// An element count as CGAL's reader can take it: CGAL reads it with `>> std::size_t`, which
/// stops at a point or an exponent ("1e2" is 1 to it, 100 to a number parser) and wraps a minus
/// sign around, so only digits are a count both readers agree on.
bool parse_ply_count(std::string_view token, std::size_t& count) {
  if (token.empty()) return false;
  std::size_t value = 0;
  for (const char c : token) {
    if (c < '0' || c > '9') return false;
    value = value * 10 + static_cast<std::size_t>(c - '0');
    if (value > 1000000000000000) return false;  // 1e15: no file holds that many
  }
  count = value;
  return true;
}

struct PlyProperty {
  std::string name;
  std::size_t line = 0;  ///< of the header, for errors
  bool is_list = false;
  PlyType count_type = PlyType::UInt8;  ///< lists only
  PlyType value_type = PlyType::Float32;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
  std::size_t line = 0;  ///< of the header, for errors
};

enum class PlyFormat { Ascii, BinaryLittle, BinaryBig };

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;  ///< byte offset of the first byte after end_header
  std::size_t body_line = 0;    ///< number of the last header line (ascii bodies count on)
};

PlyHeader parse_ply_header(const fs::path& path, std::string_view text) {
  const std::string where = path.string();
  const auto fail = [&](std::size_t line, const std::string& what) {
    throw InputError(where + ":" + std::to_string(line) + ": " + what);
  };
  if (text.empty()) {
    throw InputError("'" + where + "' is empty; a .ply file starts with a 'ply' header");
  }
  LineReader lines(text);
  std::string_view line;
  lines.next(line);
  if (line != "ply") fail(1, "not a PLY file (the first line must be 'ply')");
  PlyHeader h;
  bool have_format = false;
  bool ended = false;
  while (lines.next(line)) {
    const auto tok = split_blanks(line);
    if (tok.empty() && lines.number() == 2) {
      fail(2, "the second line must be the format line ('format ascii 1.0')");
    }
    if (tok.empty()) continue;
    const std::size_t n = lines.number();
    // CGAL's reader takes line 2 as the format line whatever its first word, and skips a format
    // line further down: a format line elsewhere would have the two readers read different
    // formats.
    if (n == 2 && tok[0] != "format") {
      fail(n, "the second line must be the format line ('format ascii 1.0')");
    }
    if (tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "end_header") {
      ended = true;
      break;
    }
    if (tok[0] == "format") {
      // Readers differ on which of two format lines counts (CGAL's took the other one, and read
      // binary list counts as text: a std::length_error found by fuzzing), so only one may be.
      if (have_format) fail(n, "a second format line; a PLY header has exactly one");
      if (tok.size() != 3) fail(n, "the format line needs a format and a version");
      if (tok[1] == "ascii") {
        h.format = PlyFormat::Ascii;
      } else if (tok[1] == "binary_little_endian") {
        h.format = PlyFormat::BinaryLittle;
      } else if (tok[1] == "binary_big_endian") {
        h.format = PlyFormat::BinaryBig;
      } else {
        fail(n, "unknown PLY format '" + std::string(tok[1]) +
                    "'; use ascii, binary_little_endian or binary_big_endian");
      }
      // 1.0 is the only version of PLY there is; a file claiming another is not one this
      // parser knows the rules of.
      if (tok[2] != "1.0") {
        fail(n, "PLY version '" + std::string(tok[2]) +
                    "' is not supported; the format line reads 'format " + std::string(tok[1]) +
                    " 1.0'");
      }
      have_format = true;
    } else if (tok[0] == "element") {
      std::size_t count = 0;
      if (tok.size() != 3 || !parse_ply_count(tok[2], count)) {
        fail(n, "an element line needs a name and a count in digits (no sign, point or exponent)");
      }
      for (const PlyElement& seen : h.elements) {
        if (seen.name == tok[1]) {
          fail(n,
               "element '" + seen.name + "' is declared twice; a PLY file holds each element once");
        }
      }
      h.elements.push_back({std::string(tok[1]), count, {}, n});
    } else if (tok[0] == "property") {
      if (h.elements.empty()) fail(n, "a property comes before any element");
      PlyProperty p;
      p.line = n;
      if (tok.size() == 5 && tok[1] == "list") {
        p.is_list = true;
        if (!ply_type_from_name(tok[2], p.count_type) || !ply_type_from_name(tok[3], p.value_type))
          fail(n, "unknown type in list property '" + std::string(tok[4]) + "'");
        if (p.count_type == PlyType::Float32 || p.count_type == PlyType::Float64) {
          fail(n, "list property '" + std::string(tok[4]) + "' has a count of type '" +
                      std::string(tok[2]) + "'; a list count must be an integer type (uchar, int)");
        }
        p.name = std::string(tok[4]);
      } else if (tok.size() == 3) {
        if (!ply_type_from_name(tok[1], p.value_type))
          fail(n, "unknown type '" + std::string(tok[1]) + "' of property '" + std::string(tok[2]) +
                      "'");
        p.name = std::string(tok[2]);
      } else {
        fail(n, "a property line reads 'property TYPE NAME' or 'property list CTYPE TYPE NAME'");
      }
      for (const PlyProperty& seen : h.elements.back().properties) {
        if (seen.name == p.name) {
          fail(n, "property '" + p.name + "' of element '" + h.elements.back().name +
                      "' is declared twice; give each property its own name");
        }
      }
      h.elements.back().properties.push_back(p);
    } else {
      fail(n, "unknown header keyword '" + std::string(tok[0]) + "'");
    }
  }
  if (!ended) {
    throw InputError("'" + where +
                     "': the PLY header has no end_header line; the file is "
                     "truncated or not a PLY file");
  }
  if (!have_format) fail(lines.number(), "the PLY header has no format line");
  h.body_offset = std::min(lines.position(), text.size());
  h.body_line = lines.number();
  // An instance takes the sizes of its values in a binary file (a list at least its count) and a
  // byte or more in an ascii one, so a count the rest of the file cannot hold is refused before
  // any reader loops over it. An element without properties takes no bytes, but a count of it
  // larger than the file is no less wrong (fuzzing: 'element f 177777777777' without properties
  // kept the binary point reader looping on nothing, tests/fuzz/crashes/ply_points/).
  const std::size_t body = text.size() - h.body_offset;
  std::size_t taken = 0;
  for (const PlyElement& el : h.elements) {
    std::size_t each = el.properties.empty() ? 0 : 1;
    if (h.format != PlyFormat::Ascii && !el.properties.empty()) {
      each = 0;
      for (const PlyProperty& p : el.properties)
        each += ply_type_size(p.is_list ? p.count_type : p.value_type);
    }
    const std::size_t left = body - taken;
    if (each == 0 ? el.count > body : el.count > left / each) {
      throw InputError(
          "'" + where + "': element '" + el.name + "' declares " + std::to_string(el.count) +
          (each == 0 ? " instances (it has no properties) but the file has " +
                           std::to_string(body) + " bytes after the header"
                     : " instances of at least " + std::to_string(each) +
                           (each == 1 ? " byte" : " bytes") + " but " + std::to_string(left) +
                           " bytes are left for it after the header") +
          "; the count is wrong or the file is truncated");
    }
    taken += el.count * each;
  }
  return h;
}

/// Reads binary PLY values from a buffer with bounds checks.
class BinaryCursor {
 public:
  BinaryCursor(const fs::path& path, std::string_view data, std::size_t pos, bool big_endian)
      : path_(path),
        data_(data),
        pos_(pos),
        swap_(big_endian != (std::endian::native == std::endian::big)) {}

  double read(PlyType t, const std::string& element, std::size_t index,
              const std::string& property) {
    const std::size_t size = ply_type_size(t);
    if (pos_ + size > data_.size()) {
      throw InputError("'" + path_.string() + "': the file ends at byte " +
                       std::to_string(data_.size()) + " inside " + element + " " +
                       std::to_string(index + 1) + " (property '" + property +
                       "'); the binary PLY file is truncated");
    }
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, size);
    pos_ += size;
    if (swap_) std::reverse(b, b + size);
    switch (t) {
      case PlyType::Int8:
        return static_cast<double>(static_cast<std::int8_t>(b[0]));
      case PlyType::UInt8:
        return static_cast<double>(b[0]);
      case PlyType::Int16:
        return as<std::int16_t>(b);
      case PlyType::UInt16:
        return as<std::uint16_t>(b);
      case PlyType::Int32:
        return as<std::int32_t>(b);
      case PlyType::UInt32:
        return as<std::uint32_t>(b);
      case PlyType::Float32:
        return as<float>(b);
      case PlyType::Float64:
        return as<double>(b);
    }
    return 0.0;
  }
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return data_.size() - pos_; }

 private:
  template <typename T>
  static double as(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof v);
    return static_cast<double>(v);
  }
  const fs::path& path_;
  std::string_view data_;
  std::size_t pos_;
  bool swap_;
};

/// A stream buffer over a string_view, so that one istream reads tokens in place.
class ViewBuf : public std::streambuf {
 public:
  void reset(std::string_view s) {
    char* p = const_cast<char*>(s.data());  // read only: nothing is ever put back or written
    setg(p, p, p + s.size());
  }
};

/// Whether `token` is one value of type `t` as CGAL's PLY reader, which read meshes before,
/// took it: each ascii value with `std::istream >>` (char and uchar through short and unsigned
/// short), straight from the stream. `>>` stops where a number ends, so "0.1-0.1" is two doubles
/// and "1.0" an int and a double to it: a token `>>` reads whole and without failing is one
/// value. Values must also fit their type (CGAL cast a char's short down) and unsigned ones may
/// not be negative (`>>` wraps "-1" around). The value comes back in `value`, a float rounded
/// to float as CGAL rounded it.
bool read_ply_ascii_value(std::istream& in, ViewBuf& buf, std::string_view token, PlyType t,
                          double& value) {
  buf.reset(token);
  in.clear();
  const bool is_unsigned = t == PlyType::UInt8 || t == PlyType::UInt16 || t == PlyType::UInt32;
  if (is_unsigned && token.front() == '-') return false;
  bool fits = true;
  const auto get = [&](auto v, double lo, double hi) {
    in >> v;
    value = static_cast<double>(v);
    fits = value >= lo && value <= hi;
  };
  switch (t) {
    case PlyType::Int8:
      get(short{}, -128, 127);
      break;
    case PlyType::UInt8:
      get(static_cast<unsigned short>(0), 0, 255);
      break;
    case PlyType::Int16:
      get(std::int16_t{}, -32768, 32767);
      break;
    case PlyType::UInt16:
      get(std::uint16_t{}, 0, 65535);
      break;
    case PlyType::Int32:
      get(std::int32_t{}, -2147483648.0, 2147483647.0);
      break;
    case PlyType::UInt32:
      get(std::uint32_t{}, 0, 4294967295.0);
      break;
    case PlyType::Float32:
      get(float{}, -std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity());
      break;
    case PlyType::Float64:
      get(double{}, -std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity());
      break;
  }
  return !in.fail() && in.peek() == std::char_traits<char>::eof() && fits;
}

/// The range of values of an integer type `t` (a float type: every finite double).
void ply_integer_range(PlyType t, double& lo, double& hi) {
  lo = 0;
  hi = std::numeric_limits<double>::max();
  switch (t) {
    case PlyType::Int8:
      lo = -128, hi = 127;
      break;
    case PlyType::UInt8:
      hi = 255;
      break;
    case PlyType::Int16:
      lo = -32768, hi = 32767;
      break;
    case PlyType::UInt16:
      hi = 65535;
      break;
    case PlyType::Int32:
      lo = -2147483648.0, hi = 2147483647.0;
      break;
    case PlyType::UInt32:
      hi = 4294967295.0;
      break;
    case PlyType::Float32:
    case PlyType::Float64:
      lo = -hi;
      break;
  }
}

/// Reads `token` as a value of type `t` the way read_point_file reads an ascii body, into
/// `value`: an integer type takes a whole number in digits (a sign allowed; no point, no
/// exponent) within its range; float any finite number that rounds to a finite float (below
/// 2^128 - 2^103 in magnitude), double any finite double. The value is the number as written (a
/// float property keeps every digit, as before), not rounded to the type. Returns "" when the token
/// is such a value, else what it is instead, for a message.
std::string read_ply_points_value(std::string_view token, PlyType t, double& value) {
  if (t == PlyType::Float32 || t == PlyType::Float64) {
    if (!parse_finite_double(token, value)) return number_fault(token);
    // The largest magnitude that rounds to FLT_MAX and not to infinity (round to nearest even:
    // FLT_MAX + half its last place, itself, rounds up).
    constexpr double kFloatLimit = 0x1.ffffffp127;
    if (t == PlyType::Float32 && !(std::fabs(value) < kFloatLimit))
      return "is beyond the range of its type float (about +-3.4e38)";
    return "";
  }
  double lo = 0, hi = 0;
  ply_integer_range(t, lo, hi);
  const auto type = [&] {
    return std::string(ply_type_name(t)) + " (" + format_double(lo) + " to " + format_double(hi) +
           ")";
  };
  std::string_view digits = token;
  bool negative = false;
  if (!digits.empty() && (digits.front() == '+' || digits.front() == '-')) {
    negative = digits.front() == '-';
    digits.remove_prefix(1);
  }
  bool whole = !digits.empty();
  double magnitude = 0;
  for (const char c : digits) {
    if (c < '0' || c > '9') {
      whole = false;
      break;
    }
    if (magnitude < 1e15) magnitude = magnitude * 10 + (c - '0');  // exact below 2^53
  }
  if (!whole) {
    return "is not a whole number in digits (no point or exponent), as its type " + type() +
           " needs";
  }
  value = negative ? 0.0 - magnitude : magnitude;  // "-0" is 0
  if (value < lo || value > hi) return "is beyond the range of its type " + type();
  return "";
}

/// How an ascii body's values are read.
///   Points: a number its property's type holds (read_ply_points_value), kept as written (a
///     float property keeps every digit written).
///   Mesh: the rule of CGAL's PLY reader, which read meshes before (read_ply_ascii_value): each
///     value one token of the property's type, a float property rounded to float, so that every
///     mesh reads as it did.
enum class PlyRule { Points, Mesh };

/// Where a value of the body is: the line and the column (the value's field on its line, from
/// 1, as every PLY error here counts) of an ascii body, or the byte offset of a binary one.
struct PlyPlace {
  std::size_t line = 0;
  std::size_t column = 0;
  std::size_t byte = 0;
};

/// "<file>:<line>:<column>: " (ascii) or "'<file>': byte <b> (<element> <i>, property '<p>'): "
/// (binary), for an error about the value at `at` of instance `i` (from 0) of `el`.
std::string ply_place(const fs::path& path, const PlyHeader& h, const PlyPlace& at,
                      const PlyElement& el, std::size_t i, const PlyProperty& prop) {
  if (h.format == PlyFormat::Ascii)
    return path.string() + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) + ": ";
  return "'" + path.string() + "': byte " + std::to_string(at.byte) + " (" + el.name + " " +
         std::to_string(i + 1) + ", " + (prop.is_list ? "list '" : "property '") + prop.name +
         "'): ";
}

/// The one walk over a PLY body, for points and meshes: the instances of every element in file
/// order, and in each its properties, every value read and handed to `visit`:
///   visit.instance(e, i)              before the values of instance i of element e,
///   visit.list(e, i, p, length, at)   before the values of list property p (`at`: its length),
///   visit.value(e, i, p, v, at)       for each scalar value and each value of a list (not the
///                                     lengths), with its place for an error message.
/// An ascii body holds one instance a line (blank lines skipped), exactly the values its
/// properties need; a list length is a whole number >= 0 that the rest of its line (ascii) or of
/// the file (binary) can hold, so that no reader resizes a list past the file (CGAL's threw
/// std::length_error on a negative int16 length and asked for 16 GB on one of 4e9;
/// tests/fuzz/crashes/ply_mesh/). An element without properties takes no line and no byte.
/// Nothing may follow the last element but blanks and line ends (ascii) or nothing at all
/// (binary): data past the header's counts means a wrong count, and was once dropped unread.
/// Throws InputError naming the line and field (ascii) or the byte (binary).
template <class Visitor>
void walk_ply_body(const fs::path& path, std::string_view text, const PlyHeader& h, PlyRule rule,
                   Visitor& visit) {
  const std::string where = path.string();
  const std::size_t elements = h.elements.size();
  // "the last element the header declares (face, 12 instances)", for data past it.
  const auto after_last = [&]() {
    for (std::size_t e = elements; e > 0; --e) {
      const PlyElement& el = h.elements[e - 1];
      if (!el.properties.empty() && el.count > 0) {
        return "the last element the header declares (" + el.name + ", " +
               std::to_string(el.count) + (el.count == 1 ? " instance)" : " instances)");
      }
    }
    return std::string("the header, which declares no data");
  };
  const std::string counts_fix =
      "; correct the element counts in the header or remove the extra data";
  if (h.format == PlyFormat::Ascii) {
    LineReader lines(text, h.body_offset);
    lines.set_number(h.body_line);
    std::string_view line;
    ViewBuf buf;
    std::istream in(&buf);
    for (std::size_t e = 0; e < elements; ++e) {
      const PlyElement& el = h.elements[e];
      if (el.properties.empty()) continue;
      for (std::size_t i = 0; i < el.count; ++i) {
        std::vector<std::string_view> tok;
        while (tok.empty()) {
          if (!lines.next(line)) {
            throw InputError("'" + where + "': the file ends before " + el.name + " " +
                             std::to_string(i + 1) + " of " + std::to_string(el.count) +
                             "; the file is truncated or the element count is wrong");
          }
          tok = split_blanks(line);
        }
        const std::size_t number = lines.number();
        const auto fail = [&](std::size_t t, const std::string& what) {
          throw InputError(where + ":" + std::to_string(number) + ":" + std::to_string(t + 1) +
                           ": " + what);
        };
        const auto instance = [&] { return el.name + " " + std::to_string(i + 1); };
        std::size_t t = 0;
        const auto value = [&](PlyType type, const PlyProperty& prop) {
          if (t >= tok.size()) {
            fail(t, "the line of " + instance() + " ends before property '" + prop.name +
                        "'; each instance needs all its values on its line");
          }
          double v = 0.0;
          if (rule == PlyRule::Mesh) {
            // `>>` reads a number nearer 0 than a double holds as 0 (and fails on one beyond
            // the largest); the other readers say which way it is past a double's range.
            if ((type == PlyType::Float32 || type == PlyType::Float64) &&
                past_double_range(tok[t])) {
              fail(t, "'" + std::string(tok[t]) + "' (property '" + prop.name + "' of " +
                          instance() + ") " + number_fault(tok[t]) + "; fix or re-export the mesh");
            }
            if (!read_ply_ascii_value(in, buf, tok[t], type, v)) {
              fail(t, "'" + std::string(tok[t]) + "' (property '" + prop.name + "' of " +
                          instance() + ") is not one number of type " + ply_type_name(type) +
                          "; write one number of that type, blanks between numbers");
            }
          } else if (const std::string bad = read_ply_points_value(tok[t], type, v); !bad.empty()) {
            fail(t, "'" + std::string(tok[t]) + "' (property '" + prop.name + "' of " + instance() +
                        ") " + bad + "; fix or remove the " + el.name +
                        ", or declare the property with a type that holds the value");
          }
          ++t;
          return v;
        };
        visit.instance(e, i);
        for (std::size_t p = 0; p < el.properties.size(); ++p) {
          const PlyProperty& prop = el.properties[p];
          if (!prop.is_list) {
            const PlyPlace at{number, t + 1, 0};
            visit.value(e, i, p, value(prop.value_type, prop), at);
            continue;
          }
          const std::size_t count_at = t;
          const double c = value(prop.count_type, prop);
          if (c < 0 || c != std::floor(c) || c > static_cast<double>(tok.size() - t)) {
            fail(count_at, "list '" + prop.name + "' of " + instance() +
                               " needs a whole length >= 0 and that many values on its line");
          }
          const auto length = static_cast<std::size_t>(c);
          visit.list(e, i, p, length, PlyPlace{number, count_at + 1, 0});
          for (std::size_t k = 0; k < length; ++k) {
            const PlyPlace at{number, t + 1, 0};
            visit.value(e, i, p, value(prop.value_type, prop), at);
          }
        }
        if (t != tok.size()) {
          fail(t, std::to_string(tok.size()) + " values on the line of " + instance() +
                      " where its properties need " + std::to_string(t) + "; one instance a line");
        }
      }
    }
    while (lines.next(line)) {
      if (!split_blanks(line).empty()) {
        throw InputError(where + ":" + std::to_string(lines.number()) + ":1: data after " +
                         after_last() + counts_fix);
      }
    }
    return;
  }
  BinaryCursor cursor(path, text, h.body_offset, h.format == PlyFormat::BinaryBig);
  for (std::size_t e = 0; e < elements; ++e) {
    const PlyElement& el = h.elements[e];
    if (el.properties.empty()) continue;  // (a huge count of nothing once looped for 23 s)
    std::size_t least = 0;                // bytes of an instance whose lists are empty
    for (const PlyProperty& prop : el.properties)
      least += ply_type_size(prop.is_list ? prop.count_type : prop.value_type);
    if (el.count > cursor.remaining() / least) {
      throw InputError("'" + where + "': the header promises " + std::to_string(el.count) +
                       " instances of element '" + el.name + "' of at least " +
                       std::to_string(least) + " bytes but " + std::to_string(cursor.remaining()) +
                       " bytes follow byte " + std::to_string(cursor.position()) +
                       "; the binary PLY file is truncated");
    }
    for (std::size_t i = 0; i < el.count; ++i) {
      visit.instance(e, i);
      for (std::size_t p = 0; p < el.properties.size(); ++p) {
        const PlyProperty& prop = el.properties[p];
        if (!prop.is_list) {
          const PlyPlace at{0, 0, cursor.position()};
          visit.value(e, i, p, cursor.read(prop.value_type, el.name, i, prop.name), at);
          continue;
        }
        const std::size_t count_at = cursor.position();
        const double c = cursor.read(prop.count_type, el.name, i, prop.name);
        if (c < 0 || c > static_cast<double>(cursor.remaining() / ply_type_size(prop.value_type))) {
          throw InputError("'" + where + "': byte " + std::to_string(count_at) + " (" + el.name +
                           " " + std::to_string(i + 1) + ", list '" + prop.name + "'): length " +
                           format_double(c) +
                           " is negative or past the end of the file; the file is corrupt");
        }
        const auto length = static_cast<std::size_t>(c);
        visit.list(e, i, p, length, PlyPlace{0, 0, count_at});
        for (std::size_t k = 0; k < length; ++k) {
          const PlyPlace at{0, 0, cursor.position()};
          visit.value(e, i, p, cursor.read(prop.value_type, el.name, i, prop.name), at);
        }
      }
    }
  }
  if (cursor.remaining() > 0) {
    throw InputError("'" + where + "': byte " + std::to_string(cursor.position()) + ": " +
                     std::to_string(cursor.remaining()) +
                     (cursor.remaining() == 1 ? " byte" : " bytes") + " after " + after_last() +
                     ", which ends there" + counts_fix);
  }
}

PointSet read_ply_point_set(const fs::path& path) {
  const std::string text = read_whole_file(path);
  const std::string where = path.string();
  const PlyHeader h = parse_ply_header(path, text);

  std::size_t vertex_element = h.elements.size();
  for (std::size_t e = 0; e < h.elements.size(); ++e) {
    if (h.elements[e].name == "vertex") {
      vertex_element = e;
      break;
    }
  }
  if (vertex_element == h.elements.size()) {
    throw InputError("'" + where + "' has no vertex element; a point file needs vertices x,y,z");
  }
  const PlyElement& vertex = h.elements[vertex_element];
  int column_of[3] = {-1, -1, -1};
  PointSet s;
  std::vector<int> extra_of(vertex.properties.size(), -1);
  for (std::size_t p = 0; p < vertex.properties.size(); ++p) {
    const PlyProperty& prop = vertex.properties[p];
    if (prop.is_list) continue;  // per-vertex lists have no column form; skipped
    const int axis = prop.name == "x" ? 0 : prop.name == "y" ? 1 : prop.name == "z" ? 2 : -1;
    if (axis >= 0) {
      column_of[axis] = static_cast<int>(p);
    } else {
      extra_of[p] = static_cast<int>(s.extra_names.size());
      s.extra_names.push_back(prop.name);
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (column_of[k] < 0) {
      throw InputError("'" + where + "': the vertex element has no property '" +
                       std::string(1, "xyz"[k]) + "'; a point file needs x, y and z");
    }
  }
  if (vertex.count == 0) {
    throw InputError("'" + where + "' has no vertices (element vertex 0); nothing to read");
  }
  std::vector<int> axis_of(vertex.properties.size(), -1);
  for (int k = 0; k < 3; ++k) axis_of[static_cast<std::size_t>(column_of[k])] = k;

  // The header check bounds the count by the bytes of the body, so this allocation is too.
  const auto n = static_cast<Eigen::Index>(vertex.count);
  s.positions.resize(n, 3);
  s.extra.resize(n, static_cast<Eigen::Index>(s.extra_names.size()));
  // Every element is read (and checked, to the end of the file), the vertices kept.
  struct Keep {
    const fs::path& path;
    const PlyHeader& h;
    std::size_t vertex_element;
    const std::vector<int>& axis_of;
    const std::vector<int>& extra_of;
    PointSet& s;
    void instance(std::size_t, std::size_t) {}
    // A face of fewer than 3 corners is refused here as the mesh path refuses it: a file that
    // is not a mesh is not read as points either.
    void list(std::size_t e, std::size_t i, std::size_t p, std::size_t length, const PlyPlace& at) {
      const PlyElement& el = h.elements[e];
      const std::string& name = el.properties[p].name;
      if (length >= 3 || (el.name != "face" && el.name != "faces") ||
          (name != "vertex_indices" && name != "vertex_index"))
        return;
      throw InputError(ply_place(path, h, at, el, i, el.properties[p]) + el.name + " " +
                       std::to_string(i + 1) + " lists " + std::to_string(length) +
                       (length == 1 ? " corner" : " corners") +
                       "; a face needs at least 3 (remove it, or fix or re-export the file)");
    }
    void value(std::size_t e, std::size_t i, std::size_t p, double v, const PlyPlace&) {
      if (e != vertex_element) return;
      const auto row = static_cast<Eigen::Index>(i);
      if (axis_of[p] >= 0) {
        s.positions(row, axis_of[p]) = v;
      } else if (extra_of[p] >= 0) {
        s.extra(row, extra_of[p]) = v;
      }
    }
  } keep{path, h, vertex_element, axis_of, extra_of, s};
  walk_ply_body(path, text, h, PlyRule::Points, keep);
  check_finite_rows(path, s);
  return s;
}

void check_property_names(const fs::path& path, const PointSet& s) {
  for (const std::string& name : s.extra_names) {
    const bool bad = name.empty() || std::any_of(name.begin(), name.end(), [](unsigned char c) {
                       return std::isspace(c) || !std::isprint(c);
                     });
    if (bad || name == "x" || name == "y" || name == "z") {
      throw InputError("cannot write '" + path.string() + "': column name '" + name +
                       "' cannot be a property; rename the column (no blanks, not x, y or z)");
    }
  }
}

void write_ply_point_set(const fs::path& path, const PointSet& s, bool binary) {
  check_property_names(path, s);
  ChunkedWriter w(path);
  std::string& text = w.text;
  text = "ply\nformat ";
  text += binary ? "binary_little_endian 1.0\n" : "ascii 1.0\n";
  text += "comment written by workspan\nelement vertex " + std::to_string(s.positions.rows()) +
          "\nproperty double x\nproperty double y\nproperty double z\n";
  for (const std::string& name : s.extra_names) text += "property double " + name + "\n";
  text += "end_header\n";
  const Eigen::Index cols = 3 + s.extra.cols();
  for (Eigen::Index i = 0; i < s.positions.rows(); ++i) {
    for (Eigen::Index j = 0; j < cols; ++j) {
      const double v = j < 3 ? s.positions(i, j) : s.extra(i, j - 3);
      if (binary) {
        unsigned char b[8];
        std::memcpy(b, &v, 8);
        if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + 8);
        text.append(reinterpret_cast<const char*>(b), 8);
      } else {
        if (j) text += ' ';
        text += format_double(v);
      }
    }
    if (!binary) text += '\n';
    w.row_done();
  }
  w.finish();
}

// ---------------------------------------------------------------------------------------------
// PCD (workspan's own reader and writer)
//
// The reader replaces PCL's (pcl::PCDReader, which it ran in a plugin, with file descriptor 2
// redirected for the whole process to catch its messages). It keeps every rule the checks in
// front of PCL's reader made, so that a file refused before is refused, and for every file it
// reads it reads the values PCL's reader read: binary bytes as they are, ascii values as PCL
// parsed them (see read_pcd_ascii_value).

struct PcdField {
  std::string name;
  char type = 'F';         ///< F, I or U
  std::size_t size = 4;    ///< bytes of one value: 1, 2, 4 or 8
  std::size_t count = 1;   ///< values per point
  std::size_t offset = 0;  ///< of the first value in a point of the binary layout
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::size_t points = 0;
  std::size_t point_bytes = 0;  ///< sum of size x count
  std::string data;             ///< ascii, binary or binary_compressed
  std::size_t body = 0;         ///< byte offset after the DATA line
  std::size_t body_line = 0;    ///< number of the DATA line
};

/// The header as PCL's reader took it, with the checks that kept it from crashing or misreading
/// (its header reader trusts what it is given), each naming the line.
PcdHeader parse_pcd_header(const fs::path& path, std::string_view text) {
  const std::string where = path.string();
  const auto fail = [&](std::size_t line, const std::string& what) {
    throw InputError(where + ":" + std::to_string(line) + ": " + what);
  };
  // Digits only: PCL reads these with operator>> into an int, which stops at a point or an
  // exponent ('POINTS 1e1' was 10 points here and 1 to PCL; '10.0' and '+10' are no counts).
  const auto whole = [](std::string_view t, double& v) {
    if (t.empty() || t.size() > 12 ||
        !std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; }))
      return false;
    return parse_finite_double(t, v);
  };
  LineReader lines(text);
  std::string_view line;
  std::size_t fields = 0, fields_line = 0;
  std::vector<double> sizes, counts;
  std::vector<char> types;
  std::vector<std::size_t> type_lines;
  double width = -1, height = -1, points = -1;
  std::string data;
  std::vector<std::string_view> names;
  for (std::size_t start = lines.position(); lines.next(line); start = lines.position()) {
    // PCL's header reader skipped only empty lines: a line of blanks (a lone '\r' too) ended its
    // header there, and a leading blank shifted the values of a line by one, so the header
    // came out empty and PCL crashed (tests/fuzz/crashes/pcd/). Both are refused.
    const std::size_t raw_end = std::min(text.find('\n', start), text.size());
    const std::string_view raw = text.substr(start, raw_end - start);
    // Any blank counts, '\v' and '\f' too (PCL's `>>` skipped them).
    if (!raw.empty() && std::isspace(static_cast<unsigned char>(raw.front()))) {
      fail(lines.number(),
           "a PCD header line starts with a blank or is blank (PCL's reader then misreads the "
           "header); remove the blanks or the line");
    }
    // PCL split a header line at spaces, tabs and '\r' but read its numbers with `>>`, which
    // skips '\v' and '\f' too: "DATA \vbinary_compressed" was ascii data to it. (It skipped a
    // comment line whole.)
    if (const std::size_t odd = raw.find_first_of("\v\f");
        odd != std::string_view::npos && raw.front() != '#') {
      throw InputError(where + ":" + std::to_string(lines.number()) + ":" +
                       std::to_string(odd + 1) +
                       ": a vertical tab or form feed in a PCD header line (PCL's reader took "
                       "it for part of a word); separate words with spaces");
    }
    const auto tok = split_blanks(line);
    if (tok.empty() || tok[0].front() == '#') continue;
    const std::size_t n = lines.number();
    const std::string_view key = tok[0];
    const std::size_t values = tok.size() - 1;
    if (key == "VERSION") {
      continue;
    } else if (key == "FIELDS" || key == "COLUMNS") {
      fields = values;
      fields_line = n;
      if (fields == 0) fail(n, "FIELDS names no field; a point file needs FIELDS x y z");
      names.assign(tok.begin() + 1, tok.end());
      for (std::size_t a = 0; a < names.size(); ++a) {
        for (std::size_t b = 0; b < a; ++b) {
          if (names[a] == names[b] && names[a] != "_") {  // "_" marks padding, often repeated
            fail(n, "field '" + std::string(names[a]) +
                        "' is named twice; give each field its own name");
          }
        }
      }
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      if (fields == 0) fail(n, std::string(key) + " comes before FIELDS");
      if (values != fields) {
        fail(n, std::string(key) + " has " + std::to_string(values) + " entries for " +
                    std::to_string(fields) + " fields");
      }
      for (std::size_t k = 1; k < tok.size(); ++k) {
        double v = 0;
        if (key == "TYPE") {
          if (tok[k] != "F" && tok[k] != "I" && tok[k] != "U")
            fail(n, "TYPE '" + std::string(tok[k]) + "' is not F, I or U");
          types.push_back(tok[k][0]);
          type_lines.push_back(n);
        } else if (!whole(tok[k], v) || (key == "SIZE" && v != 1 && v != 2 && v != 4 && v != 8) ||
                   (key == "COUNT" && v < 1)) {
          fail(n, std::string(key) + " entry '" + std::string(tok[k]) + "' is not valid");
        } else {
          (key == "SIZE" ? sizes : counts).push_back(v);
        }
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      double v = 0;
      if (values != 1 || !whole(tok[1], v)) {
        fail(n, std::string(key) +
                    " needs one whole number written in digits (no sign, point or exponent); "
                    "fix the header");
      }
      (key == "WIDTH" ? width : key == "HEIGHT" ? height : points) = v;
    } else if (key == "VIEWPOINT") {
      if (values != 7) fail(n, "VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
    } else if (key == "DATA") {
      if (values != 1 || (tok[1] != "ascii" && tok[1] != "binary" && tok[1] != "binary_compressed"))
        fail(n, "DATA must be ascii, binary or binary_compressed");
      data = std::string(tok[1]);
      break;
    } else {
      fail(n, "unknown PCD header line '" + std::string(key) +
                  "'; is this a .pcd file? (expected VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, "
                  "HEIGHT, VIEWPOINT, POINTS, DATA)");
    }
  }
  if (data.empty()) {
    throw InputError("'" + where +
                     "': no DATA line ends the PCD header; the file is truncated "
                     "or not a .pcd file");
  }
  if (fields == 0 || sizes.size() != fields || width < 0 || height < 0) {
    throw InputError("'" + where + "': the PCD header needs FIELDS, SIZE, TYPE, WIDTH and HEIGHT");
  }
  if (types.size() != fields) {
    throw InputError("'" + where + "': the PCD header has no TYPE line; give each field a TYPE");
  }
  for (std::size_t f = 0; f < fields; ++f) {
    if (types[f] == 'F' && sizes[f] != 4 && sizes[f] != 8) {
      fail(type_lines[f], "field " + std::to_string(f + 1) + " has TYPE F and SIZE " +
                              format_double(sizes[f]) +
                              "; a float field has SIZE 4 or 8 (fix SIZE or TYPE)");
    }
  }
  if (counts.empty()) counts.assign(fields, 1.0);
  if (points < 0) points = width * height;
  if (points != width * height) {
    throw InputError("'" + where + "': POINTS " + format_double(points) + " is not WIDTH x HEIGHT");
  }
  PcdHeader h;
  double per_point = 0;
  for (std::size_t f = 0; f < fields; ++f) {
    PcdField field;
    field.name = std::string(names[f]);
    field.type = types[f];
    field.size = static_cast<std::size_t>(sizes[f]);
    field.count = static_cast<std::size_t>(counts[f]);
    field.offset = static_cast<std::size_t>(per_point);
    per_point += sizes[f] * counts[f];
    if (data == "binary_compressed" && field.name == "_") {
      // PCL's reader unpacks such a file with the stride of the fields without the padding and
      // their offsets with it, which misplaces every value after the first point.
      fail(fields_line,
           "a padding field '_' in binary_compressed data (PCL's reader misplaced "
           "the values after it); write the file as binary, or without padding");
    }
    h.fields.push_back(std::move(field));
  }
  h.body = lines.position();
  h.body_line = lines.number();
  h.data = data;
  const double remaining = static_cast<double>(text.size() > h.body ? text.size() - h.body : 0);
  if (data == "binary" && remaining < points * per_point) {
    throw InputError("'" + where + "': " + format_double(points) + " points of " +
                     format_double(per_point) + " bytes need " + format_double(points * per_point) +
                     " bytes after the header at byte " + std::to_string(h.body) +
                     ", the file has " + format_double(remaining) +
                     "; the binary PCD file is truncated");
  }
  if (data == "binary_compressed") {
    std::uint32_t sizes_of[2] = {0, 0};  // compressed, uncompressed
    if (remaining < 8) {
      throw InputError("'" + where + "': the compressed PCD data is truncated at byte " +
                       std::to_string(text.size()));
    }
    std::memcpy(sizes_of, text.data() + h.body, 8);
    if (sizes_of[0] > remaining - 8 || sizes_of[1] != points * per_point ||
        sizes_of[1] > 88.0 * sizes_of[0]) {
      throw InputError("'" + where + "': the compressed PCD data at byte " +
                       std::to_string(h.body) +
                       " is truncated or its sizes do not match the header");
    }
  }
  // An ascii value takes a byte or more, a binary point its bytes, compressed data at most 88
  // times its size (LZF's longest copy, 264 bytes, takes 3): the points, and the reader's
  // allocations for them, are bounded by the size of the file.
  double values_per_point = 0;
  for (std::size_t f = 0; f < fields; ++f) values_per_point += counts[f];
  if (data == "ascii" && points * values_per_point > remaining) {
    throw InputError("'" + where + "': " + format_double(points) + " points of " +
                     format_double(values_per_point) + " values cannot fit in the " +
                     format_double(remaining) +
                     " bytes after the header; the file is truncated or POINTS is wrong");
  }
  h.points = static_cast<std::size_t>(points);
  h.point_bytes = static_cast<std::size_t>(per_point);
  return h;
}

/// The value of `token` in a field of TYPE `type` and SIZE `size`, as PCL's ascii reader
/// read it, or false and the error text in `why`. PCL 1.13 parsed the first value of a body with
/// `std::istream >>` into the field's type and, its stream left at end-of-file (it never cleared
/// it), every later one with atof, cast to the type: a float field's first value rounded once
/// (decimal to float), the others twice (decimal to double to float), and an integer field's
/// first value "1e2" 1, the others 100. A value is read only where both ways agree, so that
/// every file reads as PCL read it: a float rounded directly (std::from_chars<float>) where
/// the double rounding does not move it (it moved none of 6e7 random floats printed with 9 or
/// 17 digits, only numbers lying within 2^-54 of halfway between two floats); an integer written
/// as one (the digits before any '.' or exponent hold its value). The value must also be finite
/// and fit the field (PCL wrapped 300 into U 1 without a word). A padding field's values ("_"),
/// which PCL skipped, need only be finite numbers that fit.
bool read_pcd_ascii_value(std::string_view token, char type, std::size_t size, bool padding,
                          double& value, std::string& why) {
  if (!parse_finite_double(token, value)) {
    why = number_fault(token) + "; fix or remove the point";
    return false;
  }
  const double bits = 8.0 * static_cast<double>(size);
  bool fits = true;
  if (type == 'F') {
    fits = size == 8 || std::abs(value) <= static_cast<double>(std::numeric_limits<float>::max());
  } else if (value != std::floor(value)) {
    fits = false;
  } else if (type == 'U') {
    fits = value >= 0 && value < std::exp2(bits);
  } else {
    fits = value >= -std::exp2(bits - 1) && value < std::exp2(bits - 1);
  }
  if (!fits) {
    why = "does not fit the field's TYPE " + std::string(1, type) + " SIZE " +
          std::to_string(size) + "; fix the value or the header";
    return false;
  }
  if (padding) return true;  // PCL's reader skipped the values of a padding field "_"
  if (type == 'F' && size == 4) {
    const float twice = static_cast<float>(value);
    float once = twice;  // from_chars leaves it on an underflow, where both give 0
    std::string_view digits = token.front() == '+' ? token.substr(1) : token;
    std::from_chars(digits.data(), digits.data() + digits.size(), once);
    if (std::memcmp(&once, &twice, sizeof once) != 0) {
      why = "lies so close to halfway between two floats that PCL's reader rounded it two ways (" +
            format_double(once) + " as the file's first value, " + format_double(twice) +
            " elsewhere); write it with at most 9 significant digits";
      return false;
    }
    value = twice;
  } else if (type != 'F') {
    // What `>>` reads: an optional sign and the digits after it.
    std::size_t end = token.front() == '+' || token.front() == '-' ? 1 : 0;
    while (end < token.size() && token[end] >= '0' && token[end] <= '9') ++end;
    double prefix = 0;
    if (!parse_finite_double(token.substr(0, end), prefix) || prefix != value) {
      why = "is not written as an integer (PCL's reader read it as " + format_double(value) +
            ", or as the file's first value as its leading digits); write the integer's digits";
      return false;
    }
  }
  return true;
}

/// The value of TYPE `type` and SIZE `size` at `p`, in the byte order of the machine (as PCL
/// wrote and read binary PCD files: little-endian on the machines it runs on).
double pcd_binary_value(const char* p, char type, std::size_t size) {
  const auto as = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  };
  if (type == 'F') return size == 4 ? as(float{}) : as(double{});
  switch (size) {
    case 1:
      return type == 'U' ? as(std::uint8_t{}) : as(std::int8_t{});
    case 2:
      return type == 'U' ? as(std::uint16_t{}) : as(std::int16_t{});
    case 4:
      return type == 'U' ? as(std::uint32_t{}) : as(std::int32_t{});
    default:
      return type == 'U' ? as(std::uint64_t{}) : as(std::int64_t{});
  }
}

/// LZF, the compression of binary_compressed PCD data: a control byte c; c < 32 copies the
/// next c + 1 bytes, otherwise c >> 5 (7: plus the next byte) + 2 bytes are copied from the
/// output, ((c & 31) << 8) + the next byte + 1 bytes back. Returns false when the data does not
/// decode to exactly `out.size()` bytes; `at` is then the offset in `in` of the fault.
bool lzf_decode(std::string_view in, std::vector<char>& out, std::size_t& at) {
  std::size_t ip = 0, op = 0;
  while (ip < in.size()) {
    at = ip;
    const auto c = static_cast<unsigned char>(in[ip++]);
    if (c < 32) {
      const std::size_t run = c + 1u;
      if (run > in.size() - ip || run > out.size() - op) return false;
      std::memcpy(out.data() + op, in.data() + ip, run);
      ip += run;
      op += run;
      continue;
    }
    std::size_t length = c >> 5;
    if (length == 7) {
      if (ip >= in.size()) return false;
      length += static_cast<unsigned char>(in[ip++]);
    }
    if (ip >= in.size()) return false;
    const std::size_t back = ((c & 31u) << 8) + static_cast<unsigned char>(in[ip++]) + 1;
    length += 2;
    if (back > op || length > out.size() - op) return false;
    for (std::size_t k = 0; k < length; ++k, ++op) out[op] = out[op - back];  // may overlap
  }
  at = in.size();
  return op == out.size();
}

PointSet read_pcd_point_set(const fs::path& path) {
  const std::string where = path.string();
  const std::string text = read_whole_file(path);
  if (text.empty()) {
    throw InputError("'" + where +
                     "' is empty; a .pcd file starts with a header (VERSION, "
                     "FIELDS, ...)");
  }
  const PcdHeader h = parse_pcd_header(path, text);
  if (h.points == 0) throw InputError("'" + where + "' has no points; nothing to read");
  // The columns: x, y, z (the first value of each) and every value of the other fields but the
  // padding "_", each field of COUNT n as name_0 .. name_{n-1}.
  PointSet s;
  int axis_field[3] = {-1, -1, -1};
  std::vector<std::pair<std::size_t, std::size_t>> extras;  // field, value
  for (std::size_t f = 0; f < h.fields.size(); ++f) {
    const PcdField& field = h.fields[f];
    const int k = field.name == "x" ? 0 : field.name == "y" ? 1 : field.name == "z" ? 2 : -1;
    if (k >= 0) {
      axis_field[k] = static_cast<int>(f);
    } else if (field.name != "_") {
      for (std::size_t c = 0; c < field.count; ++c) {
        extras.emplace_back(f, c);
        s.extra_names.push_back(field.count == 1 ? field.name
                                                 : field.name + "_" + std::to_string(c));
      }
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (axis_field[k] < 0) {
      throw InputError("'" + where + "' has no field '" + std::string(1, "xyz"[k]) +
                       "'; a point file needs FIELDS x y z");
    }
  }
  // Where each value of a point goes: (field, value) -> column (0..2 positions, 3.. extras).
  std::vector<std::vector<int>> column(h.fields.size());
  for (std::size_t f = 0; f < h.fields.size(); ++f) column[f].assign(h.fields[f].count, -1);
  for (int k = 0; k < 3; ++k) column[static_cast<std::size_t>(axis_field[k])][0] = k;
  for (std::size_t e = 0; e < extras.size(); ++e)
    column[extras[e].first][extras[e].second] = 3 + static_cast<int>(e);
  const auto rows = static_cast<Eigen::Index>(h.points);
  s.positions.resize(rows, 3);
  s.extra.resize(rows, static_cast<Eigen::Index>(extras.size()));
  const auto store = [&](std::size_t point, int col, double v) {
    const auto r = static_cast<Eigen::Index>(point);
    if (col >= 3) {
      s.extra(r, col - 3) = v;
    } else if (col >= 0) {
      s.positions(r, col) = v;
    }
  };

  if (h.data == "ascii") {
    std::vector<std::pair<std::size_t, std::size_t>> value_of;  // token -> (field, value)
    for (std::size_t f = 0; f < h.fields.size(); ++f)
      for (std::size_t c = 0; c < h.fields[f].count; ++c) value_of.emplace_back(f, c);
    LineReader lines(text, h.body);
    lines.set_number(h.body_line);
    std::string_view line;
    std::size_t point = 0;
    for (std::size_t start = lines.position(); lines.next(line); start = lines.position()) {
      const auto at = [&] { return where + ":" + std::to_string(lines.number()); };
      const auto tok = split_blanks(line);
      if (tok.empty()) {
        // PCL's reader skipped an empty line but took a line of blanks (a lone '\r' too) for a
        // point of the wrong length, a point of zeros; after the last point it read no more.
        if (start < text.size() && text[start] != '\n' && point < h.points) {
          throw InputError(at() +
                           ": a line of blanks among the points (PCL's reader took it for "
                           "a point); remove it");
        }
        continue;
      }
      // PCL split a point's values at spaces, tabs and '\r' only (and its `>>` and atof
      // skipped a '\v' or '\f' before a number and stopped at one after it): a '\v' or '\f'
      // alone between two values made them one to it.
      if (const std::size_t odd = line.find_first_of("\v\f"); odd != std::string_view::npos) {
        const auto pcl_blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
        std::size_t words = 0;
        for (std::size_t k = 0; k < line.size(); ++k)
          if (!pcl_blank(line[k]) && (k == 0 || pcl_blank(line[k - 1]))) ++words;
        if (words != tok.size()) {
          throw InputError(at() + ":" + std::to_string(odd + 1) +
                           ": a vertical tab or form feed between two values (PCL's reader took "
                           "them for one); separate values with spaces or tabs");
        }
      }
      if (tok.size() != value_of.size()) {
        throw InputError(at() + ": " + std::to_string(tok.size()) +
                         " values where the header's fields need " +
                         std::to_string(value_of.size()));
      }
      for (std::size_t k = 0; k < tok.size(); ++k) {
        const PcdField& field = h.fields[value_of[k].first];
        double v = 0;
        std::string why;
        if (!read_pcd_ascii_value(tok[k], field.type, field.size, field.name == "_", v, why)) {
          throw InputError(at() + ":" + std::to_string(k + 1) + ": '" + std::string(tok[k]) + "' " +
                           why);
        }
        if (point < h.points) store(point, column[value_of[k].first][value_of[k].second], v);
      }
      ++point;
    }
    if (point != h.points) {
      throw InputError("'" + where + "': " + std::to_string(point) +
                       " data lines where POINTS says " + std::to_string(h.points) +
                       "; the file is truncated or POINTS is wrong");
    }
  } else if (h.data == "binary") {
    // Point after point, each its fields in order, each field its COUNT values.
    const char* data = text.data() + h.body;
    for (std::size_t i = 0; i < h.points; ++i) {
      for (std::size_t f = 0; f < h.fields.size(); ++f) {
        const PcdField& field = h.fields[f];
        for (std::size_t c = 0; c < field.count; ++c) {
          if (column[f][c] < 0) continue;
          const char* p = data + i * h.point_bytes + field.offset + c * field.size;
          store(i, column[f][c], pcd_binary_value(p, field.type, field.size));
        }
      }
    }
  } else {
    // binary_compressed: the compressed and the uncompressed size (uint32), then LZF data that
    // decodes to field after field, each its values for every point in turn.
    std::uint32_t sizes[2] = {0, 0};
    std::memcpy(sizes, text.data() + h.body, sizeof sizes);
    std::vector<char> plain(sizes[1]);
    std::size_t fault = 0;
    if (!lzf_decode(std::string_view(text).substr(h.body + 8, sizes[0]), plain, fault)) {
      throw InputError("'" + where + "': byte " + std::to_string(h.body + 8 + fault) +
                       ": the compressed PCD data does not decode to the " +
                       std::to_string(sizes[1]) +
                       " bytes its header gives (corrupt or truncated); re-export the file");
    }
    std::size_t block = 0;
    for (std::size_t f = 0; f < h.fields.size(); ++f) {
      const PcdField& field = h.fields[f];
      for (std::size_t i = 0; i < h.points; ++i) {
        for (std::size_t c = 0; c < field.count; ++c) {
          if (column[f][c] < 0) continue;
          const char* p = plain.data() + block + (i * field.count + c) * field.size;
          store(i, column[f][c], pcd_binary_value(p, field.type, field.size));
        }
      }
      block += h.points * field.count * field.size;
    }
  }
  check_finite_rows(path, s);
  return s;
}

void write_pcd_point_set(const fs::path& path, const PointSet& s) {
  // Written here, not by PCL's PCDWriter::writeBinary: that one writes through a memory map,
  // and a full disk then kills the process with SIGBUS instead of failing a write.
  check_property_names(path, s);
  ChunkedWriter w(path);
  const auto cols = static_cast<std::size_t>(3 + s.extra.cols());
  std::string fields = "x y z", sizes, types, counts;
  for (const std::string& name : s.extra_names) fields += " " + name;
  for (std::size_t j = 0; j < cols; ++j) {
    sizes += j ? " 8" : "8";  // doubles: the file round-trips exactly
    types += j ? " F" : "F";
    counts += j ? " 1" : "1";
  }
  const std::string n = std::to_string(s.positions.rows());
  std::string& text = w.text;
  text = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " +
         sizes + "\nTYPE " + types + "\nCOUNT " + counts + "\nWIDTH " + n +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\nDATA binary\n";
  for (Eigen::Index i = 0; i < s.positions.rows(); ++i) {
    for (std::size_t j = 0; j < cols; ++j) {
      const double v = j < 3 ? s.positions(i, static_cast<Eigen::Index>(j))
                             : s.extra(i, static_cast<Eigen::Index>(j - 3));
      unsigned char b[8];
      std::memcpy(b, &v, 8);
      if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + 8);
      text.append(reinterpret_cast<const char*>(b), 8);
    }
    w.row_done();
  }
  w.finish();
}

}  // namespace

int PointSet::extra_column(const std::string& name) const {
  for (std::size_t i = 0; i < extra_names.size(); ++i) {
    if (extra_names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

Eigen::Index first_decreasing_time(const PointSet& points) {
  const int t = points.extra_column("t");
  if (t < 0) return -1;
  for (Eigen::Index i = 1; i < points.extra.rows(); ++i)
    if (points.extra(i, t) < points.extra(i - 1, t)) return i;
  return -1;
}

double recording_rate(const PointSet& points) {
  const int t = points.extra_column("t");
  const Eigen::Index n = points.extra.rows();
  if (t < 0 || n < 2) return 0.0;
  std::vector<double> steps;
  steps.reserve(static_cast<std::size_t>(n - 1));
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    const double step = points.extra(i + 1, t) - points.extra(i, t);
    if (std::isfinite(step)) steps.push_back(step);
  }
  if (steps.size() * 2 < static_cast<std::size_t>(n - 1)) return 0.0;  // mostly not numbers
  const auto mid = steps.begin() + std::ptrdiff_t(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  const double rate = 1.0 / *mid;
  return *mid > 0.0 && std::isfinite(rate) ? rate : 0.0;
}

void check_ply_header(const fs::path& path) {
  parse_ply_header(path, read_whole_file(path));
}

MeshSoup read_ply_soup(const fs::path& path) {
  const std::string text = read_input_file(path, "mesh file");
  const std::string where = path.string();
  const PlyHeader h = parse_ply_header(path, text);
  const auto find = [](const PlyElement& e, std::string_view name) -> const PlyProperty* {
    for (const PlyProperty& p : e.properties)
      if (p.name == name) return &p;
    return nullptr;
  };
  const auto scalar_of = [](const PlyProperty* p, PlyType a, PlyType b) {
    return p != nullptr && !p->is_list && (p->value_type == a || p->value_type == b);
  };
  const auto refuse = [&](const PlyElement& e, const PlyProperty& p, const std::string& need,
                          const std::string& fix) {
    const std::string type = p.is_list ? std::string("a list") : ply_type_name(p.value_type);
    throw InputError(where + ":" + std::to_string(p.line) + ": property '" + p.name +
                     "' of element '" + e.name + "' is " + type + "; a PLY mesh needs it as " +
                     need + " (" + fix + ")");
  };
  const auto require = [&](const PlyElement& e, const char* name, PlyType a, PlyType b,
                           const std::string& need) {
    const PlyProperty* p = find(e, name);
    if (p != nullptr && !scalar_of(p, a, b)) refuse(e, *p, need, "re-export the mesh");
  };
  const auto is_index_list = [](const PlyProperty* p, bool only_32_bits) {
    if (p == nullptr || !p->is_list) return false;
    const PlyType t = p->value_type;
    if (only_32_bits) return t == PlyType::Int32 || t == PlyType::UInt32;
    return t != PlyType::Float32 && t != PlyType::Float64;
  };
  // Per element: the index of its first vertex (kNotVertices: not a vertex element), the axis
  // of each property (-1: none), and the property listing a face's vertices (-1: not a face
  // element).
  constexpr std::size_t kNotVertices = std::numeric_limits<std::size_t>::max();
  std::vector<std::size_t> first_vertex(h.elements.size(), kNotVertices);
  std::vector<std::vector<int>> axis_of(h.elements.size());
  std::vector<int> corners_of(h.elements.size(), -1);
  std::size_t vertices = 0;
  for (std::size_t k = 0; k < h.elements.size(); ++k) {
    const PlyElement& e = h.elements[k];
    const bool vertex = e.name == "vertex" || e.name == "vertices";
    const bool face = e.name == "face" || e.name == "faces";
    // The names and types CGAL's reader took (and the ones it crashed on, refused since:
    // tests/fuzz/crashes/ply_mesh/), kept so that every file refused before is refused.
    if (vertex) {
      // (A coordinate the element does not have is 0, as it was to CGAL.)
      for (const char* c : {"x", "y", "z"}) {
        const PlyProperty* p = find(e, c);
        if (p != nullptr && !scalar_of(p, PlyType::Float32, PlyType::Float64))
          refuse(e, *p, "float or double", "re-export the mesh with float or double coordinates");
      }
      first_vertex[k] = vertices;
      axis_of[k].assign(e.properties.size(), -1);
      for (std::size_t p = 0; p < e.properties.size(); ++p) {
        const std::string& n = e.properties[p].name;
        axis_of[k][p] = n == "x" ? 0 : n == "y" ? 1 : n == "z" ? 2 : -1;
      }
      vertices += e.count;
    }
    if (vertex || face) {
      // Colours were read when red (or r), green (or g) and blue (or b) are all uchar; then red,
      // green, blue when red is uchar, else r, g, b: each of those three must be uchar.
      const auto u8 = [&](const char* n) {
        return scalar_of(find(e, n), PlyType::UInt8, PlyType::UInt8);
      };
      if ((u8("red") || u8("r")) && (u8("green") || u8("g")) && (u8("blue") || u8("b"))) {
        const bool full = u8("red");
        for (const char* c : {full ? "red" : "r", full ? "green" : "g", full ? "blue" : "b"})
          require(e, c, PlyType::UInt8, PlyType::UInt8, "uchar, as the other colour channels");
      }
    }
    if (face) {
      // CGAL took vertex_indices, else vertex_index, as a list of int or uint; other integer
      // types of index are read too, after those (so a file read before reads the same).
      const PlyProperty* indices = find(e, "vertex_indices");
      const PlyProperty* index = find(e, "vertex_index");
      const PlyProperty* corners = is_index_list(indices, true)    ? indices
                                   : is_index_list(index, true)    ? index
                                   : is_index_list(indices, false) ? indices
                                   : is_index_list(index, false)   ? index
                                                                   : nullptr;
      if (corners == nullptr) {
        const PlyProperty* named = indices != nullptr ? indices : index;
        if (named != nullptr) {
          refuse(e, *named, "a list of integer vertex indices",
                 "re-export the mesh with int indices");
        }
        throw InputError(where + ":" + std::to_string(e.line) + ": element '" + e.name +
                         "' has no list property 'vertex_indices' (or 'vertex_index'); a PLY "
                         "mesh lists each face's vertices there (re-export the mesh)");
      }
      corners_of[k] = static_cast<int>(corners - e.properties.data());
    }
    if (e.name == "halfedge") {
      for (const char* c : {"source", "target"})
        require(e, c, PlyType::UInt32, PlyType::UInt32, "uint");
      for (const char* c : {"u", "v"}) require(e, c, PlyType::Float32, PlyType::Float32, "float");
    }
  }

  // Vertices and faces in file order, each face's corners checked against the vertices of the
  // whole file (which may come after the faces), as the one point per vertex that from_soup
  // (io/mesh_io.cpp) takes. The header check bounds every count by the bytes of the body, so
  // the allocation of the points is bounded too.
  struct Keep {
    const fs::path& path;
    const PlyHeader& h;
    const std::vector<std::size_t>& first_vertex;
    const std::vector<std::vector<int>>& axis_of;
    const std::vector<int>& corners_of;
    std::size_t vertices;
    MeshSoup soup;
    void instance(std::size_t e, std::size_t) {
      if (corners_of[e] >= 0) soup.polygons.emplace_back();
    }
    void list(std::size_t e, std::size_t i, std::size_t p, std::size_t length, const PlyPlace& at) {
      if (static_cast<int>(p) != corners_of[e]) return;
      // OFF and OBJ refuse such a face; CGAL's reader, and from_soup after it, dropped it.
      if (length < 3) {
        const PlyElement& el = h.elements[e];
        throw InputError(ply_place(path, h, at, el, i, el.properties[p]) + el.name + " " +
                         std::to_string(i + 1) + " lists " + std::to_string(length) +
                         (length == 1 ? " corner" : " corners") +
                         "; a face needs at least 3 (remove it, or fix or re-export the mesh)");
      }
      soup.polygons.back().reserve(length);
    }
    void value(std::size_t e, std::size_t i, std::size_t p, double v, const PlyPlace& at) {
      if (first_vertex[e] != kNotVertices) {
        const int axis = axis_of[e][p];
        if (axis < 0) return;
        if (!std::isfinite(v)) {  // binary only: an ascii value is a finite number
          const PlyElement& el = h.elements[e];
          throw InputError(ply_place(path, h, at, el, i, el.properties[p]) + "the coordinate is " +
                           format_double(v) + ", not a finite number; fix or re-export the mesh");
        }
        soup.points[first_vertex[e] + i][static_cast<std::size_t>(axis)] = v;
      } else if (static_cast<int>(p) == corners_of[e]) {
        if (v < 0 || v >= static_cast<double>(vertices)) {
          const PlyElement& el = h.elements[e];
          throw InputError(
              ply_place(path, h, at, el, i, el.properties[p]) + "vertex index " + format_double(v) +
              " is not one of the file's " + std::to_string(vertices) + " vertices" +
              (vertices == 0 ? std::string() : " (0 to " + std::to_string(vertices - 1) + ")") +
              "; fix or re-export the mesh");
        }
        soup.polygons.back().push_back(static_cast<std::size_t>(v));
      }
    }
  } keep{path, h, first_vertex, axis_of, corners_of, vertices, {}};
  keep.soup.points.assign(vertices, {0.0, 0.0, 0.0});
  walk_ply_body(path, text, h, PlyRule::Mesh, keep);
  return std::move(keep.soup);
}

bool is_point_file(const fs::path& path) {
  const std::string ext = lower_extension(path);
  return ext == ".csv" || ext == ".xyz" || ext == ".ply" || ext == ".pcd";
}

PointSet read_point_file(const fs::path& path) {
  const std::string ext = lower_extension(path);
  PointSet s;
  if (ext == ".csv") {
    s = read_csv_point_set(path);
  } else if (ext == ".xyz") {
    s = read_xyz_point_set(path);
  } else if (ext == ".ply") {
    s = read_ply_point_set(path);
  } else if (ext == ".pcd") {
    s = read_pcd_point_set(path);
  } else {
    throw InputError("'" + path.string() + "': unknown point file extension '" +
                     path.extension().string() + "'; use .csv, .xyz, .ply or .pcd");
  }
  return s;
}

Eigen::MatrixX3d read_points(const fs::path& path) {
  return read_point_file(path).positions;
}

void write_point_file(const fs::path& path, const PointSet& points,
                      const PointWriteOptions& options) {
  assert(points.extra.rows() == points.positions.rows() || points.extra.size() == 0);
  assert(points.extra.cols() == static_cast<Eigen::Index>(points.extra_names.size()));
  if (points.positions.rows() == 0) {
    throw InputError("cannot write '" + path.string() +
                     "': no points to write (every point was removed?)");
  }
  PointSet normalised;
  const PointSet* s = &points;
  if (points.extra.rows() != points.positions.rows()) {  // no extra columns given at all
    normalised.positions = points.positions;
    normalised.extra.resize(points.positions.rows(), 0);
    s = &normalised;
  }
  const std::string ext = lower_extension(path);
  if (ext == ".csv") {
    write_csv_point_set(path, *s);
  } else if (ext == ".xyz") {
    write_xyz_point_set(path, *s);
  } else if (ext == ".ply") {
    write_ply_point_set(path, *s, options.binary_ply);
  } else if (ext == ".pcd") {
    write_pcd_point_set(path, *s);
  } else {
    throw InputError("cannot write '" + path.string() + "': unknown point file extension '" +
                     path.extension().string() + "'; use .csv, .xyz, .ply or .pcd");
  }
}

PointSet select_points(const PointSet& points, const std::vector<Eigen::Index>& kept) {
  PointSet out;
  out.extra_names = points.extra_names;
  const auto n = static_cast<Eigen::Index>(kept.size());
  out.positions.resize(n, 3);
  out.extra.resize(n, points.extra.cols());
  const bool has_extra = points.extra.rows() == points.positions.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index r = kept[static_cast<std::size_t>(i)];
    assert(r >= 0 && r < points.positions.rows());
    out.positions.row(i) = points.positions.row(r);
    if (has_extra) out.extra.row(i) = points.extra.row(r);
  }
  return out;
}

}  // namespace workspan
