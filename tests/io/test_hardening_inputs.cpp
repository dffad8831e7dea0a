// SPDX-License-Identifier: GPL-3.0-or-later
// Hostile inputs (issue 14): each reader refuses, with one message naming the file and the
// place, what once crashed it, hung it or was read as something else.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/csv.h"
#include "common/error.h"
#include "common/input.h"
#include "io/mesh_io.h"
#include "io/points.h"
#include "mapping/mapping_file.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using workspan::InputError;
using workspan::test::error_of;
using workspan::test::point_error;
using workspan::test::ScratchDir;
using workspan::test::write_text;
using workspan::test::written_mesh_error;

namespace {

const std::string kPlyHead = "ply\nformat ascii 1.0\nelement vertex 2\n";

}  // namespace

TEST_CASE("hardening: a PLY property or element declared twice is refused", "[io][hardening]") {
  ScratchDir dir;
  write_text(dir / "dup.ply", kPlyHead +
                                  "property double x\nproperty double x\nproperty double y\n"
                                  "property double z\nend_header\n1 2 3 4\n5 6 7 8\n");
  CHECK_THAT(point_error(dir / "dup.ply"),
             Contains("dup.ply:5") && Contains("'x'") && Contains("declared twice"));
  // Binary: the same header once crashed the binary path too.
  write_text(dir / "dupb.ply",
             "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float z\n"
             "property float x\nproperty float y\nproperty float z\nend_header\n" +
                 std::string(16, '\0'));
  CHECK_THAT(point_error(dir / "dupb.ply"), Contains("dupb.ply:7") && Contains("declared twice"));
  write_text(dir / "dupe.ply", kPlyHead +
                                   "property double x\nproperty double y\nproperty double z\n"
                                   "element vertex 1\nproperty double x\nend_header\n1 2 3\n");
  CHECK_THAT(point_error(dir / "dupe.ply"), Contains("dupe.ply:7") && Contains("element"));
  // Meshes go through CGAL's reader, which the header check now guards.
  write_text(dir / "mesh.ply",
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
             "property double y\nproperty double z\nelement face 1\n"
             "property list uchar int vertex_indices\nend_header\n0 0 0 0\n1 0 0 0\n0 1 0 0\n"
             "3 0 1 2\n");
  CHECK_THAT(error_of([&] { workspan::read_mesh(dir / "mesh.ply"); }),
             Contains("mesh.ply:6") && Contains("declared twice"));
}

TEST_CASE("hardening: a PLY header with two format lines is refused", "[io][hardening]") {
  // Found by fuzzing (tests/fuzz/crashes/ply_mesh/length-error-two-format-lines.ply): the check
  // took one format line, CGAL's reader the other, and threw std::length_error.
  ScratchDir dir;
  write_text(dir / "two.ply",
             "ply\nformat binary_big_endian 1.0\nformat ascii 1.0\nelement vertex 3\n"
             "property double x\nproperty double y\nproperty double z\nend_header\n"
             "0 0 0\n1 0 0\n0 1 0\n");
  CHECK_THAT(point_error(dir / "two.ply"), Contains("two.ply:3") && Contains("second format line"));
  CHECK_THAT(error_of([&] { workspan::read_mesh(dir / "two.ply"); }),
             Contains("two.ply") && Contains("second format line"));
}

TEST_CASE("hardening: a PLY list count of a float type is refused", "[io][hardening]") {
  ScratchDir dir;
  write_text(dir / "f.ply",
             "ply\nformat binary_little_endian 1.0\nelement vertex 1\n"
             "property list float int idx\nproperty double x\nproperty double y\n"
             "property double z\nend_header\n");
  CHECK_THAT(point_error(dir / "f.ply"), Contains("f.ply:4") && Contains("integer type"));
  write_text(dir / "m.ply",
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
             "property double z\nelement face 1\nproperty list double int vertex_indices\n"
             "end_header\n0 0 0\n1 0 0\n0 1 0\n3.5 0 1 2\n");
  CHECK_THAT(error_of([&] { workspan::read_mesh(dir / "m.ply"); }),
             Contains("m.ply:8") && Contains("integer type"));
}

TEST_CASE("hardening: PCD fields whose TYPE and SIZE disagree, or values that do not fit",
          "[io][hardening]") {
  ScratchDir dir;
  const auto pcd = [&](const std::string& name, const std::string& size, const std::string& type,
                       const std::string& row, const std::string& fields = "x y z") {
    const std::string count = fields == "x y z" ? "1 1 1" : "1 1 1 1";
    write_text(dir / name, "VERSION 0.7\nFIELDS " + fields + "\nSIZE " + size + "\nTYPE " + type +
                               "\nCOUNT " + count + "\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n" +
                               row + "\n");
    return point_error(dir / name);
  };
  CHECK_THAT(pcd("f1.pcd", "1 4 4", "F F F", "1 2 3"),
             Contains("f1.pcd:4") && Contains("TYPE F and SIZE 1"));
  CHECK_THAT(pcd("f2.pcd", "4 2 4", "F F F", "1 2 3"), Contains("TYPE F and SIZE 2"));
  CHECK_THAT(pcd("u.pcd", "4 4 4 1", "F F F U", "1 2 3 300", "x y z u"),
             Contains("u.pcd:10:4") && Contains("'300'"));
  CHECK_THAT(pcd("un.pcd", "4 4 4 2", "F F F U", "1 2 3 -1", "x y z u"), Contains("'-1'"));
  CHECK_THAT(pcd("i.pcd", "4 4 4 1", "F F F I", "1 2 3 128", "x y z i"), Contains("'128'"));
  CHECK_THAT(pcd("fr.pcd", "4 4 4 4", "F F F I", "1 2 3 2.5", "x y z i"), Contains("'2.5'"));
  CHECK_THAT(pcd("big.pcd", "4 4 4", "F F F", "1 2 1e300"), Contains("'1e300'"));
  // In range: read exactly, the extra column too.
  CHECK(pcd("ok.pcd", "4 4 4 1", "F F F U", "1 2 3 255", "x y z u").empty());
  const workspan::PointSet s = workspan::read_point_file(dir / "ok.pcd");
  CHECK(s.extra(0, 0) == 255.0);
  CHECK(pcd("oki.pcd", "8 8 8 2", "F F F I", "1 2 3 -32768", "x y z i").empty());
  // Binary bodies are checked in their header alone.
  write_text(dir / "b.pcd",
             "VERSION 0.7\nFIELDS x y z\nSIZE 2 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\n"
             "HEIGHT 1\nPOINTS 1\nDATA binary\n" +
                 std::string(10, '\0'));
  CHECK_THAT(point_error(dir / "b.pcd"), Contains("TYPE F and SIZE 2"));
}

TEST_CASE("hardening: devices, FIFOs and oversized files are refused, not read forever",
          "[io][hardening]") {
  ScratchDir dir;
  for (const char* ext : {".csv", ".xyz", ".ply", ".pcd"}) {
    const auto link = dir / (std::string("zero") + ext);
    std::filesystem::create_symlink("/dev/zero", link);
    CHECK_THAT(point_error(link), Contains("not a regular file") && Contains("zero"));
  }
  for (const char* ext : {".obj", ".ply", ".off", ".stl", ".gltf"}) {
    const auto link = dir / (std::string("zero") + ext + ".mesh" + ext);
    std::filesystem::create_symlink("/dev/zero", link);
    CHECK_THAT(error_of([&] { workspan::read_mesh(link); }), Contains("not a regular file"));
  }
  std::filesystem::create_symlink("/dev/zero", dir / "map.json");
  CHECK_THAT(error_of([&] { workspan::read_map(dir / "map.json"); }),
             Contains("mapping file") && Contains("not a regular file"));
  REQUIRE(::mkfifo((dir / "fifo.csv").c_str(), 0600) == 0);
  CHECK_THAT(point_error(dir / "fifo.csv"), Contains("not a regular file"));
  // A sparse file past the limit is refused by its size, before any byte is read.
  {
    std::ofstream f(dir / "huge.csv", std::ios::binary);
    f << "x,y,z\n";
  }
  std::filesystem::resize_file(dir / "huge.csv", workspan::kMaxInputBytes + 1);
  CHECK_THAT(point_error(dir / "huge.csv"), Contains("huge.csv") && Contains("limit"));
  CHECK_THAT(point_error(dir / "missing.csv"), Contains("does not exist"));
}

TEST_CASE("hardening: a glTF buffer past the size limit is refused", "[io][hardening]") {
  ScratchDir dir;
  { std::ofstream f(dir / "big.bin", std::ios::binary); }
  std::filesystem::resize_file(dir / "big.bin", workspan::kMaxInputBytes + 1);
  write_text(dir / "m.gltf",
             R"({"asset":{"version":"2.0"},"buffers":[{"uri":"big.bin","byteLength":36}],)"
             R"("bufferViews":[{"buffer":0,"byteLength":36}],"accessors":[{"bufferView":0,)"
             R"("componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],)"
             R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],)"
             R"("scenes":[{"nodes":[0]}],"scene":0})");
  CHECK_THAT(error_of([&] { workspan::read_mesh(dir / "m.gltf"); }),
             Contains("big.bin") && Contains("limit"));
}

TEST_CASE("hardening: CSV lines and headers past their limits are refused quickly",
          "[io][hardening]") {
  ScratchDir dir;
  // 200 MB of commas once hung the reader; a line past 1 MiB is refused by its length.
  write_text(dir / "commas.csv", std::string(3u << 20, ','));
  CHECK_THAT(point_error(dir / "commas.csv"), Contains("commas.csv:1") && Contains("limit"));
  // A header of 10^5 distinct names: refused by the column limit (the duplicate check was
  // quadratic).
  std::string header;
  for (int i = 0; i < 100000; ++i) header += (i ? "," : "") + std::string("c") + std::to_string(i);
  write_text(dir / "wide.csv", header + "\n");
  CHECK_THAT(point_error(dir / "wide.csv"), Contains("wide.csv:1") && Contains("columns"));
  // A data line of 10^5 fields under a 3-column header: refused at once.
  std::string row = "1";
  for (int i = 1; i < 100000; ++i) row += ",1";
  write_text(dir / "row.csv", "x,y,z\n" + row + "\n");
  CHECK_THAT(point_error(dir / "row.csv"), Contains("row.csv:2") && Contains("fields"));
  write_text(dir / "long.xyz", std::string(2u << 20, '1') + "\n");
  CHECK_THAT(point_error(dir / "long.xyz"), Contains("long.xyz:1") && Contains("limit"));
}

TEST_CASE("hardening: OBJ texture and normal indices out of range are refused", "[io][hardening]") {
  ScratchDir dir;
  const std::string head = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvn 0 0 1\n";
  const auto obj = [&](const std::string& name, const std::string& faces) {
    return written_mesh_error(dir / name, head + faces);
  };
  CHECK_THAT(obj("n.obj", "f 1//1 2//1 3//7\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"),
             Contains("n.obj:7:") && Contains("normal index '7'"));
  CHECK_THAT(obj("t.obj", "f 1/2 2/1 3/1\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"),
             Contains("t.obj:7:") && Contains("texture coordinate index '2'"));
  CHECK_THAT(obj("b.obj", "f 1/1/1 2/1/0 3/1/1\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"),
             Contains("normal index '0'"));
  CHECK(obj("ok.obj", "f 1/1/1 3/-1/-1 2//1\nf 1 2 4\nf 1 4 3\nf 2 3 4\n").empty());
}

TEST_CASE("hardening: a sign after '+' is not a number, in CSV fields and mesh indices",
          "[io][hardening]") {
  ScratchDir dir;
  // From the fuzzer: '+-0.06' was read as -0.06, and an OFF index '+-1' as -1.
  write_text(dir / "s.csv", "x,y,z\n1,+-0.06,3\n");
  CHECK_THAT(point_error(dir / "s.csv"), Contains("s.csv:2:2") && Contains("'+-0.06'"));
  write_text(dir / "s.off",
             "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n"
             "3 0 3 2\n3 1 2 +-1\n");
  CHECK_THAT(error_of([&] { workspan::read_mesh(dir / "s.off"); }), Contains("s.off:10:"));
}

TEST_CASE("hardening: a PCD header line that starts with any blank is refused", "[io][hardening]") {
  ScratchDir dir;
  for (const char blank : {' ', '\t', '\r', '\v', '\f'}) {
    // Appended piece by piece: GCC 12 reports a false -Warray-bounds on string + char + literal.
    std::string text = "VERSION 0.7\n";
    text += blank;
    text +=
        "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\n"
        "DATA ascii\n1 2 3\n";
    write_text(dir / "h.pcd", text);
    CHECK_THAT(point_error(dir / "h.pcd"), Contains("h.pcd:2:") && Contains("starts with a blank"));
  }
}

TEST_CASE("hardening: a carriage return inside a text mesh line is refused; CRLF lines read",
          "[io][hardening]") {
  // assimp ends a line at '\r' where the checks took it for a blank: the OFF reader then read
  // out of bounds and the STL reader leaked (tests/fuzz/crashes/off, stl_ascii).
  ScratchDir dir;
  const std::string off =
      "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  write_text(dir / "ok.off", off);
  CHECK(workspan::read_mesh(dir / "ok.off").F.rows() == 4);
  std::string crlf;
  for (const char c : off) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  write_text(dir / "crlf.off", crlf);
  CHECK(workspan::read_mesh(dir / "crlf.off").F.rows() == 4);
  std::string inside = off;
  inside.replace(inside.find("1 0 0\n"), 6, "1 0\r0\n");
  write_text(dir / "cr.off", inside);
  CHECK_THAT(error_of([&] { workspan::read_mesh(dir / "cr.off"); }),
             Contains("cr.off:4:4:") && Contains("carriage return"));
  write_text(dir / "cr.stl",
             "solid t\nfacet normal 0 0 1\nouter loop\nvertex \r0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
             "endloop\nendfacet\nendsolid t\n");
  CHECK_THAT(error_of([&] { workspan::read_mesh(dir / "cr.stl"); }),
             Contains("cr.stl:4:8:") && Contains("carriage return"));
  // A form feed is a line end to assimp as well (an STL leak), and a '+' before an OFF count
  // or index reads as 0 there (an OFF segfault).
  write_text(dir / "ff.stl",
             "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0\f0 0\nvertex 1 0 0\nvertex 0 1 0\n"
             "endloop\nendfacet\nendsolid t\n");
  CHECK_THAT(error_of([&] { workspan::read_mesh(dir / "ff.stl"); }),
             Contains("ff.stl:4:9:") && Contains("form feed"));
  std::string plus = off;
  plus.replace(plus.find("3 0 2 1"), 7, "+3 0 2 1");
  write_text(dir / "plus.off", plus);
  CHECK_THAT(error_of([&] { workspan::read_mesh(dir / "plus.off"); }),
             Contains("plus.off:7:1:") && Contains("'+3'"));
  // The three counts on one line, as assimp reads them.
  std::string two = off;
  two.replace(two.find("4 4 0\n"), 6, "4 4\n");
  write_text(dir / "two.off", two);
  CHECK_THAT(error_of([&] { workspan::read_mesh(dir / "two.off"); }),
             Contains("two.off:2:3:") && Contains("on one line"));
  std::string split = off;
  split.replace(split.find("4 4 0\n"), 6, "4\n4 0\n");
  write_text(dir / "split.off", split);
  CHECK_THAT(error_of([&] { workspan::read_mesh(dir / "split.off"); }),
             Contains("split.off:2:1:") && Contains("on one line"));
  // A comment before the counts is fine; one among the vertices and faces is data to assimp.
  write_text(dir / "head.off", "OFF\n# a tetrahedron\n" + off.substr(4));
  CHECK(workspan::read_mesh(dir / "head.off").F.rows() == 4);
  std::string among = off;
  among.replace(among.find("3 0 2 1"), 0, "# faces\n");
  write_text(dir / "among.off", among);
  CHECK_THAT(error_of([&] { workspan::read_mesh(dir / "among.off"); }),
             Contains("among.off:7:1:") && Contains("comment line"));
}
