// SPDX-License-Identifier: GPL-3.0-or-later
// `workspan boundary` through the real binary: outputs, report, exit codes, no partial files.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "common/csv.h"
#include "io/mesh_io.h"
#include "mesh/exact/measures.h"
#include "support/shapes.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;
using workspan::test::write_text;

TEST_CASE("cli boundary: each method writes a closed mesh and a report that agrees with it",
          "[boundary][cli]") {
  ScratchDir dir;
  const Eigen::MatrixX3d P = workspan::sample_shape(workspan::TestShape::CShape, 3000, 2);
  workspan::write_csv_points(dir / "demo.csv", P);
  for (const char* method : {"slices", "convex", "alpha-shape", "alpha-wrap"}) {
    INFO(method);
    const std::string out = std::string(method) + ".ply";
    const auto r = run_workspan(std::string("boundary --method ") + method + " --in demo.csv -o " +
                                    out + " --report r.json",
                                dir.path());
    REQUIRE(r.exit_code == 0);
    CHECK(r.err.empty());
    const workspan::TriangleMesh m = workspan::read_mesh(dir / out);
    CHECK(workspan::check_mesh(m).ok());
    const auto j = nlohmann::json::parse(workspan::test::read_text(dir / "r.json"));
    CHECK(j["method"] == method);
    CHECK(j["samples"] == 3000);
    CHECK(j["vertices"] == m.V.rows());
    CHECK(j["faces"] == m.F.rows());
    CHECK(j["volume_m3"].get<double>() == Approx(workspan::volume(m)).epsilon(1e-12));
    CHECK(j["area_m2"].get<double>() > 0.0);
    CHECK(j["fraction_inside"].get<double>() > 0.5);
    CHECK(j["seconds"]["boundary"].get<double>() >= 0.0);
    CHECK(j.contains("parameters"));
    CHECK(j["skipped_bands"].is_array());
  }
  const auto x = run_workspan(
      "boundary --method slices --axis x --slice-thickness 0.02 --binary --in demo.csv -o x.ply "
      "--report x.json",
      dir.path());
  REQUIRE(x.exit_code == 0);
  const auto j = nlohmann::json::parse(workspan::test::read_text(dir / "x.json"));
  CHECK(j["parameters"]["axis"] == "x");
  CHECK(j["parameters"]["slice_thickness_m"] == 0.02);
  CHECK(workspan::check_mesh(workspan::read_mesh(dir / "x.ply")).ok());
}

TEST_CASE("cli boundary: bad input exits 1 with one line naming the file, and writes nothing",
          "[boundary][cli]") {
  ScratchDir dir;
  write_text(dir / "three.csv", "x,y,z\n0,0,0\n1,0,0\n0,1,0\n");
  write_text(dir / "plane.csv", "x,y,z\n0,0,0\n1,0,0\n0,1,0\n1,1,0.0\n2,3,0\n");
  const Eigen::MatrixX3d P = workspan::sample_shape(workspan::TestShape::Sphere, 1000, 1);
  workspan::write_csv_points(dir / "ball.csv", P);
  const std::size_t files = dir.file_count();
  struct Case {
    const char* args;
    const char* names;
  };
  for (const Case& c : {Case{"--method convex --in three.csv", "three.csv"},
                        Case{"--method alpha-wrap --in plane.csv", "plane.csv"},
                        Case{"--method convex --in missing.csv", "missing.csv"},
                        Case{"--method alpha-shape --alpha 1e-12 --in ball.csv", "alpha"},
                        Case{"--method slices --slice-thickness -1 --in ball.csv", "thickness"}}) {
    INFO(c.args);
    const auto r =
        run_workspan(std::string("boundary ") + c.args + " -o out.ply --report r.json", dir.path());
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, StartsWith("workspan: error: ") && Contains(c.names));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(dir.file_count() == files);  // no out.ply, no r.json, no temporary
  }
}

TEST_CASE("cli boundary: bad usage exits 2", "[boundary][cli]") {
  ScratchDir dir;
  for (const char* args : {"boundary --method hull --in a.csv -o b.ply",
                           "boundary --in a.csv -o b.ply", "boundary --method convex -o b.ply",
                           "boundary --method slices --axis y --in a.csv -o b.ply"}) {
    INFO(args);
    const auto r = run_workspan(args, dir.path());
    CHECK(r.exit_code == 2);
    CHECK(dir.file_count() == 0);
  }
}

TEST_CASE("cli boundary: zero, infinite and huge alpha, offset and thickness are refused",
          "[boundary][cli][hardening]") {
  ScratchDir dir;
  workspan::write_csv_points(dir / "demo.csv",
                             workspan::sample_shape(workspan::TestShape::Sphere, 800, 4));
  for (const char* flags :
       {"--method alpha-shape --alpha 0", "--method slices --slice-thickness 0",
        "--method alpha-wrap --offset inf", "--method alpha-wrap --offset 1e20",
        "--method alpha-wrap --offset-fraction 1e300", "--method alpha-wrap --alpha nan",
        "--method alpha-wrap --alpha-fraction -1", "--method slices --slice-thickness 1e9"}) {
    INFO(flags);
    const auto r =
        run_workspan(std::string("boundary ") + flags + " --in demo.csv -o b.ply", dir.path());
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, StartsWith("workspan: error: --") && Contains("outside"));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(dir.file_count() == 1);
  }
  // Within the flags' limits but too large for this 2 m workspace: the library refuses.
  const auto big =
      run_workspan("boundary --method alpha-wrap --offset 500 --in demo.csv -o b.ply", dir.path());
  CHECK(big.exit_code == 1);
  CHECK_THAT(big.err, StartsWith("workspan: error: ") && Contains("too large"));
  CHECK(dir.file_count() == 1);
  const auto help = run_workspan("boundary --help");
  CHECK_THAT(help.out, Contains("at most 1 diagonal") && Contains("in (0, 1]"));
  // Text that is no number stays a usage error.
  CHECK(run_workspan("boundary --method alpha-wrap --alpha abc --in demo.csv -o b.ply", dir.path())
            .exit_code == 2);
}

TEST_CASE("cli boundary: --hull cgal on the shipped datasets and on repeated points",
          "[boundary][cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "twice.csv", "x,y,z\n0,0,0\n1,0,0\n0,1,0\n0,0,1\n0,0,0\n1,0,0\n0,1,0\n0,0,1\n");
  for (const std::string& in :
       {workspan::test::source_path("datasets/container_outliers_demo.csv").string(),
        workspan::test::source_path("datasets/hypertonic_demo.csv").string(),
        (dir / "twice.csv").string()}) {
    INFO(in);
    const auto c =
        run_workspan("boundary --method convex --hull cgal --in '" + in + "' -o c.ply", dir.path());
    REQUIRE(c.exit_code == 0);
    const auto q = run_workspan("boundary --method convex --in '" + in + "' -o q.ply", dir.path());
    REQUIRE(q.exit_code == 0);
    const workspan::TriangleMesh mc = workspan::read_mesh(dir / "c.ply");
    const workspan::TriangleMesh mq = workspan::read_mesh(dir / "q.ply");
    CHECK(workspan::check_mesh(mc).ok());
    CHECK(workspan::volume(mc) == Approx(workspan::volume(mq)).epsilon(1e-9));
  }
}
