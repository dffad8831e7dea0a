// SPDX-License-Identifier: GPL-3.0-or-later
// `workspan landmarks` (shared CLI contract): the pairs file, the ray line set, exit codes and
// no partial output. Runs the real binary on meshes generated here.
#include <catch2/catch.hpp>

#include "common/csv.h"
#include "io/mesh_io.h"
#include "landmarks/shapes_for_tests.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;

namespace {

void write_spheres(const ScratchDir& dir) {
  workspan::write_mesh_ply(dir / "inner.ply", workspan::test::icosphere(1.0, 3));
  workspan::write_mesh_ply(dir / "outer.ply", workspan::test::icosphere(2.0, 3));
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
  workspan::TriangleMesh open = workspan::test::icosphere(1.0, 2);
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
