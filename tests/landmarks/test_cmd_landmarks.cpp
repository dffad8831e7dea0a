// SPDX-License-Identifier: GPL-3.0-or-later
// `workspan landmarks` (shared CLI contract): the pairs file, the ray line set, exit codes and
// no partial output. Runs the real binary on meshes generated here.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "boundary/boundary.h"
#include "common/csv.h"
#include "io/mesh_io.h"
#include "landmarks/normalisation.h"
#include "landmarks/ray_sets.h"
#include "mesh/primitives.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;

namespace {

void write_spheres(const ScratchDir& dir) {
  workspan::write_mesh_ply(dir / "inner.ply", workspan::icosphere_mesh(1.0, 3));
  workspan::write_mesh_ply(dir / "outer.ply", workspan::icosphere_mesh(2.0, 3));
}

}  // namespace

TEST_CASE(
    "cli landmarks: writes mx..sz pairs (slave = 2 x master on concentric spheres) and "
    "the rays",
    "[landmarks][cli]") {
  ScratchDir dir;
  write_spheres(dir);
  for (const char* method : {"paper-rays", "fibonacci", "angle-matched"}) {
    INFO(method);
    const auto r = run_workspan(std::string("landmarks --master inner.ply --slave outer.ply ") +
                                    "--method " + method + " -o pairs.csv --rays rays.ply",
                                dir.path());
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.out, Contains("pairs"));
    const workspan::CsvTable t = workspan::read_csv(dir / "pairs.csv");
    CHECK(t.columns == std::vector<std::string>{"mx", "my", "mz", "sx", "sy", "sz"});
    CHECK(t.values.rows() >= 50);
    CHECK((t.values.rightCols(3) - 2.0 * t.values.leftCols(3)).cwiseAbs().maxCoeff() < 1e-12);
    const std::string rays = workspan::test::read_text(dir / "rays.ply");
    CHECK_THAT(
        rays, StartsWith("ply") && Contains("element edge " + std::to_string(2 * t.values.rows())));
    // The same rays as tubes, a closed triangle mesh that every mesh viewer draws.
    const workspan::TriangleMesh tubes = workspan::read_mesh(dir / "rays_tubes.ply");
    CHECK(tubes.F.rows() > 0);
    CHECK(tubes.V.colwise().maxCoeff().maxCoeff() < 2.1);  // within the outer sphere, and a bit
  }
  const auto d5 = run_workspan(
      "landmarks --master inner.ply --slave outer.ply --method paper-rays --d 5 -o p5.csv",
      dir.path());
  REQUIRE(d5.exit_code == 0);
  CHECK(workspan::read_csv(dir / "p5.csv").values.rows() == 25);
}

TEST_CASE("cli landmarks: bad input exits 1 with one error line and writes nothing",
          "[landmarks][cli]") {
  ScratchDir dir;
  write_spheres(dir);
  workspan::TriangleMesh open = workspan::icosphere_mesh(1.0, 2);
  open.F.conservativeResize(open.F.rows() - 3, 3);
  workspan::write_mesh_ply(dir / "open.ply", open);
  const std::size_t files = dir.file_count();
  const std::string base = "landmarks -o pairs.csv --rays rays.ply ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--master open.ply --slave outer.ply --method paper-rays", "open.ply"},
      {"--master inner.ply --slave missing.ply --method paper-rays", "missing.ply"},
      {"--master inner.ply --slave outer.ply --method paper-rays --d 1", "--d 1"},
      {"--master inner.ply --slave outer.ply --method fibonacci --count 4", "--count 4"},
      {"--master inner.ply --slave outer.ply --method angle-matched --count 3", "--count 3"},
      {"--master inner.ply --slave outer.ply --method paper-rays --d 2", "pairs"},
      {"--master inner.ply --slave outer.ply --method spiral", "spiral"},
      {"--master inner.ply --slave outer.ply --method paper-rays --centre middle", "middle"},
      {"--master inner.ply --slave outer.ply --method paper-rays --centre deep", "'deep'"},
  };
  for (const auto& [args, named] : cases) {
    INFO(args);
    const auto r = run_workspan(base + args, dir.path());
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, StartsWith("workspan: error: ") && Contains(named));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(dir.file_count() == files);  // no pairs.csv, no rays.ply, no temporary
  }
  const auto usage =
      run_workspan("landmarks --master inner.ply --slave outer.ply -o p.csv", dir.path());
  CHECK(usage.exit_code == 2);  // --method is required
  CHECK(dir.file_count() == files);
}

TEST_CASE(
    "cli landmarks: --centre deepest casts the rays from the deepest point and reports its "
    "inscribed radius",
    "[landmarks][cli]") {
  ScratchDir dir;
  // An off-centre convex master: a stretched box with one corner cut off.
  Eigen::MatrixX3d P(10, 3);
  P << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 0, 1, 0, 1, 0, 1, 1, 1, 1, 0.2, 1, 0.2, 1, 0.2, 1,
      1;
  P = (P * Eigen::Vector3d(0.3, 0.2, 0.15).asDiagonal()).rowwise() +
      Eigen::RowVector3d(0.1, -0.2, 0.3);
  const workspan::TriangleMesh master = workspan::convex_hull(P);
  workspan::write_mesh_ply(dir / "master.ply", master);
  workspan::write_mesh_ply(dir / "slave.ply", workspan::icosphere_mesh(0.1, 3));
  const auto r = run_workspan(
      "landmarks --master master.ply --slave slave.ply --method fibonacci --count 200 "
      "--centre deepest -o pairs.csv --report report.json",
      dir.path());
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Contains("deepest"));
  const auto j = nlohmann::json::parse(workspan::test::read_text(dir / "report.json"));
  const auto& m = j.at("master");
  CHECK(m.at("centre_method") == "deepest");
  CHECK(m.at("origin_method") == "deepest");
  const workspan::Normalisation n =
      workspan::normalisation(master, workspan::CentreMethod::Deepest);
  const Eigen::Vector3d origin(m.at("origin")[0].get<double>(), m.at("origin")[1].get<double>(),
                               m.at("origin")[2].get<double>());
  CHECK((origin - n.centre).norm() < 1e-12);
  CHECK(m.at("inscribed_radius_m").get<double>() > 0.0);
  // Each pair's master point lies on its Fibonacci ray from that origin (normalised frame).
  const workspan::CsvTable t = workspan::read_csv(dir / "pairs.csv");
  REQUIRE(t.values.rows() == 200);
  const Eigen::MatrixX3d D = workspan::fibonacci_directions(200);
  for (Eigen::Index i = 0; i < t.values.rows(); ++i) {
    const Eigen::Vector3d q =
        (t.values.row(i).head<3>().transpose() - origin).cwiseQuotient(n.scale);
    CHECK(q.normalized().cross(D.row(i).transpose()).norm() < 1e-9);
    CHECK(q.dot(D.row(i).transpose()) > 0.0);
  }
  // The default stays the paper's median.
  const auto median = run_workspan(
      "landmarks --master master.ply --slave slave.ply --method fibonacci -o p2.csv --report "
      "r2.json",
      dir.path());
  REQUIRE(median.exit_code == 0);
  CHECK(nlohmann::json::parse(workspan::test::read_text(dir / "r2.json"))
            .at("master")
            .at("origin_method") == "median");

  const auto bad = run_workspan(
      "landmarks --master master.ply --slave slave.ply --method fibonacci --centre deep -o p3.csv",
      dir.path());
  CHECK(bad.exit_code == 1);
  CHECK_THAT(bad.err, StartsWith("workspan: error: ") && Contains("'deep'") && Contains("deepest"));
}
