// SPDX-License-Identifier: GPL-3.0-or-later
#include "tps/mapping_file.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.h"

namespace workspan {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "workspan-mapping";
constexpr int kVersion = 1;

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

struct Reader {
  const std::string& name;

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(name + ": " + what +
                     "; write it again with 'workspan tps fit' or 'workspan map'");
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

}  // namespace

std::string mapping_json(const ThinPlateSpline& spline, const std::string& extra_json) {
  const SplineParts& p = spline.parts();
  json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["units"] = "m";
  j["kernel"] = kernel_name(p.kernel);
  j["support"] = p.support;
  j["lambda"] = p.lambda;
  j["normalisation"] = {{"centre", {p.centre.x(), p.centre.y(), p.centre.z()}}, {"scale", p.scale}};
  j["landmarks"] = {{"source", rows(p.source)}, {"target", rows(p.target)}};
  j["centres"] = rows(p.centres);
  j["weights"] = rows(p.weights);
  j["affine"] = rows(p.affine);
  j["condition"] = number(p.condition);
  j["bending_energy"] = number(spline.bending_energy());
  if (!extra_json.empty()) {
    const json extra = json::parse(extra_json);
    if (!extra.is_object()) throw InputError("extra mapping fields must be a JSON object");
    for (const auto& [key, value] : extra.items()) {
      if (j.contains(key)) throw InputError("extra mapping field \"" + key + "\" is reserved");
      j[key] = value;
    }
  }
  // nlohmann writes doubles in a shortest form that reads back exactly (round trip).
  return j.dump(1) + "\n";
}

void write_mapping(const std::filesystem::path& path, const ThinPlateSpline& spline,
                   const std::string& extra_json) {
  const std::string text = mapping_json(spline, extra_json);
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.flush();
  if (!out) throw InputError("cannot write mapping file '" + path.string() + "'");
}

namespace {

// The file's JSON, checked to be a workspan mapping of a version this reader knows.
json parse_mapping_json(const std::string& text, const Reader& r) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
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
  const json& version = r.field(j, "version", "");
  if (!version.is_number_integer() || version.get<long long>() != kVersion) {
    r.fail("mapping file version " + version.dump() + " is not supported (this workspan reads " +
           "version " + std::to_string(kVersion) + ")");
  }
  return j;
}

ThinPlateSpline spline_from_json(const json& j, const Reader& r) {
  const json& units = r.field(j, "units", "");
  if (units != "m") r.fail("field \"units\" must be \"m\" (metres)");
  SplineParts p;
  const json& kernel = r.field(j, "kernel", "");
  if (!kernel.is_string() || !parse_kernel(kernel.get<std::string>().c_str(), p.kernel)) {
    r.fail("field \"kernel\" must be \"paper\", \"biharmonic\" or \"wendland\"");
  }
  p.support = r.finite(r.field(j, "support", ""), "support");
  p.lambda = r.finite(r.field(j, "lambda", ""), "lambda");
  if (p.kernel == Kernel::Wendland && !(p.support > 0.0)) r.fail("wendland support must be > 0");
  if (p.lambda < 0.0) r.fail("lambda must be >= 0");
  const json& norm = r.field(j, "normalisation", "");
  if (!norm.is_object()) r.fail("field \"normalisation\" must be an object");
  const json& centre = r.field(norm, "centre", "normalisation.");
  if (!centre.is_array() || centre.size() != 3)
    r.fail("\"normalisation.centre\" must be [x, y, z]");
  for (int d = 0; d < 3; ++d)
    p.centre(d) = r.finite(centre[std::size_t(d)], "normalisation.centre");
  p.scale = r.finite(r.field(norm, "scale", "normalisation."), "normalisation.scale");
  if (!(p.scale > 0.0)) r.fail("\"normalisation.scale\" must be > 0");
  const json& landmarks = r.field(j, "landmarks", "");
  if (!landmarks.is_object()) r.fail("field \"landmarks\" must be an object");
  p.source = r.matrix(r.field(landmarks, "source", "landmarks."), "landmarks.source", -1);
  p.target =
      r.matrix(r.field(landmarks, "target", "landmarks."), "landmarks.target", p.source.rows());
  p.centres = r.matrix(r.field(j, "centres", ""), "centres", -1);
  p.weights = r.matrix(r.field(j, "weights", ""), "weights", p.centres.rows());
  p.affine = r.matrix(r.field(j, "affine", ""), "affine", 4);
  p.condition = r.optional_number(j, "condition");
  p.bending_energy = r.optional_number(j, "bending_energy");
  return ThinPlateSpline(std::move(p));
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
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError("cannot open mapping file '" + path.string() +
                     "'; check the path (write one with 'workspan tps fit' or 'workspan map')");
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  return buf.str();
}

}  // namespace

ThinPlateSpline parse_mapping(const std::string& text, const std::string& name) {
  const Reader r{name};
  return spline_from_json(parse_mapping_json(text, r), r);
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
  return {spline_from_json(j, r), boundary_from_json(j, r)};
}

std::optional<TriangleMesh> read_mapping_boundary(const std::filesystem::path& path) {
  return parse_mapping_boundary(read_text(path), path.string());
}

}  // namespace workspan
