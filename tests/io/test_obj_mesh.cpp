// SPDX-License-Identifier: GPL-3.0-or-later
// OBJ meshes, read by workspan's own reader (read_obj_soup, io/mesh_check.h): doubles kept,
// every corner form and negative indices, the vertex forms assimp read, and every fault
// refused with its line and column.
#include <catch2/catch.hpp>

#include <string>

#include "common/error.h"
#include "io/mesh_check.h"
#include "io/mesh_io.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using workspan::MeshSoup;
using workspan::test::ScratchDir;
using workspan::test::write_text;
using workspan::test::written_mesh_error;

namespace {

const std::string kVertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
const std::string kFaces = "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

}  // namespace

TEST_CASE("obj mesh: coordinates are read as doubles, every corner form and negative indices",
          "[io][mesh][obj]") {
  ScratchDir dir;
  // 0.1 and 1/3 need all 17 digits; assimp rounded them to float.
  write_text(dir / "d.obj",
             "# a comment\no thing\nmtllib none.mtl\nv 0.1 0.33333333333333331 -2.5e-3\n"
             "v 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvn 0 0 1\ng part\nusemtl red\ns off\n"
             "f 1/1 2/2 3/1\nf 1//1 -2//-1 -1//1\nf -3/1/1 2/-1/-1 3/2/1 # tail\r\n");
  const MeshSoup soup = workspan::read_obj_soup(dir / "d.obj");
  REQUIRE(soup.polygons.size() == 3);
  CHECK(soup.points[0] == std::array<double, 3>{0.1, 1.0 / 3.0, -2.5e-3});
  // One point per corner, in face order; -2 and -1 are the second and third vertex.
  CHECK(soup.points.size() == 9);
  for (const std::size_t k : {0, 3, 6}) CHECK(soup.points[k] == soup.points[0]);
  CHECK(soup.points[4] == std::array<double, 3>{1, 0, 0});
  CHECK(soup.points[5] == std::array<double, 3>{0, 1, 0});
  const workspan::TriangleMesh m = workspan::read_mesh(dir / "d.obj");
  CHECK(m.V.rows() == 3);
  CHECK(m.V(0, 0) == 0.1);
  CHECK(m.V(0, 1) == 1.0 / 3.0);

  // x y z w divides by w, as assimp did; x y z r g b skips the colour.
  write_text(dir / "w.obj", "v 2 4 6 2\nv 1 0 0 0.5 0.5 0.5\nv 0 1 0\nv 0 0 1 1\n" + kFaces);
  const MeshSoup w = workspan::read_obj_soup(dir / "w.obj");
  CHECK(w.points[0] == std::array<double, 3>{1, 2, 3});
  CHECK(w.points[2] == std::array<double, 3>{1, 0, 0});
  // Points and polylines (and lines whose first word starts with p or l) add no triangle; a
  // polygon is a fan of triangles; a first word starting with f is a face, as to assimp.
  write_text(dir / "p.obj", kVertices + "p 1 2\nl 1 2 3\nlx 3 4\nf 1 2 3 4 2\nfo 1 4 3\n");
  const MeshSoup p = workspan::read_obj_soup(dir / "p.obj");
  CHECK(p.polygons.size() == 2);
  CHECK(p.polygons[0].size() == 5);
  CHECK(workspan::read_mesh(dir / "p.obj").F.rows() == 4);
}

TEST_CASE("obj mesh: a malformed vertex or face is refused at its line and column",
          "[io][mesh][obj]") {
  ScratchDir dir;
  const auto error = [&](const std::string& name, const std::string& text) {
    return written_mesh_error(dir / name, text);
  };
  CHECK_THAT(
      error("five.obj", "v 0 0 0 1 1\n" + kVertices + kFaces),
      Contains("five.obj:1:9:") && Contains("x y z w or x y z r g b") && Contains("5 values"));
  CHECK_THAT(error("seven.obj", kVertices + "v 1 2 3 0.1 0.2 0.3 1\n" + kFaces),
             Contains("seven.obj:5:9:") && Contains("7 values"));
  CHECK_THAT(error("zero.obj", "v 1 2 3 0\n" + kVertices + kFaces),
             Contains("zero.obj:1:9:") && Contains("'0' is not a weight w"));
  CHECK_THAT(error("word.obj", "v 1 2 3 junk\n" + kVertices + kFaces),
             Contains("word.obj:1:9:") && Contains("'junk'"));
  CHECK_THAT(error("huge.obj", "v 1e300 2 3 1e-300\n" + kVertices + kFaces),
             Contains("huge.obj:1:") && Contains("divided by its weight w is not finite"));
  CHECK_THAT(error("two.obj", "v 1 2\n" + kVertices + kFaces),
             Contains("two.obj:1:1:") && Contains("three coordinates"));
  CHECK_THAT(error("nan.obj", kVertices + "v 1 nan 3\n" + kFaces),
             Contains("nan.obj:5:5:") && Contains("'nan'"));
  CHECK_THAT(error("back.obj", kVertices + "f 1 2 -5\n"),
             Contains("back.obj:5:7:") && Contains("face index '-5'") && Contains("4 vertices"));
  CHECK_THAT(error("short.obj", kVertices + "f 1 2\n"),
             Contains("short.obj:5:1:") && Contains("at least three"));
  CHECK_THAT(error("plus.obj", kVertices + "f 1 2 +-3\n"), Contains("plus.obj:5:7:"));
  CHECK_THAT(error("nul.obj", kVertices + std::string("f 1 2 3\0\n", 9) + kFaces),
             Contains("nul.obj:5:8:") && Contains("NUL"));
}
