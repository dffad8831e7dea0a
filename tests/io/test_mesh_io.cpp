// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh files: PLY round trips are bit-exact, other formats read through assimp, bad files
// are rejected with the file named.
#include <catch2/catch.hpp>
#include <cstring>
#include <random>

#include "common/error.h"
#include "io/mesh_io.h"
#include "mesh/exact/measures.h"
#include "support/shapes.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using workspan::InputError;
using workspan::TriangleMesh;
using workspan::test::ScratchDir;
using workspan::test::write_text;

namespace {

/// The sphere mesh with every coordinate perturbed to a double that 17 digits are needed
/// for (and some that need all of them: subnormal-free random mantissas).
TriangleMesh awkward_mesh() {
  TriangleMesh m = workspan::shape_mesh(workspan::TestShape::Sphere, 24);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-1e-3, 1e-3);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    for (int c = 0; c < 3; ++c) m.V(i, c) += jitter(rng) / 3.0;
  }
  return m;
}

bool bit_equal(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
  return a.rows() == b.rows() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

}  // namespace

TEST_CASE("mesh_io: ASCII and binary PLY read back bit-exact vertices and the same faces",
          "[io][mesh]") {
  ScratchDir dir;
  const TriangleMesh m = awkward_mesh();
  for (const bool binary : {false, true}) {
    INFO("binary " << binary);
    workspan::PlyWriteOptions o;
    o.binary = binary;
    const auto path = dir / (binary ? "b.ply" : "a.ply");
    workspan::write_mesh_ply(path, m, o);
    const TriangleMesh r = workspan::read_mesh(path);
    CHECK(bit_equal(r.V, m.V));
    CHECK(r.F == m.F);
  }
}

TEST_CASE("mesh_io: per-vertex colours are written and do not disturb reading", "[io][mesh]") {
  ScratchDir dir;
  const TriangleMesh m = awkward_mesh();
  for (const bool binary : {false, true}) {
    workspan::PlyWriteOptions o;
    o.binary = binary;
    o.vertex_colors.resize(m.V.rows(), 3);
    o.vertex_colors.setConstant(200);
    const auto path = dir / "c.ply";
    workspan::write_mesh_ply(path, m, o);
    CHECK_THAT(workspan::test::read_text(path), Contains("property uchar red"));
    const TriangleMesh r = workspan::read_mesh(path);
    CHECK(bit_equal(r.V, m.V));
    CHECK(r.F == m.F);
  }
  workspan::PlyWriteOptions wrong;
  wrong.vertex_colors.resize(2, 3);
  CHECK_THROWS_AS(workspan::write_mesh_ply(dir / "w.ply", m, wrong), InputError);
}

TEST_CASE("mesh_io: a PLY line set holds every vertex and edge", "[io][mesh]") {
  ScratchDir dir;
  Eigen::MatrixX3d V(3, 3);
  V << 0, 0, 0, 0.1, 0.2, 0.3, -1, 1e-17, 2;
  Eigen::MatrixX2i E(2, 2);
  E << 0, 1, 0, 2;
  workspan::write_ply_lines(dir / "rays.ply", V, E);
  const std::string text = workspan::test::read_text(dir / "rays.ply");
  CHECK_THAT(text, Contains("element vertex 3") && Contains("element edge 2") &&
                       Contains("property int vertex1") && Contains("0.1 0.2 0.3\n") &&
                       Contains("-1 1e-17 2\n") && Contains("\n0 2\n"));
}

TEST_CASE("mesh_io: OFF, OBJ and STL files are read as the same tetrahedron", "[io][mesh]") {
  ScratchDir dir;
  write_text(dir / "t.off",
             "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  write_text(dir / "t.obj",
             "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  std::string stl = "solid t\n";
  const char* facets[4][3] = {{"0 0 0", "0 1 0", "1 0 0"},
                              {"0 0 0", "1 0 0", "0 0 1"},
                              {"0 0 0", "0 0 1", "0 1 0"},
                              {"1 0 0", "0 1 0", "0 0 1"}};
  for (const auto& f : facets) {
    stl += "facet normal 0 0 0\nouter loop\n";
    for (const char* v : f) stl += std::string("vertex ") + v + "\n";
    stl += "endloop\nendfacet\n";
  }
  write_text(dir / "t.stl", stl + "endsolid t\n");
  for (const char* name : {"t.off", "t.obj", "t.stl"}) {
    INFO(name);
    const TriangleMesh m = workspan::read_mesh(dir / name);
    CHECK(m.V.rows() == 4);
    CHECK(m.F.rows() == 4);
    CHECK(workspan::volume(m) == Approx(1.0 / 6.0));
    CHECK(workspan::check_mesh(m).ok());
  }
}

TEST_CASE("mesh_io: missing, unknown, malformed and face-less files are rejected by name",
          "[io][mesh]") {
  ScratchDir dir;
  const auto rejects = [](const std::filesystem::path& p, const std::string& part) {
    INFO(p);
    try {
      workspan::read_mesh(p);
      FAIL("no error");
    } catch (const InputError& e) {
      CHECK_THAT(e.what(), Contains(p.filename().string()) && Contains(part));
    }
  };
  rejects(dir / "missing.ply", "does not exist");
  write_text(dir / "m.xyz", "0 0 0\n");
  rejects(dir / "m.xyz", "unknown extension");
  write_text(dir / "bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\n");
  rejects(dir / "bad.ply", "PLY");
  write_text(dir / "cloud.ply",
             "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
             "property double z\nend_header\n0 0 0\n1 1 1\n");
  rejects(dir / "cloud.ply", "no triangle");
  write_text(dir / "index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  // assimp drops the face with the bad index itself; either way no bad index comes back.
  try {
    const TriangleMesh m = workspan::read_mesh(dir / "index.off");
    CHECK(m.F.maxCoeff() < m.V.rows());
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Contains("index.off"));
  }
  write_text(dir / "garbage.stl", "this is not an stl file at all");
  CHECK_THROWS_AS(workspan::read_mesh(dir / "garbage.stl"), InputError);
}

TEST_CASE("mesh_io: a malformed PLY mesh is rejected with the line and column at fault",
          "[io][mesh]") {
  ScratchDir dir;
  write_text(dir / "bad.ply",
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
             "property double z\nelement face 1\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0\n1 0 zz\n0 1 0\n3 0 1 2\n");
  CHECK_THROWS_WITH(workspan::read_mesh(dir / "bad.ply"),
                    Contains("bad.ply:11:3") && Contains("'zz'"));
}

TEST_CASE("mesh_io: malformed OFF and OBJ files are rejected with the line and column at fault",
          "[io][mesh]") {
  ScratchDir dir;
  const auto message = [&](const std::string& name, const std::string& text) -> std::string {
    write_text(dir / name, text);
    try {
      workspan::read_mesh(dir / name);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  CHECK_THAT(message("a.off", "OFF\n4 1 0\n0 0 0\n1 0 x\n0 1 0\n"),
             Contains("a.off:4:5") && Contains("'x'"));
  CHECK_THAT(message("b.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
             Contains("b.off:6:7") && Contains("'7'"));
  CHECK_THAT(message("c.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n"),
             Contains("c.off:") && Contains("ends"));
  CHECK_THAT(message("header.off", "OFX\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
             Contains("header.off:1:1") && Contains("'OFF' header"));
  CHECK_THAT(message("split.off", "OFF\n3 1 0\n0 0\n0\n1 0 0\n0 1 0\n3 0 1 2\n"),
             Contains("split.off:3:3") && Contains("fewer than three coordinates"));
  CHECK_THAT(message("nofaces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n"),
             Contains("nofaces.off:2:3") && Contains("no faces"));
  CHECK_THAT(message("d.obj", "v 0 0 0\nv 1 0 0\nf 1 2 9\n"),
             Contains("d.obj:3:7") && Contains("'9'"));
  CHECK_THAT(message("empty.obj", ""), Contains("empty.obj:1:1") && Contains("no vertex"));
  CHECK_THAT(message("nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
             Contains("nofaces.obj:3:1") && Contains("no face"));
  CHECK_THAT(message("dot.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3.\n"),
             Contains("dot.obj:4:7") && Contains("'3.'"));
  CHECK_THAT(message("e.obj", "v 0 0 0\nv 1 zz 0\nv 0 1 0\nf 1 2 3\n"),
             Contains("e.obj:2:5") && Contains("'zz'"));
}
