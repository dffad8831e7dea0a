// SPDX-License-Identifier: GPL-3.0-or-later
// PLY meshes, read by workspan's own PLY parser (read_ply_soup, io/mesh_check.h): the same
// points and polygons as CGAL's PLY reader, which read them before, on every variant CGAL read;
// the index types CGAL refused; and every fault refused with its line and column or byte.
#include <catch2/catch.hpp>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/PLY.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "common/error.h"
#include "io/mesh_check.h"
#include "io/mesh_io.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using workspan::MeshSoup;
using workspan::test::error_of;
using workspan::test::ScratchDir;
using workspan::test::write_text;

namespace {

/// How a test PLY file is written.
struct Variant {
  std::string format = "ascii";  ///< or binary_little_endian, binary_big_endian
  std::string coordinate = "float";
  std::string count = "uchar";
  std::string index = "int";
  std::string vertex = "vertex";        ///< or vertices
  std::string face = "face";            ///< or faces
  std::string list = "vertex_indices";  ///< or vertex_index
  bool colours = false;                 ///< uchar red, green, blue on vertices and faces
  bool extra = false;                   ///< a normal around x, y, z and an element between
  bool faces_first = false;             ///< the face element before the vertices
};

/// Appends `value` as the PLY type `type` (ascii: shortest round-trip text, 17 digits).
void put(std::string& out, const Variant& v, const std::string& type, double value) {
  if (v.format == "ascii") {
    char text[40];
    if (type == "float" || type == "double") {
      std::snprintf(text, sizeof text, "%.17g ", value);
    } else {
      std::snprintf(text, sizeof text, "%lld ", static_cast<long long>(value));
    }
    out += text;
    return;
  }
  unsigned char b[8];
  std::size_t n = 0;
  const auto bytes = [&](auto x) {
    n = sizeof x;
    std::memcpy(b, &x, n);
  };
  if (type == "float") bytes(static_cast<float>(value));
  if (type == "double") bytes(value);
  if (type == "uchar") bytes(static_cast<std::uint8_t>(value));
  if (type == "char") bytes(static_cast<std::int8_t>(value));
  if (type == "ushort") bytes(static_cast<std::uint16_t>(value));
  if (type == "short") bytes(static_cast<std::int16_t>(value));
  if (type == "uint") bytes(static_cast<std::uint32_t>(value));
  if (type == "int") bytes(static_cast<std::int32_t>(value));
  if (n == 0) FAIL("unknown PLY type " << type);
  const bool big = v.format == "binary_big_endian";
  if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + n);
  out.append(reinterpret_cast<const char*>(b), n);
}

/// A closed-looking soup of `n` random points (17-digit coordinates) and triangles and quads.
std::string ply_file(const Variant& v, std::mt19937_64& rng, int n = 30) {
  std::uniform_real_distribution<double> coordinate(-2.0, 2.0);
  std::uniform_int_distribution<int> corner(0, n - 1);
  std::string vertices, faces;
  const int face_count = 2 * n;
  for (int i = 0; i < n; ++i) {
    if (v.extra) put(vertices, v, "float", coordinate(rng));
    for (int c = 0; c < 3; ++c) put(vertices, v, v.coordinate, coordinate(rng) / 3.0);
    if (v.colours)
      for (int c = 0; c < 3; ++c) put(vertices, v, "uchar", 10 * c + i % 7);
    if (v.extra) put(vertices, v, "double", coordinate(rng));
    if (v.format == "ascii") vertices += "\n";
  }
  for (int f = 0; f < face_count; ++f) {
    const int corners = 3 + f % 2;
    put(faces, v, v.count, corners);
    for (int c = 0; c < corners; ++c) put(faces, v, v.index, corner(rng));
    if (v.colours)
      for (int c = 0; c < 3; ++c) put(faces, v, "uchar", 200 + c);
    if (v.format == "ascii") faces += "\n";
  }
  std::string head = "ply\nformat " + v.format + " 1.0\ncomment a test\n";
  std::string vertex_head = "element " + v.vertex + " " + std::to_string(n) + "\n";
  if (v.extra) vertex_head += "property float nx\n";
  for (const char* c : {"x", "y", "z"}) vertex_head += "property " + v.coordinate + " " + c + "\n";
  if (v.colours) vertex_head += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (v.extra) vertex_head += "property double ny\n";
  std::string face_head = "element " + v.face + " " + std::to_string(face_count) +
                          "\nproperty list " + v.count + " " + v.index + " " + v.list + "\n";
  if (v.colours) face_head += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  std::string between, between_body;
  if (v.extra) {
    between = "element camera 1\nproperty float view\nproperty list uchar double matrix\n";
    put(between_body, v, "float", 0.5);
    put(between_body, v, "uchar", 2);
    put(between_body, v, "double", 1.0 / 3.0);
    put(between_body, v, "double", -7.0);
    if (v.format == "ascii") between_body += "\n";
  }
  if (v.faces_first)
    return head + face_head + between + vertex_head + "end_header\n" + faces + between_body +
           vertices;
  return head + vertex_head + between + face_head + "end_header\n" + vertices + between_body +
         faces;
}

/// What CGAL's PLY reader (CGAL 5.5, as io/mesh_io.cpp called it) reads from `path`.
MeshSoup cgal_soup(const std::filesystem::path& path) {
  using Point = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;
  std::ifstream in(path, std::ios::binary);
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  REQUIRE(CGAL::IO::read_PLY(in, points, polygons, CGAL::parameters::verbose(false)));
  MeshSoup soup;
  for (const Point& p : points) soup.points.push_back({p.x(), p.y(), p.z()});
  soup.polygons = polygons;
  return soup;
}

bool bit_equal(const MeshSoup& a, const MeshSoup& b) {
  return a.points.size() == b.points.size() && a.polygons == b.polygons &&
         std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(a.points[0])) == 0;
}

}  // namespace

TEST_CASE("ply mesh: every variant CGAL's reader read reads bit for bit as it did",
          "[io][mesh][ply]") {
  ScratchDir dir;
  std::mt19937_64 rng(12);
  int files = 0;
  for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
    for (const char* coordinate : {"float", "double"}) {
      for (const auto& [count, index] : {std::pair{"uchar", "int"}, std::pair{"uchar", "uint"},
                                         std::pair{"int", "int"}, std::pair{"short", "uint"}}) {
        for (int shape = 0; shape < 4; ++shape) {
          Variant v;
          v.format = format;
          v.coordinate = coordinate;
          v.count = count;
          v.index = index;
          v.colours = shape == 1;
          v.extra = shape == 2;
          v.faces_first = shape == 3;
          if (shape == 3) {
            v.vertex = "vertices";
            v.face = "faces";
            v.list = "vertex_index";
          }
          const auto path = dir / ("v" + std::to_string(files++) + ".ply");
          write_text(path, ply_file(v, rng));
          CAPTURE(format, coordinate, count, index, shape);
          const MeshSoup ours = workspan::read_ply_soup(path);
          CHECK(bit_equal(ours, cgal_soup(path)));
          CHECK(ours.points.size() == 30);
          CHECK(ours.polygons.size() == 60);
          CHECK(workspan::read_mesh(path).F.rows() == 90);  // 30 triangles and 30 quads
        }
      }
    }
  }
  // An ascii float is rounded to float, as CGAL rounded it; a double is kept.
  write_text(dir / "round.ply",
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty double y\n"
             "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
             "end_header\n0.1 0.1 1e-3\n1 0 0\n0 1 0\n3 0 1 2\n");
  const MeshSoup round = workspan::read_ply_soup(dir / "round.ply");
  CHECK(round.points[0][0] == static_cast<double>(0.1f));
  CHECK(round.points[0][1] == 0.1);
  CHECK(round.points[0][2] == static_cast<double>(1e-3f));
  CHECK(bit_equal(round, cgal_soup(dir / "round.ply")));
}

TEST_CASE("ply mesh: indices of the integer types CGAL refused are read", "[io][mesh][ply]") {
  ScratchDir dir;
  for (const char* index : {"uchar", "ushort", "char", "short"}) {
    CAPTURE(index);
    for (const char* format : {"ascii", "binary_big_endian"}) {
      Variant with_int, with_other;
      with_int.format = with_other.format = format;
      with_other.index = index;
      std::mt19937_64 a(3), b(3);
      write_text(dir / "int.ply", ply_file(with_int, a));
      write_text(dir / "other.ply", ply_file(with_other, b));
      CHECK(bit_equal(workspan::read_ply_soup(dir / "other.ply"),
                      workspan::read_ply_soup(dir / "int.ply")));
    }
  }
  // vertex_indices of int first, as CGAL chose, even when vertex_index comes first.
  write_text(dir / "two.ply",
             "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
             "property float z\nelement face 1\nproperty list uchar uchar vertex_index\n"
             "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
             "3 0 1 2 3 1 2 3\n");
  CHECK(workspan::read_ply_soup(dir / "two.ply").polygons ==
        std::vector<std::vector<std::size_t>>{{1, 2, 3}});
  // A coordinate the vertices lack is 0, as it was to CGAL.
  write_text(dir / "flat.ply",
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
             "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
             "0 0\n1 0\n0 1\n3 0 1 2\n");
  const MeshSoup flat = workspan::read_ply_soup(dir / "flat.ply");
  CHECK(flat.points[1] == std::array<double, 3>{1, 0, 0});
  CHECK(bit_equal(flat, cgal_soup(dir / "flat.ply")));
}

TEST_CASE("ply mesh: a bad index, coordinate or face list is refused at its place",
          "[io][mesh][ply]") {
  ScratchDir dir;
  const std::string head =
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\n";
  const auto ascii = [&](const std::string& name, const std::string& list,
                         const std::string& body) {
    write_text(dir / name, "ply\nformat ascii 1.0\n" + head + list + "end_header\n" + body);
    return error_of([&] { workspan::read_mesh(dir / name); });
  };
  const std::string list = "property list uchar int vertex_indices\n";
  const std::string vertices = "0 0 0\n1 0 0\n0 1 0\n";
  CHECK_THAT(ascii("past.ply", list, vertices + "3 0 1 3\n"), Contains("past.ply:13:4:") &&
                                                                  Contains("vertex index 3") &&
                                                                  Contains("3 vertices (0 to 2)"));
  CHECK_THAT(ascii("neg.ply", list, vertices + "3 0 -1 2\n"),
             Contains("neg.ply:13:3:") && Contains("vertex index -1"));
  CHECK_THAT(ascii("none.ply", "property list uchar int corners\n", vertices + "3 0 1 2\n"),
             Contains("none.ply:7:") && Contains("element 'face'") &&
                 Contains("no list property 'vertex_indices'"));
  CHECK_THAT(
      ascii("float.ply", "property list uchar float vertex_indices\n", vertices + "3 0 1 2\n"),
      Contains("float.ply:8:") && Contains("'vertex_indices'") &&
          Contains("integer vertex indices"));
  CHECK_THAT(ascii("scalar.ply", "property int vertex_indices\n", vertices + "3\n"),
             Contains("scalar.ply:8:") && Contains("is int"));
  // No vertices at all: every index is past them.
  write_text(dir / "empty.ply",
             "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
             "property float z\nelement face 1\n" +
                 list + "end_header\n3 0 1 2\n");
  CHECK_THAT(error_of([&] { workspan::read_mesh(dir / "empty.ply"); }),
             Contains("empty.ply:10:2:") && Contains("the file's 0 vertices;"));

  // Binary: the byte of the value at fault.
  const auto binary = [&](const std::string& name, float z, std::int32_t last, std::uint8_t n) {
    std::string body;
    Variant v;
    v.format = "binary_little_endian";
    for (int i = 0; i < 3; ++i) {
      for (int c = 0; c < 3; ++c) put(body, v, "float", i == 2 && c == 2 ? z : c == i ? 1 : 0);
    }
    put(body, v, "uchar", n);
    for (const std::int32_t i : {0, 1, last}) put(body, v, "int", i);
    write_text(dir / name,
               "ply\nformat binary_little_endian 1.0\n" + head + list + "end_header\n" + body);
    return error_of([&] { workspan::read_mesh(dir / name); });
  };
  const std::size_t body =
      std::string("ply\nformat binary_little_endian 1.0\nend_header\n").size() + head.size() +
      list.size();
  CHECK(binary("ok.ply", 0, 2, 3).empty());
  CHECK_THAT(
      binary("nan.ply", std::numeric_limits<float>::quiet_NaN(), 2, 3),
      Contains("nan.ply': byte " + std::to_string(body + 32) + " (vertex 3, property 'z'):") &&
          Contains("not a finite number"));
  CHECK_THAT(binary("far.ply", 0, 70000, 3),
             Contains("far.ply': byte " + std::to_string(body + 36 + 1 + 8) +
                      " (face 1, list 'vertex_indices'):") &&
                 Contains("vertex index 70000"));
  CHECK_THAT(binary("long.ply", 0, 2, 200),
             Contains("long.ply': byte " + std::to_string(body + 36) + " (face 1, list") &&
                 Contains("length 200") && Contains("past the end of the file"));
}
