// SPDX-License-Identifier: GPL-3.0-or-later
// A closed mesh of several shells is a boundary only when its shells bound one solid
// (mesh/check.h): disjoint solids and solids with cavities pass; a solid inside a solid, shells
// that cross, and an inward shell that is no cavity are refused, by the library's check and by
// the commands that take a mesh from a file.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>

#include "common/error.h"
#include "io/mesh_io.h"
#include "mesh/check.h"
#include "mesh/primitives.h"
#include "support/cli_checks.h"
#include "support/support.h"

namespace {

using Catch::Matchers::Contains;
using workspan::TriangleMesh;
using workspan::test::joined;
namespace fs = std::filesystem;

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

TEST_CASE("mesh check: the shells of a valid boundary are counted as solids and cavities",
          "[mesh][check]") {
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  const auto counts = [](const TriangleMesh& m) {
    const auto c = workspan::check_mesh(m);
    REQUIRE(c.ok());
    return std::pair{c.solids, c.cavities};
  };
  CHECK(counts(sphere(1, o)) == std::pair{1, 0});
  CHECK(counts(joined(sphere(1, o), sphere(0.5, {3, 0, 0}))) == std::pair{2, 0});
  CHECK(counts(joined(sphere(1, o), flipped(sphere(0.5, {0.1, 0, 0})))) == std::pair{1, 1});
  // Two solids, one of them hollow, and a far speck.
  const TriangleMesh hollow_pair =
      joined(joined(sphere(1, o), flipped(sphere(0.5, o))), sphere(0.5, {3, 0, 0}));
  CHECK(counts(joined(hollow_pair, sphere(1e-4, {10, 0, 0}))) == std::pair{3, 1});
  // Shells that bound no solid count nothing: the numbers describe a boundary.
  const auto crossed = workspan::check_mesh(joined(sphere(1, o), sphere(1, {1, 0, 0})));
  CHECK_FALSE(crossed.ok());
  CHECK(crossed.solids == 0);
  CHECK(crossed.cavities == 0);
}

TEST_CASE("mesh check: shells far down a long list are paired by their boxes, not all with all",
          "[mesh][check]") {
  // 2,000 small balls in a row (only neighbours' boxes can meet), with a cavity in ball 1,200
  // and, in another mesh, ball 1,500 moved onto ball 1,501: the pairs the sweep over the
  // boxes finds are the ones that matter.
  TriangleMesh row, hollow, touching;
  const auto ball = [](int i, double dx = 0.0) {
    return workspan::icosphere_mesh(0.4, 0, Eigen::Vector3d(double(i) + dx, 0.0, 0.0));
  };
  for (int i = 0; i < 2000; ++i) {
    row = i == 0 ? ball(i) : joined(row, ball(i));
    hollow = i == 0 ? ball(i) : joined(hollow, ball(i));
    if (i == 1200) hollow = joined(hollow, flipped(workspan::icosphere_mesh(0.1, 0, {1200, 0, 0})));
    touching = i == 0 ? ball(i) : joined(touching, ball(i, i == 1500 ? 0.5 : 0.0));
  }
  const auto c = workspan::check_mesh(row);
  REQUIRE(c.ok());
  CHECK(c.solids == 2000);
  const auto h = workspan::check_mesh(hollow);
  REQUIRE(h.ok());
  CHECK(h.solids == 2000);
  CHECK(h.cavities == 1);
  const auto t = workspan::check_mesh(touching);
  CHECK_FALSE(t.ok());
  CHECK_THAT(t.message, Contains("shell 1501 and shell 1502 of 2000 cross or touch"));
}

TEST_CASE(
    "mesh check: a workspace is one solid without cavities, other valid boundaries are "
    "refused naming what they are",
    "[mesh][check]") {
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  CHECK_NOTHROW(workspan::require_single_solid(sphere(1, o), "slave boundary 'a.ply'"));
  const TriangleMesh two = joined(sphere(0.1, o), sphere(1e-4, {1, 0, 0}));  // a ball, a speck
  CHECK(workspan::check_mesh(two).ok());  // a valid boundary, which describes two solids
  REQUIRE_THROWS_AS(workspan::require_single_solid(two, "slave boundary 'b.ply'"),
                    workspan::InputError);
  REQUIRE_THROWS_WITH(
      workspan::require_single_solid(two, "slave boundary 'b.ply'"),
      "slave boundary 'b.ply' is 2 separate solids (closed shells apart from each other); a "
      "workspace is one solid without cavities (a mapping between several solids, or around a "
      "cavity, misses or folds): keep the shell of the one solid that is the workspace and delete "
      "the others, or give one closed boundary around them all (their convex hull, say)");
  const TriangleMesh hollow = joined(sphere(1, o), flipped(sphere(0.5, o)));
  REQUIRE_THROWS_WITH(
      workspan::require_single_solid(hollow, "master boundary"),
      "master boundary is a solid with 1 cavity (an inward-facing shell inside it, 12.5 % of its "
      "volume); a workspace is one solid without cavities (a mapping between several solids, or "
      "around a cavity, misses or folds): fill the cavity: delete its inward-facing shell");
  REQUIRE_THROWS_WITH(
      workspan::require_single_solid(joined(hollow, sphere(0.5, {3, 0, 0})), "b"),
      Contains("b is 2 separate solids (closed shells apart from each other) with 1 cavity among "
               "them;") &&
          Contains("their convex hull, say); and fill the cavity: delete its inward-facing shell"));
  // A cavity of at most 0.1 % of the solid is ignored (an alpha wrap's void): its cube root is
  // 0.1, so a cavity of radius 0.09 passes and one of 0.11 is refused.
  const auto with_cavity = [&](double r) { return joined(sphere(1, o), flipped(sphere(r, o))); };
  CHECK(workspan::check_mesh(with_cavity(0.09)).cavity_volume ==
        Approx(std::pow(0.09, 3)).epsilon(0.02));
  CHECK_NOTHROW(workspan::require_single_solid(with_cavity(0.09), "d"));
  CHECK_THROWS_WITH(workspan::require_single_solid(with_cavity(0.11), "d"),
                    Contains("d is a solid with 1 cavity (an inward-facing shell inside it, 0.13"));
  // On a verdict of check_mesh, the same: what it says of the mesh decides.
  for (const TriangleMesh& m : {two, hollow, with_cavity(0.11), with_cavity(0.09)}) {
    CHECK(workspan::test::error_of([&] { workspan::require_single_solid(m, "e"); }) ==
          workspan::test::error_of(
              [&] { workspan::require_single_solid(workspan::check_mesh(m), "e"); }));
  }
  // A boundary computed from samples gets its own advice (its method's), given as `fix`; an
  // invalid one keeps require_closed's message, and a workspace passes.
  CHECK_THROWS_WITH(
      workspan::require_single_solid(workspan::check_mesh(two), "the boundary", "use convex"),
      "the boundary is 2 separate solids (closed shells apart from each other); a workspace is "
      "one solid without cavities (a mapping between several solids, or around a cavity, misses "
      "or folds): use convex");
  CHECK_THROWS_WITH(
      workspan::require_single_solid(workspan::check_mesh(hollow), "the boundary", "use convex"),
      Contains("12.5 % of its volume); a workspace") && Contains("folds): use convex"));
  CHECK_NOTHROW(
      workspan::require_single_solid(workspan::check_mesh(sphere(1, o)), "the boundary", "x"));
  // So does the clamp's requirement, given a verdict: it does not check the mesh again.
  const workspan::MeshCheck crossed =
      workspan::check_mesh(joined(sphere(1, o), sphere(1, {1, 0, 0})));
  CHECK_THROWS_WITH(workspan::require_enclosing_boundary(sphere(1, o), &crossed),
                    Contains("the slave boundary mesh is not a valid boundary (its shells bound "
                             "no single solid"));
  const workspan::MeshCheck ball = workspan::check_mesh(sphere(1, o));
  CHECK_NOTHROW(workspan::require_enclosing_boundary(sphere(1, o), &ball));
  // An invalid boundary keeps require_closed's message.
  REQUIRE_THROWS_WITH(
      workspan::require_single_solid(joined(sphere(1, o), sphere(1, {1, 0, 0})), "c"),
      Contains("c is not a valid boundary (its shells bound no single solid"));
}
