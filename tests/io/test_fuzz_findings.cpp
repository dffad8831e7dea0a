// SPDX-License-Identifier: GPL-3.0-or-later
// What the fuzz targets (tests/fuzz/) found in the readers: each input is refused with one
// message naming the file and the fault. The reproducers themselves are replayed by the
// fuzz_replay_<target> tests (tests/fuzz/crashes/<target>/).
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "common/error.h"
#include "io/mesh_io.h"
#include "io/points.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using workspan::InputError;
using workspan::test::error_of;
using workspan::test::ScratchDir;
using workspan::test::write_text;

namespace {

std::string mesh_error(const std::filesystem::path& p) {
  try {
    workspan::read_mesh(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const std::string kTetrahedronBody =
    "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

}  // namespace

TEST_CASE("fuzz findings: a PLY mesh with coordinates CGAL cannot read is refused, naming them",
          "[io][hardening]") {
  ScratchDir dir;
  const auto ply = [&](const std::string& name, const std::string& z_type,
                       const std::string& more = "") {
    write_text(dir / name,
               "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
               "property float y\nproperty " +
                   z_type + " z\n" + more +
                   "element face 4\nproperty list uchar int vertex_indices\n"
                   "end_header\n" +
                   kTetrahedronBody);
    return mesh_error(dir / name);
  };
  CHECK_THAT(ply("u16.ply", "uint16"), Contains("u16.ply") && Contains("'z'") &&
                                           Contains("ushort") && Contains("float or double"));
  CHECK_THAT(ply("i.ply", "int"), Contains("'z'") && Contains("int"));
  CHECK(ply("d.ply", "double").empty());
  // A colour channel of another type than its siblings.
  write_text(dir / "c.ply",
             "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
             "property float z\nproperty uchar red\nproperty float green\nproperty uchar g\n"
             "property uchar blue\nelement face 4\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n0 1 0 1 1 1 1\n0 0 1 1 1 1 1\n"
             "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  CHECK_THAT(mesh_error(dir / "c.ply"), Contains("'green'") && Contains("uchar"));
}

TEST_CASE("fuzz findings: OBJ lines assimp reads by their first character have valid indices",
          "[io][hardening]") {
  // assimp reads 'fX ...' as a face and 'p' / 'l' lines as points and polylines; an index out
  // of range there leaked inside assimp (tests/fuzz/crashes/obj/).
  ScratchDir dir;
  const std::string box =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\ng x\n";
  for (const char* line : {"fX 2 3 62", "p 1 2 62", "l 1 62"}) {
    CAPTURE(line);
    write_text(dir / "bad.obj", box + line + "\n");
    CHECK_THAT(mesh_error(dir / "bad.obj"), Contains("bad.obj:10") && Contains("'62'"));
  }
  write_text(dir / "ok.obj", box + "l 1 2\np 3\n");
  CHECK(mesh_error(dir / "ok.obj").empty());
}

TEST_CASE("fuzz findings: OFF headers and faces assimp misreads are refused", "[io][hardening]") {
  ScratchDir dir;
  const auto off = [&](const std::string& name, const std::string& text) {
    write_text(dir / name, text);
    return mesh_error(dir / name);
  };
  CHECK_THAT(off("glued.off", "OFF4#x\n4 4 0\n" + kTetrahedronBody),
             Contains("glued.off:1:1") && Contains("'OFF4#x'"));
  CHECK_THAT(off("n.off", "nOFF\n3\n4 4 0\n" + kTetrahedronBody), Contains("nOFF"));
  CHECK_THAT(off("ten.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n10 0 1 2 3 0 1 2 3 0 1\n"),
             Contains("ten.off:7:1") && Contains("at most 9"));
  CHECK_THAT(off("w.off",
                 "4OFF\n4 4 0\n0 0 0 1\n1 0 0 0\n0 1 0 1\n0 0 1 1\n3 0 2 1\n3 0 1 3\n"
                 "3 0 3 2\n3 1 2 3\n"),
             Contains("w.off:4:7") && Contains("homogeneous"));
  CHECK(off("ok.off", "OFF\n4 4 0\n" + kTetrahedronBody).empty());
  CHECK(off("c.off",
            "COFF\n4 4 0\n0 0 0 1 0 0 1\n1 0 0 1 0 0 1\n0 1 0 1 0 0 1\n0 0 1 1 0 0 1\n"
            "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
            .empty());
}

TEST_CASE("fuzz findings: ASCII STL numbers split over lines are refused, naming the place",
          "[io][hardening]") {
  ScratchDir dir;
  write_text(dir / "split.stl",
             "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\n0\n"
             "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n");
  CHECK_THAT(mesh_error(dir / "split.stl"),
             Contains("split.stl:6:1") && Contains("on the line of their keyword"));
  write_text(dir / "normal.stl",
             "solid t\nfacet\nnormal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
             "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n");
  CHECK_THAT(mesh_error(dir / "normal.stl"),
             Contains("normal.stl:3") && Contains("on the line of 'facet'"));
}

TEST_CASE("fuzz findings: a PLY element count the rest of the file cannot hold is refused at once",
          "[io][hardening]") {
  // tests/fuzz/crashes/ply_points/timeout-*: 'element f 177777777777' without properties before
  // the vertices; the binary point reader looped over its instances (23 s in the fuzz build).
  ScratchDir dir;
  const std::string vertex =
      "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n" +
      std::string(12, '\0');
  const auto error = [&](const std::string& name, const std::string& head) {
    write_text(dir / name, "ply\nformat binary_little_endian 1.0\n" + head + vertex);
    return error_of([&] { workspan::read_point_file(dir / name); });
  };
  CHECK_THAT(error("f.ply", "element f 177777777777\n"),
             Contains("f.ply") && Contains("element 'f'") && Contains("177777777777") &&
                 Contains("12 bytes"));
  CHECK_THAT(error_of([&] { workspan::check_ply_header(dir / "f.ply"); }), Contains("element 'f'"));
  CHECK_THAT(error_of([&] { workspan::read_mesh(dir / "f.ply"); }), Contains("element 'f'"));
  // Counted with the sizes of the properties: two vertices of 12 bytes need 24.
  write_text(dir / "v.ply",
             "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
             "property float y\nproperty float z\nend_header\n" +
                 std::string(23, '\0'));
  CHECK_THAT(error_of([&] { workspan::read_point_file(dir / "v.ply"); }),
             Contains("element 'vertex'") && Contains("at least 12 bytes") &&
                 Contains("23 bytes") && Contains("truncated"));
  // Counts that fit are read as before.
  CHECK(error("ok.ply", "element f 12\n").empty());
  CHECK(workspan::read_point_file(dir / "ok.ply").positions.rows() == 1);
}

TEST_CASE("fuzz findings: ASCII PLY values CGAL's reader would split or misread are refused",
          "[io][hardening]") {
  // tests/fuzz/crashes/ply_mesh/length-error-number-split-at-sign.ply: CGAL reads ascii values
  // with `>>`, "0.1-0.1" as two doubles; the check took one token, the two fell out of step and
  // CGAL threw std::length_error on a negative int16 list length.
  ScratchDir dir;
  const auto ply = [&](const std::string& name, const std::string& head, const std::string& body,
                       const std::string& list = "uchar int") {
    write_text(dir / name, "ply\n" + head +
                               "element vertex 4\nproperty double x\nproperty double y\n"
                               "property double z\nelement face 4\nproperty list " +
                               list + " vertex_indices\nend_header\n" + body);
    return mesh_error(dir / name);
  };
  const std::string fmt = "format ascii 1.0\n";
  const std::string faces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  CHECK_THAT(ply("sign.ply", fmt, "0 0 0\n1 0 0\n0.1-0.1 1 0\n0 0 1\n" + faces),
             Contains("sign.ply:12:1") && Contains("'0.1-0.1'") && Contains("double"));
  CHECK_THAT(
      ply("dot.ply", fmt, "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1.0\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"),
      Contains("dot.ply:14:4") && Contains("'1.0'") && Contains("int"));
  CHECK_THAT(ply("more.ply", fmt, "0 0 0\n1 0 0 7\n0 1 0\n0 0 1\n" + faces),
             Contains("more.ply:11:4") && Contains("4 values"));
  CHECK_THAT(ply("range.ply", fmt, "0 0 0\n1 0 0\n0 1 0\n0 0 1\n300 0 2 1\n" + faces),
             Contains("range.ply:14:1") && Contains("'300'") && Contains("uchar"));
  CHECK_THAT(ply("neg.ply", fmt, "0 0 0\n1 0 0\n0 1 0\n0 0 1\n-3 0 2 1\n" + faces, "short int"),
             Contains("neg.ply:14:1") && Contains("whole length"));
  // The header too: CGAL reads a count with `>> size_t` ("4e0" is 4 here, 4 then junk there)
  // and takes line 2 as the format line whatever it says.
  write_text(dir / "e.ply", "ply\nformat ascii 1.0\nelement vertex 4e0\nend_header\n");
  CHECK_THAT(mesh_error(dir / "e.ply"), Contains("e.ply:3") && Contains("in digits"));
  CHECK_THAT(ply("fmt.ply", "comment ascii 1.0\nformat binary_little_endian 1.0\n", faces),
             Contains("fmt.ply:2") && Contains("second line must be the format line"));
  // What `>>` reads whole is read: signs, a bare point, exponents, CRLF line ends.
  CHECK(ply("ok.ply", fmt,
            "+0 -0 0.\r\n1e0 .0 -0\n0 1.0E+0 0\n\n0 0 +1\n3 0 2 1\n3 +0 1 3\n3 0 3 2\n3 1 2 3\n")
            .empty());
}

TEST_CASE("fuzz findings: the words after an ASCII STL solid's name are read as assimp reads them",
          "[io][hardening]") {
  // tests/fuzz/crashes/stl_ascii/leak-facet-after-solid-name.stl: assimp takes one word after
  // 'solid' as the name and acts on a 'facet' after it; the check skipped the whole line as the
  // name, so assimp parsed a broken facet there, failed and leaked.
  ScratchDir dir;
  const std::string facet =
      "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
      "endfacet\n";
  write_text(dir / "leak.stl", "solid b facet normal 0. -5.15dfacet\nendsolid box\n");
  CHECK_THAT(mesh_error(dir / "leak.stl"), Contains("leak.stl:1:") && Contains("'-5.15dfacet'"));
  write_text(dir / "vertex.stl", "solid b part vertex 1 2 3\n" + facet + "endsolid b\n");
  CHECK_THAT(mesh_error(dir / "vertex.stl"), Contains("vertex.stl:1:") && Contains("'vertex'"));
  write_text(dir / "long.stl", "solid " + std::string(1024, 'n') + "\n" + facet + "endsolid\n");
  CHECK_THAT(mesh_error(dir / "long.stl"), Contains("long.stl:1:7") && Contains("1024 bytes"));
  // Names of several words assimp reads past, and a whole facet on the solid's line, are read.
  write_text(dir / "words.stl", "solid my part, v2 (normal outer loop)\n" + facet + "endsolid\n");
  CHECK(mesh_error(dir / "words.stl").empty());
  CHECK(workspan::read_mesh(dir / "words.stl").F.rows() == 1);
  write_text(dir / "inline.stl",
             "solid b facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
             "endloop\nendfacet\n" +
                 facet + "endsolid b\n");
  CHECK(mesh_error(dir / "inline.stl").empty());
  CHECK(workspan::read_mesh(dir / "inline.stl").F.rows() >= 1);
}
