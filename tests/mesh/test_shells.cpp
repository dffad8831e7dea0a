// SPDX-License-Identifier: GPL-3.0-or-later
// A closed mesh of several shells is a boundary only when its shells bound one solid
// (mesh/check.h): disjoint solids and solids with cavities pass; a solid inside a solid, shells
// that cross, and an inward shell that is no cavity are refused, by the library's check and by
// the commands that take a mesh from a file.
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "common/error.h"
#include "io/mesh_io.h"
#include "mesh/check.h"
#include "mesh/primitives.h"
#include "support/cli_checks.h"
#include "support/support.h"

namespace {

using Catch::Matchers::Contains;
using workspan::TriangleMesh;
namespace fs = std::filesystem;

TriangleMesh joined(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.F.resize(a.F.rows() + b.F.rows(), 3);
  m.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  return m;
}

TriangleMesh flipped(TriangleMesh m) {
  m.F.col(1).swap(m.F.col(2));
  return m;
}

TriangleMesh sphere(double radius, const Eigen::Vector3d& centre) {
  return workspan::icosphere_mesh(radius, 2, centre);
}

}  // namespace

TEST_CASE("mesh check: shells that bound one solid pass, others are refused", "[mesh][check]") {
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  SECTION("two solids apart") {
    const auto c = workspan::check_mesh(joined(sphere(1, o), sphere(0.5, {3, 0, 0})));
    CHECK(c.components == 2);
    CHECK(c.ok());
  }
  SECTION("a solid with a cavity (the inner shell faces inward)") {
    const auto c = workspan::check_mesh(joined(sphere(1, o), flipped(sphere(0.5, {0.1, 0, 0}))));
    CHECK(c.ok());
    CHECK(c.message == "ok");
  }
  SECTION("a solid inside a solid") {
    for (const bool inner_first : {false, true}) {
      const TriangleMesh outer = sphere(1, o), inner = sphere(0.5, {0.1, 0, 0});
      const auto c =
          workspan::check_mesh(inner_first ? joined(inner, outer) : joined(outer, inner));
      CHECK_FALSE(c.ok());
      CHECK_FALSE(c.shells_bound_a_solid);
      CHECK_THAT(c.message, Contains("its shells bound no single solid: shell ") &&
                                Contains("lies inside another and faces outward too"));
    }
  }
  SECTION("two solids that overlap") {
    const auto c = workspan::check_mesh(joined(sphere(1, o), sphere(1, {1, 0, 0})));
    CHECK_FALSE(c.ok());
    CHECK_THAT(c.message, Contains("shell 1 and shell 2 of 2 cross or touch"));
  }
  SECTION("two boxes crossed like a plus sign: no corner of either inside the other") {
    const auto c =
        workspan::check_mesh(joined(workspan::box_mesh({-2, -0.5, -0.5}, {2, 0.5, 0.5}),
                                    workspan::box_mesh({-0.5, -2, -0.4}, {0.5, 2, 0.4})));
    CHECK_FALSE(c.ok());
    CHECK_THAT(c.message, Contains("cross or touch"));
  }
  SECTION("an inward shell outside the solid") {
    const auto c = workspan::check_mesh(joined(sphere(1, o), flipped(sphere(0.5, {3, 0, 0}))));
    CHECK_FALSE(c.ok());
    CHECK_THAT(c.message, Contains("shell 2 of 2 faces inward but is no cavity"));
  }
  SECTION("a flat mesh is called flat, not inward") {
    TriangleMesh flat = workspan::box_mesh({0, 0, 0}, {1, 1, 1});
    flat.V.col(2).setZero();
    CHECK(workspan::check_mesh(flat).message == "encloses no volume (flat or collapsed)");
  }
}

TEST_CASE("mesh check: a slave boundary or region of nested shells is refused by the commands",
          "[mesh][check][cli]") {
  workspan::test::ScratchDir dir;
  const TriangleMesh nested =
      joined(sphere(0.2, Eigen::Vector3d::Zero()), sphere(0.1, Eigen::Vector3d(0.02, 0, 0)));
  workspan::write_mesh_ply(dir / "nested.ply", nested);
  // simulate read the inner sphere as a hole (parity), apply --clamp as solid (nearest face).
  const auto sim = workspan::test::run_workspan(
      "simulate --scenario mesh --region nested.ply --seed 1 --duration 2 -o s.csv", dir.path());
  workspan::test::check_one_line(sim, 1,
                                 "its shells bound no single solid: shell 2 of 2 lies "
                                 "inside another and faces outward too");
  CHECK_THAT(sim.err, Contains("nested.ply"));
  CHECK_FALSE(fs::exists(dir / "s.csv"));
  REQUIRE_THROWS_WITH(workspan::require_enclosing_boundary(nested),
                      Contains("its shells bound no single solid"));
}
