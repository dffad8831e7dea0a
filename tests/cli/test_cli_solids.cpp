// SPDX-License-Identifier: GPL-3.0-or-later
// A workspace is one solid (issue 14, the fourth hostile sweep): the meshes a mapping takes as
// a workspace -- `map --slave-boundary`, `landmarks --master/--slave` -- are refused when they
// are several disjoint solids or a solid with a cavity, naming the file, the count and the fix;
// `simulate --region` refuses several solids (a demonstration is one continuous motion) and
// keeps a cavity. Each mesh is generated here.
#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "io/mesh_io.h"
#include "io/points.h"
#include "mesh/primitives.h"
#include "support/cli_checks.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using workspan::TriangleMesh;
using workspan::test::check_one_line;
using workspan::test::joined;
using workspan::test::quoted;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;
using workspan::test::source_path;
namespace fs = std::filesystem;

namespace {

TriangleMesh sphere(double radius, const Eigen::Vector3d& centre, int subdivisions = 2) {
  return workspan::icosphere_mesh(radius, subdivisions, centre);
}

/// n cubes of side 2 cm on a 5 cm grid, 20 a row and 400 a layer.
TriangleMesh cubes(int n) {
  TriangleMesh m;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d c(i % 20 * 0.05, i / 20 % 20 * 0.05, i / 400 * 0.05);
    m = joined(m, workspan::box_mesh(c.array() - 0.01, c.array() + 0.01));
  }
  return m;
}

/// The meshes of the last hostile sweep, in `dir`: two.ply (two spheres of 0.1 m, 0.5 m
/// apart), speck.ply (a 0.1 m sphere and a 0.1 mm speck 1 m away), many50.ply (50 cubes),
/// cavity.ply (a 0.1 m sphere with a 0.05 m cavity).
void write_meshes(const ScratchDir& dir) {
  const Eigen::Vector3d o = Eigen::Vector3d::Zero();
  TriangleMesh two = sphere(0.1, o), speck = sphere(0.1, o), cavity = sphere(0.1, o);
  two = joined(two, sphere(0.1, {0.5, 0, 0}));
  speck = joined(speck, sphere(1e-4, {1, 0, 0}, 1));
  TriangleMesh hole = sphere(0.05, o);
  hole.F.col(1).swap(hole.F.col(2));
  cavity = joined(cavity, hole);
  workspan::write_mesh_ply(dir / "two.ply", two);
  workspan::write_mesh_ply(dir / "speck.ply", speck);
  workspan::write_mesh_ply(dir / "many50.ply", cubes(50));
  workspan::write_mesh_ply(dir / "cavity.ply", cavity);
}

const std::string kSolidsFix =
    " separate solids (closed shells apart from each other); a workspace is one solid without "
    "cavities (a mapping between several solids, or around a cavity, misses or folds): keep the "
    "shell of the one solid that is the workspace and delete the others, or give one closed "
    "boundary around them all (their convex hull, say)";
const std::string kCavityFix =
    " is a solid with 1 cavity (an inward-facing shell inside it, 12.5 % of its volume); a "
    "workspace is one solid "
    "without cavities (a mapping between several solids, or around a cavity, misses or folds): "
    "fill the cavity: delete its inward-facing shell";

}  // namespace

TEST_CASE("cli solids: map refuses a slave boundary of several solids or with a cavity",
          "[cli][hardening]") {
  ScratchDir dir;
  write_meshes(dir);
  const std::string master = "map --master " + quoted(source_path("datasets/container_demo.csv"));
  // The flow model mapped each (exit 0): 58-70 % of the master samples inside the slave
  // boundary, a Hausdorff distance of 884 mm to the speck; the radial model refused some as
  // not star-shaped, which they are not the point of.
  for (const char* model : {"flow", "radial"}) {
    for (const auto& [name, count] :
         {std::pair{"two.ply", "2"}, {"speck.ply", "2"}, {"many50.ply", "50"}}) {
      INFO(model << " " << name);
      const auto r = run_workspan(
          master + " --slave-boundary " + name + " --model " + model + " -o m.json", dir.path());
      check_one_line(r, 1,
                     "slave boundary '" + std::string(name) + "' is " + count + kSolidsFix + "\n");
      CHECK_FALSE(fs::exists(dir / "m.json"));
    }
    INFO(model);
    check_one_line(
        run_workspan(master + " --slave-boundary cavity.ply --model " + model + " -o m.json",
                     dir.path()),
        1, "slave boundary 'cavity.ply'" + kCavityFix + "\n");
    CHECK_FALSE(fs::exists(dir / "m.json"));
  }
}

TEST_CASE(
    "cli solids: landmarks refuse a master or slave boundary of several solids or with a "
    "cavity",
    "[cli][hardening]") {
  ScratchDir dir;
  write_meshes(dir);
  workspan::write_mesh_ply(dir / "ball.ply", sphere(0.1, Eigen::Vector3d::Zero()));
  workspan::write_mesh_ply(dir / "many5000.ply", cubes(5000));
  // 5,000 cubes: "no interior point found for the deepest point: the boundary is thinner than
  // a 10^3 grid over its bounding box; check that it is a closed solid". Two spheres: pairs.
  check_one_line(run_workspan("landmarks --master ball.ply --slave many5000.ply --method "
                              "fibonacci --centre deepest -o l.csv",
                              dir.path()),
                 1, "slave boundary 'many5000.ply' is 5000" + kSolidsFix + "\n");
  check_one_line(
      run_workspan("landmarks --master two.ply --slave ball.ply --method fibonacci -o l.csv",
                   dir.path()),
      1, "master boundary 'two.ply' is 2" + kSolidsFix + "\n");
  check_one_line(run_workspan("landmarks --master ball.ply --slave cavity.ply --method "
                              "angle-matched --rays r.ply -o l.csv",
                              dir.path()),
                 1, "slave boundary 'cavity.ply'" + kCavityFix + "\n");
  CHECK_FALSE(fs::exists(dir / "l.csv"));
  CHECK_FALSE(fs::exists(dir / "r.ply"));
}

TEST_CASE("cli solids: simulate refuses a region of several solids and keeps a cavity's",
          "[cli][hardening]") {
  ScratchDir dir;
  write_meshes(dir);
  // Two spheres: every sample in one; 50 cubes: one visited; exit 0 without a word.
  for (const auto& [name, count] : {std::pair{"two.ply", "2"}, {"many50.ply", "50"}}) {
    INFO(name);
    check_one_line(
        run_workspan("simulate --scenario mesh --region " + std::string(name) +
                         " --seed 1 --duration 5 -o s.csv --truth t.ply",
                     dir.path()),
        1,
        "region mesh '" + std::string(name) + "' is " + count +
            " separate solids (closed shells apart from each other); a demonstration is one "
            "continuous motion, which cannot pass from one to another: keep the shell of the one "
            "solid to demonstrate in and delete the others, or simulate each solid from its own "
            "mesh\n");
    CHECK_FALSE(fs::exists(dir / "s.csv"));
    CHECK_FALSE(fs::exists(dir / "t.ply"));
  }
  // A solid with a cavity is one region: the motion goes around the cavity, into every octant.
  REQUIRE(run_workspan("simulate --scenario mesh --region cavity.ply --seed 1 --duration 20 -o "
                       "s.csv",
                       dir.path())
              .exit_code == 0);
  const Eigen::MatrixX3d P = workspan::read_points(dir / "s.csv");
  int in_cavity = 0, outside = 0, octants = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const double r = P.row(i).norm();
    in_cavity += r < 0.05 ? 1 : 0;  // the inward icosphere's vertices are at 0.05 m
    outside += r > 0.1 ? 1 : 0;
    octants |= 1 << ((P(i, 0) > 0) + 2 * (P(i, 1) > 0) + 4 * (P(i, 2) > 0));
  }
  CHECK(P.rows() == 20000);
  CHECK(in_cavity == 0);
  CHECK(outside == 0);
  CHECK(octants == 255);
}

TEST_CASE(
    "cli solids: map refuses a computed boundary of several solids or with a cavity, advising "
    "another boundary method",
    "[cli][hardening]") {
  ScratchDir dir;
  const std::string outliers = quoted(source_path("datasets/container_outliers_demo.csv"));
  const std::string clean = quoted(source_path("datasets/container_demo.csv"));
  // The advice of a mesh given from a file (keep one solid's shell, delete a cavity's) named
  // shells the user never had: the boundary was computed by map, from the samples.
  const std::string workspace =
      "; a workspace is one solid without cavities (a mapping between several solids, or around "
      "a cavity, misses or folds): an alpha wrap (alpha ";
  const std::string fix =
      " mm) wraps groups of samples farther apart than its alpha as separate solids, and a void "
      "among them wider than it as a cavity (outliers far from the rest, a sparse or filtered "
      "recording); bound the samples with --boundary convex, one solid around them all\n";
  // The outliers' spikes, unfiltered: the master's wrap, refused before the slave's work.
  check_one_line(run_workspan("map --master " + outliers + " --slave " + clean +
                                  " --filter none --boundary alpha-wrap -o m.json",
                              dir.path()),
                 1,
                 "master demonstration " + outliers +
                     ": boundary (alpha-wrap): the boundary is 2 separate solids (closed shells "
                     "apart from each other) with 1 cavity among them" +
                     workspace + "22.5" + fix);
  check_one_line(run_workspan("map --master " + clean + " --slave " + outliers +
                                  " --filter none --boundary alpha-wrap -o m.json",
                              dir.path()),
                 1,
                 "slave demonstration " + outliers + ": boundary (alpha-wrap): the boundary is 2");
  // A cavity alone: a simulated sphere with outliers, sparsely recorded.
  REQUIRE(run_workspan("simulate --scenario sphere --seed 3 --duration 20 --rate 100 --outliers "
                       "0.01 -o sphere.csv",
                       dir.path())
              .exit_code == 0);
  check_one_line(
      run_workspan("map --master " + clean +
                       " --slave sphere.csv --filter none --boundary alpha-wrap -o m.json",
                   dir.path()),
      1,
      "slave demonstration 'sphere.csv': boundary (alpha-wrap): the boundary is a solid with 1 "
      "cavity (an inward-facing shell inside it, 0.161 % of its volume)" +
          workspace + "150" + fix);
  CHECK_FALSE(fs::exists(dir / "m.json"));
  // The advice holds: the convex hulls map.
  CHECK(run_workspan("map --master " + outliers + " --slave " + clean +
                         " --filter none --boundary convex -o m.json",
                     dir.path())
            .exit_code == 0);
  CHECK(fs::exists(dir / "m.json"));
}
