// SPDX-License-Identifier: GPL-3.0-or-later
#include "mapping/mapping_file.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "common/csv.h"
#include "common/error.h"
#include "common/format.h"
#include "common/input.h"
#include "tps/kernel.h"

namespace workspan {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "workspan-mapping";
constexpr int kTpsVersion = 1;       // the paper's spline: what every workspan reads
constexpr int kModelVersion = 2;     // the fold-free models (mapping/mapping.h)
constexpr int kShellVersion = 3;     // version 2 with the radial hull variant's shell profile
constexpr int kEndSlopeVersion = 4;  // version 3 with the shell's end slope (3: end slope 1)

// NaN (an unknown diagnostic) is written as null.
json number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

template <typename M>
json rows(const M& m) {
  json a = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json r = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) r.push_back(m(i, j));
    a.push_back(std::move(r));
  }
  return a;
}

// Writing a mapping file. The members are a JSON tree but for the matrices (centres, weights,
// landmarks, hull planes), which are written straight from Eigen: a tree of 2,000 centres and
// their landmarks holds about 32,000 values, and building it was most of the time `workspan tps
// fit` spent writing (bench/README.md, "Command line"). The text is nlohmann's dump with an
// indent of 1 (keys in order), but with each row of a matrix, and any other short array of
// numbers, on one line, and numbers through std::to_chars: the shortest text that reads back
// as the same double, with a decimal point or an exponent as nlohmann writes them.

void append_number(std::string& out, double d) {
  if (!std::isfinite(d)) {
    out += "null";
    return;
  }
  char buffer[32];
  char* end = std::to_chars(buffer, buffer + sizeof buffer, d).ptr;
  if (std::find_if(buffer, end, [](char c) { return c == '.' || c == 'e'; }) == end) {
    *end++ = '.';
    *end++ = '0';
  }
  out.append(buffer, end);
}

void append_number(std::string& out, const json& v) {
  if (v.is_number_float()) return append_number(out, v.get<double>());
  char buffer[32];
  char* end = v.is_number_unsigned()
                  ? std::to_chars(buffer, buffer + sizeof buffer, v.get<std::uint64_t>()).ptr
                  : std::to_chars(buffer, buffer + sizeof buffer, v.get<std::int64_t>()).ptr;
  out.append(buffer, end);
}

// write_mapping hands the file each 64 KiB of text as it is made: a 2,000-pair spline's file is
// half a megabyte, and the fresh pages of a string that size are dear on a virtual machine.
constexpr std::size_t kSpill = 1 << 16;

/// The matrices of a mapping being written: model_json puts a placeholder (a JSON binary
/// value, which no parsed text holds, its subtype the slot) where each one goes.
class MatrixSlots {
 public:
  explicit MatrixSlots(std::ostream* spill) : spill_(spill) {}
  /// A stored column-major matrix (the slot keeps its address: it must outlive the writing).
  /// The placeholder of a double matrix has no bytes, that of an integer one one byte.
  template <typename Derived>
  json add(const Eigen::PlainObjectBase<Derived>& m) {
    using Scalar = typename Derived::Scalar;
    static_assert(!Derived::IsRowMajor &&
                  (std::is_same_v<Scalar, double> || std::is_same_v<Scalar, int>));
    if constexpr (std::is_same_v<Scalar, double>) {
      slots_.emplace_back(m.data(), m.rows(), m.cols(), Eigen::OuterStride<>(m.rows()));
      return json::binary({}, std::uint64_t(slots_.size() - 1));
    } else {
      int_slots_.emplace_back(m.data(), m.rows(), m.cols(), Eigen::OuterStride<>(m.rows()));
      return json::binary({1}, std::uint64_t(int_slots_.size() - 1));
    }
  }
  void append(std::string& out, const json& placeholder, int depth) const {
    const std::size_t slot = std::size_t(placeholder.get_binary().subtype());
    if (placeholder.get_binary().empty()) {
      append_rows(out, slots_.at(slot), depth);
    } else {
      append_rows(out, int_slots_.at(slot), depth);
    }
  }

 private:
  template <typename Matrix>
  void append_rows(std::string& out, const Matrix& m, int depth) const {
    if (m.rows() == 0) {
      out += "[]";
      return;
    }
    out += "[\n";
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (i) out += ",\n";
      out.append(std::size_t(depth + 1), ' ');
      out += "[";
      for (Eigen::Index j = 0; j < m.cols(); ++j) {
        if (j) out += ", ";
        if constexpr (std::is_same_v<typename Matrix::Scalar, double>) {
          append_number(out, m(i, j));
        } else {
          char buffer[16];
          out.append(buffer, std::to_chars(buffer, buffer + sizeof buffer, m(i, j)).ptr);
        }
      }
      out += "]";
      if (spill_ && out.size() >= kSpill) {
        spill_->write(out.data(), std::streamsize(out.size()));
        out.clear();
      }
    }
    out += "\n";
    out.append(std::size_t(depth), ' ');
    out += "]";
  }

  using Matrix = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
  using IntMatrix = Eigen::Map<const Eigen::MatrixXi, 0, Eigen::OuterStride<>>;
  std::vector<Matrix> slots_;
  std::vector<IntMatrix> int_slots_;
  std::ostream* spill_ = nullptr;
};

// A short array of numbers (a 3-vector, the polynomial) goes on one line.
constexpr std::size_t kOneLine = 16;

bool one_line(const json& a) {
  if (a.empty() || a.size() > kOneLine) return false;
  for (const json& x : a)
    if (!x.is_number()) return false;
  return true;
}

void append_json(std::string& out, const json& v, const MatrixSlots& slots, int depth) {
  const auto indent = [&](int d) { out.append(std::size_t(d), ' '); };
  switch (v.type()) {
    case json::value_t::object: {
      if (v.empty()) {
        out += "{}";
        return;
      }
      out += "{\n";
      bool first = true;
      for (const auto& [key, value] : v.items()) {
        if (!first) out += ",\n";
        first = false;
        indent(depth + 1);
        out += json(key).dump();
        out += ": ";
        append_json(out, value, slots, depth + 1);
      }
      out += "\n";
      indent(depth);
      out += "}";
      return;
    }
    case json::value_t::array: {
      if (v.empty()) {
        out += "[]";
        return;
      }
      const bool line = one_line(v);
      out += line ? "[" : "[\n";
      for (std::size_t k = 0; k < v.size(); ++k) {
        if (k) out += line ? ", " : ",\n";
        if (!line) indent(depth + 1);
        append_json(out, v[k], slots, depth + 1);
      }
      if (!line) {
        out += "\n";
        indent(depth);
      }
      out += "]";
      return;
    }
    case json::value_t::binary:
      slots.append(out, v, depth);
      return;
    case json::value_t::number_float:
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      append_number(out, v);
      return;
    default:  // strings (escaped by nlohmann), booleans, null
      out += v.dump();
      return;
  }
}

struct Reader {
  const std::string& name;

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(name + ": " + what +
                     "; write the mapping file again (a spline fit or a map writes one)");
  }

  const json& field(const json& obj, const char* key, const std::string& where) const {
    const auto it = obj.find(key);
    if (it == obj.end()) fail("missing field \"" + where + key + "\"");
    return *it;
  }

  double finite(const json& v, const std::string& where) const {
    if (!v.is_number()) fail("field \"" + where + "\" must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail("field \"" + where + "\" is not finite");
    return d;
  }

  double optional_number(const json& obj, const char* key) const {
    const auto it = obj.find(key);
    if (it == obj.end() || it->is_null()) return std::numeric_limits<double>::quiet_NaN();
    return finite(*it, key);
  }

  // A whole number in [0, limit) (a vertex index).
  int index(const json& v, const std::string& where, Eigen::Index limit) const {
    if (!v.is_number_integer()) fail("field \"" + where + "\" must be a whole number");
    const long long i = v.get<long long>();
    if (i < 0 || i >= limit) {
      fail("field \"" + where + "\" = " + std::to_string(i) + " names no vertex (there are " +
           std::to_string(limit) + ")");
    }
    return static_cast<int>(i);
  }

  // A #rows by 3 matrix from an array of 3-arrays (rows < 0: any number of rows).
  Eigen::MatrixX3d matrix(const json& v, const std::string& where, Eigen::Index expected) const {
    if (!v.is_array()) fail("field \"" + where + "\" must be an array of [x, y, z] rows");
    const Eigen::Index n = Eigen::Index(v.size());
    if (expected >= 0 && n != expected) {
      fail("field \"" + where + "\" has " + std::to_string(n) + " rows, expected " +
           std::to_string(expected));
    }
    Eigen::MatrixX3d M(n, 3);
    for (Eigen::Index i = 0; i < n; ++i) {
      const json& r = v[std::size_t(i)];
      const std::string at = where + "[" + std::to_string(i) + "]";
      if (!r.is_array() || r.size() != 3) fail("field \"" + at + "\" must be [x, y, z]");
      for (int j = 0; j < 3; ++j) M(i, j) = finite(r[std::size_t(j)], at);
    }
    return M;
  }
};

json vec3(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

// The spline's own members (version 1's, and each step of a flow).
json spline_members(const ThinPlateSpline& spline, bool with_landmarks, MatrixSlots& m) {
  const SplineParts& p = spline.parts();
  json j;
  j["kernel"] = kernel_name(p.kernel);
  j["support"] = p.support;
  j["lambda"] = p.lambda;
  j["normalisation"] = {{"centre", vec3(p.centre)}, {"scale", p.scale}};
  if (with_landmarks) j["landmarks"] = {{"source", m.add(p.source)}, {"target", m.add(p.target)}};
  j["centres"] = m.add(p.centres);
  j["weights"] = m.add(p.weights);
  j["affine"] = m.add(p.affine);
  j["condition"] = number(p.condition);
  if (with_landmarks) j["bending_energy"] = number(spline.bending_energy());
  return j;
}

json model_json(const Mapping& mapping, MatrixSlots& m) {
  json j;
  j["format"] = kFormat;
  if (const ThinPlateSpline* t = mapping.tps()) {
    j["version"] = kTpsVersion;
    j["units"] = "m";
    j.update(spline_members(*t, true, m));
    return j;
  }
  const RadialMap* radial = mapping.radial();
  const bool shell = radial && !radial->parts().hulls.empty() &&
                     radial->parts().hulls.profile == RadialProfile::Shell;
  // A version 2 reader would evaluate a shell map with the core profile, and a version 3
  // reader one with an end slope below 1 as if it were 1: a new version makes each refuse the
  // file instead (and a map that an older reader evaluates the same keeps its older version).
  const bool end_slope = shell && radial->parts().hulls.shell_end_slope != 1.0;
  j["version"] = end_slope ? kEndSlopeVersion : shell ? kShellVersion : kModelVersion;
  j["model"] = map_model_name(mapping.model());
  j["units"] = "m";
  if (const RadialMap* r = mapping.radial()) {
    const RadialParts& p = r->parts();
    j["master_frame"] = {{"origin", vec3(p.master.origin)}, {"scale", vec3(p.master.scale)}};
    j["slave_frame"] = {{"origin", vec3(p.slave.origin)}, {"scale", vec3(p.slave.scale)}};
    j["core"] = {{"radius", p.core_radius}, {"scale", p.core_scale}};
    j["directions"] = m.add(p.directions);
    j["weights"] = std::vector<double>(p.weights.data(), p.weights.data() + p.weights.size());
    j["polynomial"] = {p.polynomial(0), p.polynomial(1), p.polynomial(2), p.polynomial(3)};
    if (!p.hulls.empty()) {
      j["hulls"] = {{"master_planes", m.add(p.hulls.master_planes)},
                    {"slave_planes", m.add(p.hulls.slave_planes)},
                    {"sharpness", p.hulls.sharpness},
                    {"margin", p.hulls.margin},
                    {"correction_support", p.hulls.correction_support}};
      if (shell) {
        j["hulls"]["profile"] = "shell";
        j["hulls"]["master_sharpness"] = p.hulls.master_sharpness;
        j["hulls"]["shell_start"] = p.hulls.shell_start;
        j["hulls"]["shell_peak"] = p.hulls.shell_peak;
        if (end_slope) j["hulls"]["shell_end_slope"] = p.hulls.shell_end_slope;
      }
    }
  } else {
    json steps = json::array();
    for (const ThinPlateSpline& step : mapping.flow()->steps())
      steps.push_back(spline_members(step, false, m));
    j["steps"] = std::move(steps);
  }
  j["landmarks"] = {{"source", m.add(mapping.source())}, {"target", m.add(mapping.target())}};
  return j;
}

/// The file's members, with the matrices in `matrices`; throws InputError for extra fields that
/// are not an object or take a reserved name (before anything is written).
json mapping_tree(const Mapping& mapping, const std::string& extra_json,
                  const TriangleMesh* slave_boundary, MatrixSlots& matrices) {
  json j = model_json(mapping, matrices);
  if (slave_boundary) {
    j["slave_boundary"] = {{"vertices", matrices.add(slave_boundary->V)},
                           {"faces", matrices.add(slave_boundary->F)}};
  }
  if (!extra_json.empty()) {
    const json extra = json::parse(extra_json);
    if (!extra.is_object()) throw InputError("extra mapping fields must be a JSON object");
    for (const auto& [key, value] : extra.items()) {
      if (j.contains(key)) throw InputError("extra mapping field \"" + key + "\" is reserved");
      j[key] = value;
    }
  }
  return j;
}

}  // namespace

std::string mapping_json(const Mapping& mapping, const std::string& extra_json,
                         const TriangleMesh* slave_boundary) {
  MatrixSlots matrices(nullptr);
  const json j = mapping_tree(mapping, extra_json, slave_boundary, matrices);
  std::string text;
  append_json(text, j, matrices, 0);
  text += "\n";
  return text;
}

void write_mapping(const std::filesystem::path& path, const Mapping& mapping,
                   const std::string& extra_json, const TriangleMesh* slave_boundary) {
  std::ofstream out;
  MatrixSlots matrices(&out);
  const json j = mapping_tree(mapping, extra_json, slave_boundary, matrices);
  out.open(path, std::ios::binary);
  std::string text;
  text.reserve(kSpill + (1 << 12));
  append_json(text, j, matrices, 0);
  text += "\n";
  out << text;
  out.flush();
  if (!out) {
    const int error = errno;
    throw InputError(
        "cannot write mapping file '" + path.string() + "' (" +
        std::strerror(error != 0 ? error : EIO) +
        "); check the free space of the disk, the file size limit (ulimit -f) and that its "
        "folder is writable");
  }
}

namespace {

// The file's JSON, checked to be a workspan mapping of a version this reader knows.
/// A SAX pass that only finds where the parser stops: the byte of a number beyond a double,
/// which nlohmann reports as out_of_range without a position, and whether a whole JSON value
/// came before the fault (then the fault is text after it, not a file cut short).
struct ErrorLocator : nlohmann::json_sax<json> {
  std::size_t byte = 0;
  std::string token;
  std::size_t depth = 0;  // arrays and objects open
  bool complete = false;  // the root value has ended
  bool value() {
    if (depth == 0) complete = true;
    return true;
  }
  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    ++depth;
    return true;
  }
  bool key(string_t&) override { return true; }
  bool end_object() override {
    --depth;
    return value();
  }
  bool start_array(std::size_t) override {
    ++depth;
    return true;
  }
  bool end_array() override {
    --depth;
    return value();
  }
  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception&) override {
    byte = position;
    token = last_token;
    return false;
  }
};

bool is_json_blank(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

/// The byte where the first JSON value of `text` ends, `text` holding a whole one there: after
/// the bracket that closes an array or object (strings inside skipped), the quote that closes a
/// string, or the last byte of a number or literal.
std::size_t end_of_first_value(std::string_view text) {
  std::size_t at = 0;
  while (at < text.size() && is_json_blank(text[at])) ++at;
  if (at == text.size()) return at;
  const auto of_literal = [](char c) { return c >= 'a' && c <= 'z'; };
  const auto of_number = [](char c) {
    return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E';
  };
  if (of_literal(text[at])) {
    while (at < text.size() && of_literal(text[at])) ++at;
    return at;
  }
  if (text[at] != '{' && text[at] != '[' && text[at] != '"') {
    while (at < text.size() && of_number(text[at])) ++at;
    return at;
  }
  std::size_t depth = 0;
  bool in_string = false;
  for (; at < text.size(); ++at) {
    const char c = text[at];
    if (in_string) {
      if (c == '\\') {
        ++at;
      } else if (c == '"') {
        in_string = false;
        if (depth == 0) return at + 1;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '{' || c == '[') {
      ++depth;
    } else if ((c == '}' || c == ']') && --depth == 0) {
      return at + 1;
    }
  }
  return text.size();
}

/// "L:C", the line and column of byte `at` of `text` (both from 1, the column in bytes).
std::string line_column(std::string_view text, std::size_t at) {
  std::size_t line = 1, line_start = 0;
  for (std::size_t i = 0; i < at && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  return std::to_string(line) + ":" + std::to_string(at - line_start + 1);
}

json parse_mapping_json(const std::string& text, const Reader& r) {
  // nlohmann's lexer takes a NUL byte for the end of the text: a whole mapping, a NUL and
  // anything after it was read as the mapping alone.
  if (const std::size_t nul = text.find('\0'); nul != std::string::npos) {
    throw InputError(r.name + ":" + line_column(text, nul) + ": a NUL byte (byte " +
                     std::to_string(nul) + " of " + std::to_string(text.size()) +
                     "); a mapping file is JSON text: remove it, or write the mapping file again");
  }
  // A member named twice in one object: nlohmann keeps the last, other readers the first (a
  // second "lambda" or "weights" added by hand was taken without a word).
  std::vector<std::set<std::string>> open_objects;
  std::string twice;
  // Values (objects, arrays, numbers, strings) in the document, counted as they are parsed: the
  // tree takes about 50 bytes a value, and a 1 GiB file of "0," (5e8 values) grew it past the
  // memory of the machine (a 67 MB file of 2^25 values: 1.7 GB and 10 s before it was read).
  // The map itself at most 2^24 (a Wendland map of 10^6 landmarks, source, target, centres and
  // weights, holds 1.6e7); the slave boundary it carries for apply --clamp at most 2^26 (an
  // object of about 10 million faces: `map --slave-boundary` of a UV sphere of 4 million
  // triangles writes 2.4e7 values in 262 MB, read in about 12 s and 1 GB).
  constexpr std::size_t kMaxValues = std::size_t{1} << 24,
                        kMaxBoundaryValues = std::size_t{1} << 26;
  std::size_t values = 0, boundary_values = 0;
  bool in_boundary = false;  // between the top-level key "slave_boundary" and the next one
  const json::parser_callback_t find_twice = [&](int depth, json::parse_event_t event,
                                                 json& parsed) {
    if (event == json::parse_event_t::key && depth == 1)
      in_boundary = parsed.get<std::string>() == "slave_boundary";
    if (event == json::parse_event_t::value || event == json::parse_event_t::object_start ||
        event == json::parse_event_t::array_start) {
      if (in_boundary ? ++boundary_values > kMaxBoundaryValues : ++values > kMaxValues) {
        r.fail(in_boundary ? "field \"slave_boundary\" holds more than " +
                                 std::to_string(kMaxBoundaryValues) +
                                 " JSON values, more than an object of 10 million faces"
                           : "the JSON holds more than " + std::to_string(kMaxValues) +
                                 " values (objects, arrays, numbers, strings) outside its slave "
                                 "boundary, more than a mapping of 10^6 landmarks holds (1.6e7)");
      }
    }
    if (event == json::parse_event_t::object_start) {
      open_objects.emplace_back();
    } else if (event == json::parse_event_t::object_end) {
      open_objects.pop_back();
    } else if (event == json::parse_event_t::key && twice.empty() &&
               !open_objects.back().insert(parsed.get<std::string>()).second) {
      twice = parsed.get<std::string>();
    }
    return true;
  };
  json j;
  try {
    j = json::parse(text, find_twice);
  } catch (const json::out_of_range&) {
    ErrorLocator where;
    json::sax_parse(text, &where);
    r.fail("the number '" + where.token.substr(0, 40) + "' at byte " + std::to_string(where.byte) +
           " is beyond the range of a double");
  } catch (const json::parse_error& e) {
    // Text after a whole JSON value: nlohmann says "expected end of input", which reads much
    // like a file cut short.
    ErrorLocator where;
    json::sax_parse(text, &where);
    if (where.complete) {
      std::size_t at = end_of_first_value(text);
      while (at < text.size() && is_json_blank(text[at])) ++at;
      throw InputError(r.name + ":" + line_column(text, at) +
                       ": text after the end of the JSON value, which ends at byte " +
                       std::to_string(end_of_first_value(text)) + " of " +
                       std::to_string(text.size()) +
                       "; remove it, or write the mapping file again");
    }
    // Running out of text: nlohmann says "unexpected end of input", or fails on the last
    // byte inside an unfinished token (a string cut off before its closing quote).
    const std::string what = e.what();
    const bool at_end = e.byte >= text.size() && what.find("unexpected '") == std::string::npos;
    if (what.find("end of input") != std::string::npos || at_end) {
      r.fail("the file is truncated (the JSON ends early, after " + std::to_string(text.size()) +
             " bytes)");
    }
    r.fail("not valid JSON at byte " + std::to_string(e.byte));
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != kFormat) {
    r.fail("not a workspan mapping file (no \"format\": \"workspan-mapping\")");
  }
  if (!twice.empty()) {
    r.fail("field \"" + twice.substr(0, 40) +
           "\" appears twice in one object, and JSON readers differ in which one they take");
  }
  const json& version = r.field(j, "version", "");
  if (!version.is_number_integer() || version.get<long long>() < kTpsVersion ||
      version.get<long long>() > kEndSlopeVersion) {
    r.fail("mapping file version " + version.dump() + " is not supported (this workspan reads " +
           "versions " + std::to_string(kTpsVersion) + " to " + std::to_string(kEndSlopeVersion) +
           ")");
  }
  const json& units = r.field(j, "units", "");
  if (units != "m") r.fail("field \"units\" must be \"m\" (metres)");
  return j;
}

MapModel model_of(const json& j, const Reader& r) {
  if (j["version"].get<long long>() == kTpsVersion) return MapModel::Tps;
  const json& model = r.field(j, "model", "");
  if (model.is_string()) {
    const std::string m = model.get<std::string>();
    if (m == "radial") return MapModel::Radial;
    if (m == "flow" && j["version"].get<long long>() == kModelVersion) return MapModel::Flow;
  }
  r.fail("field \"model\" = " + model.dump() +
         " is not a model this workspan knows (radial in versions 2 to 4, flow in version 2)");
}

Eigen::Vector3d vector3(const json& v, const std::string& where, const Reader& r) {
  if (!v.is_array() || v.size() != 3) r.fail("field \"" + where + "\" must be [x, y, z]");
  Eigen::Vector3d out;
  for (int d = 0; d < 3; ++d) out(d) = r.finite(v[std::size_t(d)], where);
  return out;
}

// A spline's members from `j`; `at` prefixes field names in messages ("" or "steps[3].").
SplineParts spline_parts_from_json(const json& j, const Reader& r, const std::string& at,
                                   bool with_landmarks) {
  SplineParts p;
  const json& kernel = r.field(j, "kernel", at);
  if (!kernel.is_string() || kernel.get<std::string>().find('\0') != std::string::npos ||
      !parse_kernel(kernel.get<std::string>().c_str(), p.kernel)) {
    r.fail("field \"" + at + "kernel\" must be \"paper\", \"biharmonic\" or \"wendland\"");
  }
  p.support = r.finite(r.field(j, "support", at), at + "support");
  p.lambda = r.finite(r.field(j, "lambda", at), at + "lambda");
  if (p.kernel == Kernel::Wendland && !(p.support > 0.0)) r.fail("wendland support must be > 0");
  if (p.lambda < 0.0) r.fail("lambda must be >= 0");
  const json& norm = r.field(j, "normalisation", at);
  if (!norm.is_object()) r.fail("field \"" + at + "normalisation\" must be an object");
  p.centre =
      vector3(r.field(norm, "centre", at + "normalisation."), at + "normalisation.centre", r);
  p.scale = r.finite(r.field(norm, "scale", at + "normalisation."), at + "normalisation.scale");
  if (!(p.scale > 0.0)) r.fail("\"" + at + "normalisation.scale\" must be > 0");
  if (with_landmarks) {
    const json& landmarks = r.field(j, "landmarks", at);
    if (!landmarks.is_object()) r.fail("field \"landmarks\" must be an object");
    p.source = r.matrix(r.field(landmarks, "source", "landmarks."), "landmarks.source", -1);
    p.target =
        r.matrix(r.field(landmarks, "target", "landmarks."), "landmarks.target", p.source.rows());
  }
  p.centres = r.matrix(r.field(j, "centres", at), at + "centres", -1);
  if (p.centres.rows() > 0) {
    // Finite coordinates can still span an infinite box (-1e308 to 1e308), which no
    // neighbour grid or distance can cover: refuse it here.
    const Eigen::Vector3d extent = p.centres.colwise().maxCoeff() - p.centres.colwise().minCoeff();
    if (!extent.allFinite()) {
      r.fail("field \"" + at +
             "centres\" spans more than the largest double; the centres "
             "are corrupt");
    }
  }
  p.weights = r.matrix(r.field(j, "weights", at), at + "weights", p.centres.rows());
  p.affine = r.matrix(r.field(j, "affine", at), at + "affine", 4);
  p.condition = r.optional_number(j, "condition");
  if (with_landmarks) p.bending_energy = r.optional_number(j, "bending_energy");
  return p;
}

ThinPlateSpline spline_from_json(const json& j, const Reader& r) {
  return ThinPlateSpline(spline_parts_from_json(j, r, "", true));
}

void landmarks_from_json(const json& j, const Reader& r, Eigen::MatrixX3d& source,
                         Eigen::MatrixX3d& target) {
  const json& landmarks = r.field(j, "landmarks", "");
  if (!landmarks.is_object()) r.fail("field \"landmarks\" must be an object");
  source = r.matrix(r.field(landmarks, "source", "landmarks."), "landmarks.source", -1);
  target = r.matrix(r.field(landmarks, "target", "landmarks."), "landmarks.target", source.rows());
}

RadialFrame frame_from_json(const json& j, const char* key, const Reader& r) {
  const json& f = r.field(j, key, "");
  const std::string at = std::string(key) + ".";
  if (!f.is_object()) r.fail(std::string("field \"") + key + "\" must be an object");
  RadialFrame frame;
  frame.origin = vector3(r.field(f, "origin", at), at + "origin", r);
  frame.scale = vector3(r.field(f, "scale", at), at + "scale", r);
  if (!(frame.scale.minCoeff() > 0.0)) r.fail("field \"" + at + "scale\" must be > 0");
  return frame;
}

/// Relative rounding by which a value the reader computes again as the fit did (a direction, a
/// normalisation, a stretch) may differ from the one stored: the same arithmetic, so a written
/// file differs by rounding only (1e-16 measured), and an edit of its inputs shows.
constexpr double kRecomputed = 1e-12;

/// Refuse a radial map whose stored values are not what fit_radial makes of its landmarks and
/// frames (tests/mapping/test_mapping_file_consistency.cpp): numbers that the landmark check
/// cannot see, because every landmark is still hit.
///  - The directions are the landmarks' master directions, pairs on one ray merged (as the
///    fit merges them); the core radius is a fraction (< 1) of the nearest landmark radius.
///  - The spline variant and the core profile: the core scale is the geometric mean of the
///    landmarks' radius ratios, and the spline's weights c satisfy its side conditions
///    sum c_j = 0 and sum c_j u_j = 0 (the interpolating system of fit_radial).
///  - The hull variant: no polynomial (it has none), and the correction support of its profile
///    (RadialHulls::support_of; an edit of it moved points by 0.3 mm and hit every landmark).
void require_radial_fit(const RadialParts& p, const Reader& r) {
  const Eigen::Index n = p.source.rows();
  if (n == 0) return;  // refused by require_landmarks_hit, which names the empty list
  const Eigen::Vector3d inv_m = p.master.scale.cwiseInverse(), inv_s = p.slave.scale.cwiseInverse();
  Eigen::MatrixX3d U(n, 3);
  Eigen::VectorXd rho_m(n), rho_s(n);
  Eigen::Index kept = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d qm = (p.source.row(i).transpose() - p.master.origin).cwiseProduct(inv_m);
    const Eigen::Vector3d qs = (p.target.row(i).transpose() - p.slave.origin).cwiseProduct(inv_s);
    const double rm = qm.norm(), rs = qs.norm();
    if (!(rm > 1e-12) || !(rs > 1e-12)) {
      r.fail("landmark pair " + std::to_string(i + 1) +
             " sits at the ray origin of its frame, where a radial map has no direction");
    }
    const Eigen::Vector3d um = qm / rm;
    bool merged = false;
    for (Eigen::Index k = 0; k < kept && !merged; ++k) merged = U.row(k).dot(um) >= 1.0 - 1e-12;
    if (merged) continue;
    U.row(kept) = um.transpose();
    rho_m(kept) = rm;
    rho_s(kept) = rs;
    ++kept;
  }
  if (p.directions.rows() != kept) {
    r.fail("field \"directions\" has " + std::to_string(p.directions.rows()) +
           " rows, but the landmarks give " + std::to_string(kept) +
           " distinct master directions (a radial map has one per direction)");
  }
  for (Eigen::Index k = 0; k < kept; ++k) {
    if ((p.directions.row(k) - U.row(k)).norm() > kRecomputed) {
      r.fail("field \"directions[" + std::to_string(k) +
             "]\" is not the direction of its landmark in the master frame (" +
             format_g((p.directions.row(k) - U.row(k)).norm()) +
             " apart): the landmarks, the master frame or the directions were edited");
    }
  }
  U.conservativeResize(kept, 3);
  rho_m.conservativeResize(kept);
  rho_s.conservativeResize(kept);
  const double mean_scale = std::exp((rho_s.array() / rho_m.array()).log().mean());
  const double nearest = std::min(rho_m.minCoeff(), rho_s.minCoeff() / mean_scale);
  if (!(p.core_radius < nearest)) {
    r.fail("field \"core.radius\" = " + format_g(p.core_radius) +
           " is not inside the nearest landmark (radius " + format_g(nearest) +
           " in the master frame), where the fit puts the core");
  }
  if (p.hulls.empty() || p.hulls.profile == RadialProfile::Core) {
    if (!(std::abs(p.core_scale - mean_scale) <= kRecomputed * mean_scale)) {
      r.fail("field \"core.scale\" = " + format_double(p.core_scale) +
             " is not the geometric mean of the landmarks' radius ratios (" +
             format_double(mean_scale) + "), which the fit puts there");
    }
  }
  if (p.hulls.empty()) {
    // The side conditions of the interpolating system (fit_radial: [K P; P^T 0]), which the
    // fit's solve meets to its own residual test (1e-9 relative).
    const double total = p.weights.cwiseAbs().sum();
    const Eigen::Vector4d side(p.weights.sum(), U.col(0).dot(p.weights), U.col(1).dot(p.weights),
                               U.col(2).dot(p.weights));
    if (!(side.cwiseAbs().maxCoeff() <= 1e-9 * (1.0 + total))) {
      r.fail(
          "field \"weights\" does not meet the spline's side conditions (sum c_j = 0 and "
          "sum c_j u_j = 0; off by " +
          format_g(side.cwiseAbs().maxCoeff()) + "): the weights or the polynomial were edited");
    }
    return;
  }
  if (!p.polynomial.isZero(0.0))
    r.fail("field \"polynomial\" must be [0, 0, 0, 0] in a radial map with hulls, which has none");
  if (const double support = RadialHulls::support_of(p.hulls.profile);
      p.hulls.correction_support != support) {
    r.fail("field \"hulls.correction_support\" = " + format_double(p.hulls.correction_support) +
           " is not the " + (p.hulls.profile == RadialProfile::Shell ? "shell" : "core") +
           " profile's (" + format_double(support) +
           "); the landmarks cannot show another support, so only that one is read");
  }
}

RadialMap radial_from_json(const json& j, const Reader& r) {
  RadialParts p;
  p.master = frame_from_json(j, "master_frame", r);
  p.slave = frame_from_json(j, "slave_frame", r);
  const json& core = r.field(j, "core", "");
  if (!core.is_object()) r.fail("field \"core\" must be an object");
  p.core_radius = r.finite(r.field(core, "radius", "core."), "core.radius");
  p.core_scale = r.finite(r.field(core, "scale", "core."), "core.scale");
  if (!(p.core_radius > 0.0) || !(p.core_scale > 0.0)) r.fail("\"core\" values must be > 0");
  p.directions = r.matrix(r.field(j, "directions", ""), "directions", -1);
  for (Eigen::Index i = 0; i < p.directions.rows(); ++i) {
    if (std::abs(p.directions.row(i).norm() - 1.0) > 1e-9)
      r.fail("field \"directions[" + std::to_string(i) + "]\" is not a unit vector");
  }
  const json& weights = r.field(j, "weights", "");
  if (!weights.is_array() || Eigen::Index(weights.size()) != p.directions.rows()) {
    r.fail("field \"weights\" must be an array of " + std::to_string(p.directions.rows()) +
           " numbers, one per direction");
  }
  p.weights.resize(p.directions.rows());
  for (std::size_t i = 0; i < weights.size(); ++i)
    p.weights(Eigen::Index(i)) = r.finite(weights[i], "weights[" + std::to_string(i) + "]");
  const json& poly = r.field(j, "polynomial", "");
  if (!poly.is_array() || poly.size() != 4) r.fail("field \"polynomial\" must be [p0, p1, p2, p3]");
  for (int i = 0; i < 4; ++i) p.polynomial(i) = r.finite(poly[std::size_t(i)], "polynomial");
  if (const auto h = j.find("hulls"); h != j.end() && !h->is_null()) {
    if (!h->is_object()) r.fail("field \"hulls\" must be an object");
    p.hulls.master_planes =
        r.matrix(r.field(*h, "master_planes", "hulls."), "hulls.master_planes", -1);
    p.hulls.slave_planes =
        r.matrix(r.field(*h, "slave_planes", "hulls."), "hulls.slave_planes", -1);
    p.hulls.sharpness = r.finite(r.field(*h, "sharpness", "hulls."), "hulls.sharpness");
    p.hulls.margin = r.finite(r.field(*h, "margin", "hulls."), "hulls.margin");
    p.hulls.correction_support =
        r.finite(r.field(*h, "correction_support", "hulls."), "hulls.correction_support");
    if (!(p.hulls.margin >= 0.0 && p.hulls.margin < 0.1))
      r.fail("field \"hulls\": margin must lie in [0, 0.1)");
    if (p.hulls.master_planes.rows() == 0 || p.hulls.slave_planes.rows() == 0 ||
        !(p.hulls.sharpness > 0.0)) {
      r.fail("field \"hulls\" needs planes on both sides and a sharpness > 0");
    }
    p.hulls.profile = RadialProfile::Core;
    const long long version = j["version"].get<long long>();
    if (version >= kShellVersion) {
      if (r.field(*h, "profile", "hulls.") != "shell")
        r.fail("field \"hulls.profile\" must be \"shell\" in version " + std::to_string(version));
      p.hulls.profile = RadialProfile::Shell;
      p.hulls.master_sharpness =
          r.finite(r.field(*h, "master_sharpness", "hulls."), "hulls.master_sharpness");
      p.hulls.shell_start = r.finite(r.field(*h, "shell_start", "hulls."), "hulls.shell_start");
      p.hulls.shell_peak = r.finite(r.field(*h, "shell_peak", "hulls."), "hulls.shell_peak");
      if (!(p.hulls.master_sharpness > 0.0) ||
          !(p.hulls.shell_start > 0.0 && p.hulls.shell_start < p.hulls.shell_peak &&
            p.hulls.shell_peak < 1.0))
        r.fail(
            "field \"hulls\": master_sharpness must be > 0 and 0 < shell_start < "
            "shell_peak < 1");
      p.hulls.shell_end_slope = 1.0;  // version 3
      if (version == kEndSlopeVersion) {
        p.hulls.shell_end_slope =
            r.finite(r.field(*h, "shell_end_slope", "hulls."), "hulls.shell_end_slope");
        // 1 is written as version 3.
        if (!(p.hulls.shell_end_slope >= 0.05 && p.hulls.shell_end_slope < 1.0))
          r.fail("field \"hulls.shell_end_slope\" must lie in [0.05, 1) in version 4");
      }
    }
  }
  if (j["version"].get<long long>() >= kShellVersion && p.hulls.empty())
    r.fail("version " + j["version"].dump() +
           " is a radial map with hulls; field \"hulls\" is missing");
  landmarks_from_json(j, r, p.source, p.target);
  return RadialMap(std::move(p));
}

FlowMap flow_from_json(const json& j, const Reader& r) {
  const json& steps = r.field(j, "steps", "");
  if (!steps.is_array() || steps.empty()) r.fail("field \"steps\" must be a non-empty array");
  std::vector<ThinPlateSpline> splines;
  splines.reserve(steps.size());
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const std::string at = "steps[" + std::to_string(k) + "].";
    if (!steps[k].is_object())
      r.fail("field \"steps[" + std::to_string(k) + "]\" must be an object");
    splines.emplace_back(spline_parts_from_json(steps[k], r, at, false));
  }
  Eigen::MatrixX3d source, target;
  landmarks_from_json(j, r, source, target);
  return FlowMap(std::move(splines), std::move(source), std::move(target));
}

/// Metres by which a radial or flow map read back may miss one of its landmarks: the writer's
/// maps hit them to rounding (about 1e-15 m; the issue-10 target is 1e-9 m).
constexpr double kLandmarkTolerance = 1e-9;

/// At most this many landmarks, evenly spread over the list, are evaluated, so that reading a map
/// costs at most that many evaluations (a Wendland spline of 1e5 landmarks would otherwise pay
/// 1e10 kernel terms on every load, a controller's start-up included); an edit of the map's
/// numbers moves them all.
constexpr Eigen::Index kCheckedLandmarks = 256;

/// The rounding of a spline's value at a landmark relative to the sum of the magnitudes of its
/// terms there (term_magnitudes): the fits' backward-stable solves leave residuals of a few
/// units of double rounding of that sum (at most 1.5e-14 measured, over the three kernels, 100
/// to 20,000 landmarks, near-coincident pairs with condition estimates up to 1.7e12, float
/// factors refined, LU, smoothing), so a written spline hits its landmarks within this a
/// thousand times over. It takes the place of the stored condition estimate, which a file may
/// say anything about (null or 1e13 let weights edited by 1e-2 through).
constexpr double kEvaluationRounding = 1e-11;

/// Per row of X (metres): |b0| + |x^|^T |B| + sum_i |w_i| |U(|x^ - c^_i|)| componentwise (the
/// terms g(x) sums, tps/spline.h), as a norm: the scale of the rounding of g(x).
Eigen::VectorXd term_magnitudes(const SplineParts& p, const Eigen::MatrixX3d& X) {
  const double inv = 1.0 / p.scale, support = p.support * inv;
  const double reach2 =
      p.kernel == Kernel::Wendland ? support * support : std::numeric_limits<double>::infinity();
  const Eigen::MatrixX3d C = (p.centres.rowwise() - p.centre.transpose()) * inv;
  const Eigen::MatrixX3d W = p.weights.cwiseAbs();
  const Eigen::Matrix<double, 4, 3> A = p.affine.cwiseAbs();
  Eigen::VectorXd S(X.rows());
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const Eigen::RowVector3d x = (X.row(i) - p.centre.transpose()) * inv;
    Eigen::RowVector3d sum = A.row(0) + x.cwiseAbs() * A.bottomRows<3>();
    for (Eigen::Index j = 0; j < C.rows(); ++j) {
      const double d2 = (C.row(j) - x).squaredNorm();
      if (d2 >= reach2) continue;  // beyond a Wendland kernel's support: U = 0
      sum += std::abs(kernel_value(p.kernel, std::sqrt(d2), support)) * W.row(j);
    }
    S(i) = sum.norm();
  }
  return S;
}

/// Where a spline read back sends its landmarks `source` (the rows `rows` of the map's list),
/// against where it must: their `target`s, less s lambda_n w_i for a smoothing spline (lambda >
/// 0: t_i - g(r_i) = s lambda_n w_i, eq. 6 with K + s lambda I in the normalised frame, lambda_n =
/// lambda / scale^2 for the paper kernel, / scale for the biharmonic, lambda for Wendland; w_i
/// its weight; s the kernel's sign; require_spline_fit has checked that its centres are its
/// sources, row for row, as a smoothing fit keeps them), within kEvaluationRounding times the
/// magnitude of its terms there, or kLandmarkTolerance if that is more.
struct SplineMisses {
  bool smoothing = false;
  Eigen::VectorXd miss;       // per row of `rows`, metres (inf or NaN where g is not finite)
  Eigen::VectorXd tolerance;  // per row of `rows`, metres
};
SplineMisses spline_misses(const ThinPlateSpline& spline, const Eigen::MatrixX3d& source,
                           const Eigen::MatrixX3d& target, const std::vector<Eigen::Index>& rows) {
  SplineMisses m;
  const SplineParts& p = spline.parts();
  const Eigen::MatrixX3d X = source(rows, Eigen::all);
  Eigen::MatrixX3d expected = target(rows, Eigen::all);
  if (p.lambda != 0.0) {
    m.smoothing = true;
    const double unit = p.kernel == Kernel::Paper        ? p.scale * p.scale
                        : p.kernel == Kernel::Biharmonic ? p.scale
                                                         : 1.0;
    expected -= kernel_sign(p.kernel) * p.lambda / unit * p.weights(rows, Eigen::all);
  }
  m.miss = (spline.evaluate(X) - expected).rowwise().norm();
  m.tolerance = (kEvaluationRounding * term_magnitudes(p, X)).cwiseMax(kLandmarkTolerance);
  return m;
}

/// The row that misses most against its tolerance: the first that is not finite, else the one
/// of the largest miss / tolerance.
Eigen::Index worst_row(const SplineMisses& m) {
  Eigen::Index worst = 0;
  for (Eigen::Index i = 0; i < m.miss.size(); ++i) {
    if (!std::isfinite(m.miss(i)) || !std::isfinite(m.tolerance(i))) return i;
    if (m.miss(i) / m.tolerance(i) > m.miss(worst) / m.tolerance(worst)) worst = i;
  }
  return worst;
}

/// Refuse a spline whose stored frame and centres are not what the fit makes of its landmarks
/// `source` -> `target` (a version-1 spline's own, or a flow step's path points): the fit
/// centres them on the sources' mean, scales them by their largest distance from it, and puts a
/// centre on each distinct source (normalise_landmarks, which is run again here), its weights
/// meeting the side conditions sum w_i = 0 and sum w_i c^_i = 0; the kernel's support is 0 but
/// for Wendland's. With these and its landmarks hit, the spline is the one fitted: a centre
/// added with weights that keep every landmark, or a moved normalisation, is otherwise a map
/// the landmark check cannot tell from it. `at` prefixes field names ("" or "steps[3].").
void require_spline_fit(const SplineParts& p, const Eigen::MatrixX3d& source,
                        const Eigen::MatrixX3d& target, const Reader& r, const std::string& at) {
  if (p.kernel != Kernel::Wendland && p.support != 0.0) {
    r.fail("field \"" + at + "support\" = " + format_double(p.support) + " in a " +
           kernel_name(p.kernel) +
           " spline, which has no support radius (a fit writes 0; only wendland has one)");
  }
  NormalisedLandmarks nl;
  try {
    nl = normalise_landmarks(source, target, p.lambda);
  } catch (const InputError& e) {
    r.fail("its landmark pairs cannot be the ones " + (at.empty() ? "the spline" : at) +
           " was fitted to: " + raw_message(e));
  }
  const double tol = kRecomputed * nl.scale;
  if (!((p.centre - nl.centre).norm() <= tol) || !(std::abs(p.scale - nl.scale) <= tol)) {
    r.fail("field \"" + at +
           "normalisation\" is not the landmarks' (the fit centres them on the sources' mean " +
           "and scales them by their largest distance from it, scale " + format_double(nl.scale) +
           "): the normalisation or the landmarks were edited");
  }
  if (p.centres.rows() != nl.C.rows()) {
    r.fail("field \"" + at + "centres\" has " + std::to_string(p.centres.rows()) +
           " rows, but the landmarks have " + std::to_string(nl.C.rows()) +
           " distinct sources (the fit puts a centre on each)");
  }
  const Eigen::MatrixX3d C = (nl.C * nl.scale).rowwise() + nl.centre.transpose();
  for (Eigen::Index i = 0; i < C.rows(); ++i) {
    if (!((p.centres.row(i) - C.row(i)).norm() <= tol)) {
      r.fail("field \"" + at + "centres[" + std::to_string(i) +
             "]\" is not the source landmark the fit puts there (" +
             format_g((p.centres.row(i) - C.row(i)).norm()) +
             " m away): the centres or the landmarks were edited");
    }
  }
  const Eigen::MatrixX3d Cn = (p.centres.rowwise() - p.centre.transpose()) / p.scale;
  const double total = p.weights.cwiseAbs().sum();
  const double side = std::max(p.weights.colwise().sum().cwiseAbs().maxCoeff(),
                               (Cn.transpose() * p.weights).cwiseAbs().maxCoeff());
  if (!(side <= kEvaluationRounding * total)) {
    r.fail("field \"" + at +
           "weights\" does not meet the spline's side conditions (sum w_i = 0 and sum w_i c_i = "
           "0, off by " +
           format_g(side / total) + " of their sum): the weights were edited");
  }
}

/// Refuse a map that does not send its landmarks onto their targets: every number of the file
/// was finite and in range, but together they are not the map that was written (an edited or
/// damaged file: zeroed hull planes sent a 10 cm pot's points 4 m away, spline weights raised
/// by 0.01 moved points 1.6 m). Radial maps and flows of interpolating steps hit them to
/// rounding (kLandmarkTolerance), a spline as spline_misses says. Each step of a flow is also
/// held to its own landmarks (require_spline_fit and spline_misses): step k of K (fit_flow)
/// sends the path points r_i + (k-1)/K (t_i - r_i) to r_i + k/K (t_i - r_i), the last to t_i
/// (a flow with smoothing steps misses the landmarks by what its steps' smoothing adds up to,
/// so that is all it is held to). At most kCheckedLandmarks landmarks are evaluated (per step
/// of a flow).
void require_landmarks_hit(const Mapping& g, const Reader& r) {
  // Every map is fitted to its landmarks and written with them; without them nothing can be
  // checked (a file whose landmarks were deleted and whose weights were edited was evaluated).
  if (g.source().rows() == 0) {
    r.fail(
        "field \"landmarks.source\" is empty: a mapping holds the landmark pairs it was fitted "
        "to, which reading checks it against");
  }
  const Eigen::Index n = g.source().rows(), checked = std::min(n, kCheckedLandmarks);
  std::vector<Eigen::Index> rows(static_cast<std::size_t>(checked));
  for (Eigen::Index k = 0; k < checked; ++k)  // first and last included
    rows[std::size_t(k)] = checked == 1 ? 0 : k * (n - 1) / (checked - 1);
  const auto fail = [&](const std::string& what, const SplineMisses& m, Eigen::Index worst) {
    const double miss = m.miss(worst);
    r.fail(what +
           (m.smoothing ? " does not send its landmarks where its smoothing puts them (landmark "
                        : " does not send its landmarks onto their targets (landmark ") +
           std::to_string(rows[std::size_t(worst)] + 1) + " lands " +
           (std::isfinite(miss)
                ? format_g(miss) + (m.smoothing ? " m from there" : " m from its target")
                : std::string("at no finite point")) +
           "; a written map hits them within " + format_g(m.tolerance(worst)) +
           " m): the file was edited or damaged");
  };
  const auto check = [&](const std::string& what, const SplineMisses& m) {
    const Eigen::Index worst = worst_row(m);
    if (!(m.miss(worst) <= m.tolerance(worst))) fail(what, m, worst);
  };
  // A spline against its landmarks, then against what the fit makes of them (the landmark
  // check first: for most edits it says more, how far a landmark lands).
  const auto check_spline = [&](const ThinPlateSpline& spline, const Eigen::MatrixX3d& from,
                                const Eigen::MatrixX3d& to, const std::string& at,
                                const std::string& what) {
    const SplineParts& p = spline.parts();
    // A smoothing spline's weights pair with its sources row for row: another count of centres
    // is refused by name first (spline_misses reads the weights by the landmarks' rows).
    if (p.lambda != 0.0 && p.centres.rows() != from.rows()) require_spline_fit(p, from, to, r, at);
    check(what, spline_misses(spline, from, to, rows));
    require_spline_fit(p, from, to, r, at);
  };
  if (const FlowMap* flow = g.flow()) {
    const std::vector<ThinPlateSpline>& steps = flow->steps();
    const bool smoothing = std::any_of(steps.begin(), steps.end(), [](const ThinPlateSpline& s) {
      return s.parts().lambda != 0.0;
    });
    if (!smoothing) {  // the whole flow hits the landmarks to rounding
      SplineMisses m;
      m.miss = (g.evaluate(g.source()(rows, Eigen::all)) - g.target()(rows, Eigen::all))
                   .rowwise()
                   .norm();
      m.tolerance = Eigen::VectorXd::Constant(m.miss.size(), kLandmarkTolerance);
      check("the flow map", m);
    }
    const Eigen::MatrixX3d path = g.target() - g.source();
    const int K = static_cast<int>(steps.size());
    Eigen::MatrixX3d from = g.source();
    for (int k = 1; k <= K; ++k) {  // the path points as fit_flow computes them
      Eigen::MatrixX3d to =
          k == K ? g.target() : Eigen::MatrixX3d(g.source() + (double(k) / K) * path);
      check_spline(steps[std::size_t(k - 1)], from, to, "steps[" + std::to_string(k - 1) + "].",
                   "step " + std::to_string(k) + " of " + std::to_string(K) + " of the flow map");
      from = std::move(to);
    }
    return;
  }
  if (const ThinPlateSpline* tps = g.tps()) {
    check_spline(*tps, g.source(), g.target(), "", "the tps map");
    return;
  }
  SplineMisses m;
  m.miss =
      (g.evaluate(g.source()(rows, Eigen::all)) - g.target()(rows, Eigen::all)).rowwise().norm();
  m.tolerance = Eigen::VectorXd::Constant(m.miss.size(), kLandmarkTolerance);
  check("the " + std::string(map_model_name(g.model())) + " map", m);
  require_radial_fit(g.radial()->parts(), r);
}

// The slave planes a radial hull map's file may hold for the slave boundary it carries: the
// plane of every face of that boundary (as hull_planes makes them in the slave frame, from
// which `map` made them). A plane removed or added where no landmark direction sees it hits
// every landmark still (hostile pass 12: 27 of 174 single removals of one file were read), but
// the slave hull is then no longer the carried object's there. Compared only where the carried
// boundary is the one the landmarks were cast on (each slave landmark on it, to 1e-9): a
// boundary edited on its own is the clamp's to refuse (apply and replay --clamp), and without
// --clamp it is not used. A boundary of more faces than the pipeline keeps planes of
// (RadialHulls::kMaxSlavePlanes; it thins more to an inner polytope) is not compared.

std::optional<TriangleMesh> boundary_from_json(const json& j, const Reader& r);

void require_slave_planes_of_boundary(const RadialParts& parts, const TriangleMesh& boundary,
                                      const Reader& r) {
  const Eigen::MatrixX3d& stored = parts.hulls.slave_planes;
  // Each face's plane in the slave frame, as hull_planes makes them (without its convexity
  // tests, which the fit made: about 0.1 s for a mesh of 20,000 faces).
  const Eigen::MatrixX3d Q =
      (boundary.V.rowwise() - parts.slave.origin.transpose()).array().rowwise() /
      parts.slave.scale.transpose().array();
  Eigen::VectorXd offsets;
  const Eigen::MatrixX3d all = face_planes(Q, boundary.F, offsets);
  Eigen::MatrixX3d made(all.rows(), 3);
  Eigen::Index count = 0;
  for (Eigen::Index f = 0; f < all.rows(); ++f) {
    if (std::isnan(offsets(f))) continue;  // a degenerate triangle has no plane
    if (!(offsets(f) > 0.0)) return;       // not convex about the slave origin: not the fitted one
    made.row(count++) = all.row(f);
  }
  made.conservativeResize(count, 3);
  if (count == 0 || count > RadialHulls::kMaxSlavePlanes) return;
  // The slave landmarks on the carried boundary: max_f a_f . q = 1 for q in the slave frame.
  for (Eigen::Index i = 0; i < parts.target.rows(); ++i) {
    const Eigen::Vector3d q =
        (parts.target.row(i).transpose() - parts.slave.origin).cwiseQuotient(parts.slave.scale);
    if (!(std::abs((made * q).maxCoeff() - 1.0) <= 1e-9)) return;  // the boundary was edited
  }
  // Each plane of one set within a relative 1e-9 of a plane of the other: sorted by the first
  // coordinate, candidates lie within the tolerance of it.
  const double largest =
      std::max(stored.rowwise().norm().maxCoeff(), made.rowwise().norm().maxCoeff());
  const double tol = 1e-9 * largest;
  const auto covered = [tol](const Eigen::MatrixX3d& A, const Eigen::MatrixX3d& B) {
    std::vector<Eigen::Index> order(static_cast<std::size_t>(B.rows()));
    for (Eigen::Index i = 0; i < B.rows(); ++i) order[std::size_t(i)] = i;
    std::sort(order.begin(), order.end(),
              [&](Eigen::Index i, Eigen::Index k) { return B(i, 0) < B(k, 0); });
    for (Eigen::Index a = 0; a < A.rows(); ++a) {
      auto it = std::lower_bound(order.begin(), order.end(), A(a, 0) - tol,
                                 [&](Eigen::Index i, double v) { return B(i, 0) < v; });
      bool found = false;
      for (; it != order.end() && B(*it, 0) <= A(a, 0) + tol && !found; ++it)
        found = (B.row(*it) - A.row(a)).cwiseAbs().maxCoeff() <= tol;
      if (!found) return a;
    }
    return Eigen::Index(-1);
  };
  const Eigen::Index missing = covered(made, stored), extra = covered(stored, made);
  if (missing < 0 && extra < 0) return;
  r.fail(missing >= 0
             ? "field \"hulls.slave_planes\" lacks the plane of a face of the slave boundary the "
               "file carries: the file was edited or damaged"
             : "field \"hulls.slave_planes\" row " + std::to_string(extra) +
                   " is the plane of no face of the slave boundary the file carries: the file "
                   "was edited or damaged");
}

Mapping mapping_from_json(const json& j, const Reader& r) {
  Mapping g = [&]() -> Mapping {
    switch (model_of(j, r)) {
      case MapModel::Tps:
        return spline_from_json(j, r);
      case MapModel::Radial:
        return radial_from_json(j, r);
      case MapModel::Flow:
        return flow_from_json(j, r);
    }
    r.fail("unknown model");
  }();
  require_landmarks_hit(g, r);
  if (const RadialMap* radial = g.radial(); radial && !radial->parts().hulls.empty()) {
    if (const std::optional<TriangleMesh> boundary = boundary_from_json(j, r))
      require_slave_planes_of_boundary(radial->parts(), *boundary, r);
  }
  return g;
}

std::optional<TriangleMesh> boundary_from_json(const json& j, const Reader& r) {
  const auto it = j.find("slave_boundary");
  if (it == j.end() || it->is_null()) return std::nullopt;
  if (!it->is_object()) r.fail("field \"slave_boundary\" must be an object");
  TriangleMesh mesh;
  mesh.V = r.matrix(r.field(*it, "vertices", "slave_boundary."), "slave_boundary.vertices", -1);
  const json& faces = r.field(*it, "faces", "slave_boundary.");
  if (!faces.is_array() || faces.empty()) {
    r.fail("field \"slave_boundary.faces\" must be a non-empty array of [i, j, k] rows");
  }
  mesh.F.resize(Eigen::Index(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const json& row = faces[f];
    const std::string at = "slave_boundary.faces[" + std::to_string(f) + "]";
    if (!row.is_array() || row.size() != 3) r.fail("field \"" + at + "\" must be [i, j, k]");
    for (int c = 0; c < 3; ++c) {
      mesh.F(Eigen::Index(f), c) = r.index(row[std::size_t(c)], at, mesh.V.rows());
    }
  }
  return mesh;
}

std::string read_text(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw InputError("cannot open mapping file '" + path.string() +
                     "'; check the path (a spline fit or a map writes one)");
  }
  return read_input_file(path, "mapping file");
}

}  // namespace

Mapping parse_map(const std::string& text, const std::string& name) {
  const Reader r{name};
  return mapping_from_json(parse_mapping_json(text, r), r);
}

Mapping read_map(const std::filesystem::path& path) {
  return parse_map(read_text(path), path.string());
}

ThinPlateSpline parse_mapping(const std::string& text, const std::string& name) {
  const Reader r{name};
  const json j = parse_mapping_json(text, r);
  const MapModel model = model_of(j, r);
  if (model != MapModel::Tps) {
    throw InputError(name + ": holds a " + map_model_name(model) + " mapping (version " +
                     j["version"].dump() +
                     "), not a thin plate spline; read it with read_map "
                     "(mapping/mapping_file.h), which evaluates every model");
  }
  ThinPlateSpline g = spline_from_json(j, r);
  require_landmarks_hit(Mapping(g), r);  // as read_map: an edited or damaged spline is refused
  return g;
}

ThinPlateSpline read_mapping(const std::filesystem::path& path) {
  return parse_mapping(read_text(path), path.string());
}

std::string slave_boundary_json(const TriangleMesh& boundary) {
  const json j = {{"vertices", rows(boundary.V)}, {"faces", rows(boundary.F)}};
  return j.dump();
}

std::optional<TriangleMesh> parse_mapping_boundary(const std::string& text,
                                                   const std::string& name) {
  const Reader r{name};
  return boundary_from_json(parse_mapping_json(text, r), r);
}

MappingFile read_mapping_file(const std::filesystem::path& path) {
  const Reader r{path.string()};
  const json j = parse_mapping_json(read_text(path), r);
  return {mapping_from_json(j, r), boundary_from_json(j, r)};
}

std::optional<TriangleMesh> read_mapping_boundary(const std::filesystem::path& path) {
  return parse_mapping_boundary(read_text(path), path.string());
}

}  // namespace workspan
