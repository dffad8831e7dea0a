// SPDX-License-Identifier: GPL-3.0-or-later
// `workspan apply --clamp --boundary SB`: outputs end up inside the slave boundary.
#include <catch2/catch.hpp>

#include "common/csv.h"
#include "io/mesh_io.h"
#include "mapping/clamp.h"
#include "mapping/mapping_file.h"
#include "mesh/primitives.h"
#include "support/support.h"
#include "tps/spline.h"

using namespace workspan;
using Catch::Matchers::Contains;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;

namespace {

// The unit cube [0, 1]^3, 12 outward triangles.
TriangleMesh unit_box() {
  return box_mesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), BoxDiagonal::OtherDiagonal);
}

}  // namespace

TEST_CASE("apply --clamp: every output lies inside the slave boundary; others are unchanged",
          "[mapping][clamp][cli]") {
  ScratchDir dir;
  // A map that doubles coordinates about the box centre: points near the box's faces leave it.
  const TriangleMesh box = unit_box();
  const Eigen::MatrixX3d source = (box.V.array() - 0.5) * 0.5 + 0.5;
  Eigen::MatrixX3d source_all(9, 3), target_all(9, 3);
  source_all << source, Eigen::RowVector3d(0.5, 0.5, 0.5);
  target_all = (source_all.array() - 0.5) * 2.0 + 0.5;
  write_mapping(dir / "map.json", fit_tps(source_all, target_all));
  write_mesh_ply(dir / "box.ply", box);
  Eigen::MatrixX3d P(5, 3);
  P << 0.5, 0.5, 0.5, 0.6, 0.5, 0.5, 0.9, 0.5, 0.5, 0.5, 0.1, 0.95, 0.0, 0.0, 0.0;
  write_csv_points(dir / "p.csv", P);

  const auto r =
      run_workspan("apply map.json --in p.csv -o q.csv --clamp --boundary box.ply", dir.path());
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Contains("clamped 3 of 5"));
  const Eigen::MatrixX3d Q = read_csv_points(dir / "q.csv");
  const BoundaryClamp inside(box);
  for (Eigen::Index i = 0; i < Q.rows(); ++i)
    CHECK(inside.signed_distance(Q.row(i).transpose()) <= 1e-12);
  CHECK((Q.row(0) - Eigen::RowVector3d(0.5, 0.5, 0.5)).norm() < 1e-12);  // inside: g(p) as is
  CHECK((Q.row(1) - Eigen::RowVector3d(0.7, 0.5, 0.5)).norm() < 1e-12);
  CHECK((Q.row(2) - Eigen::RowVector3d(1.0, 0.5, 0.5)).norm() <
        1e-12);  // g = (1.3, .5, .5) -> face x = 1
  CHECK((Q.row(4) - Eigen::RowVector3d(0.0, 0.0, 0.0)).norm() <
        1e-12);  // g = (-.5,-.5,-.5) -> corner

  const auto unclamped = run_workspan("apply map.json --in p.csv -o raw.csv", dir.path());
  REQUIRE(unclamped.exit_code == 0);
  CHECK(read_csv_points(dir / "raw.csv")(2, 0) == Approx(1.3));
}

TEST_CASE("apply --clamp: a missing or open boundary is an input error and writes nothing",
          "[mapping][clamp][cli]") {
  ScratchDir dir;
  Eigen::MatrixX3d S(5, 3);
  S << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1;
  write_mapping(dir / "map.json", fit_tps(S, S));
  write_csv_points(dir / "p.csv", S);
  TriangleMesh open = unit_box();
  open.F.conservativeResize(10, 3);
  write_mesh_ply(dir / "open.ply", open);
  const std::size_t files = dir.file_count();

  const auto no_boundary = run_workspan("apply map.json --in p.csv -o q.csv --clamp", dir.path());
  CHECK(no_boundary.exit_code == 1);
  CHECK_THAT(no_boundary.err, Contains("--boundary"));
  const auto open_boundary =
      run_workspan("apply map.json --in p.csv -o q.csv --clamp --boundary open.ply", dir.path());
  CHECK(open_boundary.exit_code == 1);
  CHECK_THAT(open_boundary.err, Contains("not closed"));
  const auto without_clamp =
      run_workspan("apply map.json --in p.csv -o q.csv --boundary open.ply", dir.path());
  CHECK(without_clamp.exit_code == 1);
  CHECK_THAT(without_clamp.err, Contains("--clamp"));
  CHECK(dir.file_count() == files);
}

TEST_CASE("apply --clamp: an inside-out or flat boundary is refused, not clamped wrongly",
          "[mapping][clamp][cli][hardening]") {
  ScratchDir dir;
  Eigen::MatrixX3d S(5, 3);
  S << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1;
  write_mapping(dir / "map.json", fit_tps(S, S));
  write_csv_points(dir / "p.csv", S * 0.5);
  TriangleMesh inverted = unit_box();
  inverted.F.col(1).swap(inverted.F.col(2));
  write_mesh_ply(dir / "inverted.ply", inverted);
  TriangleMesh flat = unit_box();
  flat.V.col(2) *= 1e-12;  // closed, manifold, distinct vertices, no volume
  write_mesh_ply(dir / "flat.ply", flat);
  const std::size_t files = dir.file_count();
  for (const auto& [mesh, why] :
       {std::pair{"inverted.ply", "inside out"}, std::pair{"flat.ply", "no volume"}}) {
    INFO(mesh);
    const auto r = run_workspan(
        std::string("apply map.json --in p.csv -o q.csv --clamp --boundary ") + mesh, dir.path());
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Contains(mesh) && Contains(why));
  }
  CHECK(dir.file_count() == files);
}
