// SPDX-License-Identifier: GPL-3.0-or-later
// `workspan map` (CLI contract): MAP.json for apply, the embedded slave boundary for
// apply --clamp, --export, presets and overrides, one-line errors and no partial output.
// Runs the real binary on short simulated demonstrations written by `workspan simulate`.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "common/csv.h"
#include "io/mesh_io.h"
#include "mapping/clamp.h"
#include "mapping/mapping_file.h"
#include "mapping/radial.h"
#include "mesh/primitives.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using workspan::test::read_text;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;

namespace {

void write_demos(const ScratchDir& dir) {
  REQUIRE(run_workspan("simulate --scenario container --seed 1 --duration 6 --rate 500 -o m.csv",
                       dir.path())
              .exit_code == 0);
  REQUIRE(
      run_workspan("simulate --scenario mug --seed 2 --duration 6 --rate 500 -o s.csv", dir.path())
          .exit_code == 0);
}

}  // namespace

TEST_CASE("cli map: MAP.json goes to apply, and apply --clamp uses its slave boundary",
          "[pipeline][cli]") {
  ScratchDir dir;
  write_demos(dir);
  const auto r = run_workspan("map --master m.csv --slave s.csv -o map.json", dir.path());
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, StartsWith("map: preset recommended") && Contains("wrote map.json"));

  // The recorded samples map inside the slave boundary (the radial model keeps the master
  // boundary inside it); points beyond the recording, the samples pushed out by half their
  // distance from their mean, land outside and give the clamp work.
  const Eigen::MatrixX3d P = workspan::read_csv_points(dir / "m.csv");
  const Eigen::RowVector3d mean = P.colwise().mean();
  const Eigen::MatrixX3d far = (1.5 * (P.rowwise() - mean)).rowwise() + mean;
  workspan::write_csv(dir / "far.csv", {"x", "y", "z"}, far);
  const auto raw = run_workspan("apply map.json --in far.csv -o raw.csv", dir.path());
  REQUIRE(raw.exit_code == 0);
  const auto clamped = run_workspan("apply map.json --in far.csv -o q.csv --clamp", dir.path());
  REQUIRE(clamped.exit_code == 0);
  CHECK_THAT(clamped.out, Contains("slave boundary in 'map.json'"));
  const auto boundary = workspan::read_mapping_boundary(dir / "map.json");
  REQUIRE(boundary);
  const workspan::BoundaryClamp slave(*boundary);
  const Eigen::MatrixX3d Q = workspan::read_csv_points(dir / "q.csv");
  const Eigen::MatrixX3d G = workspan::read_csv_points(dir / "raw.csv");
  Eigen::Index outside_before = 0;
  for (Eigen::Index i = 0; i < Q.rows(); ++i) {
    CHECK(slave.signed_distance(Q.row(i).transpose()) <= 1e-12);  // 100 % inside
    outside_before += !slave.contains(G.row(i).transpose());
  }
  CHECK(outside_before > 0);  // the clamp had work to do
  CHECK_THAT(clamped.out, Contains("clamped " + std::to_string(outside_before) + " of 3000"));

  // A mesh named with --boundary wins over the embedded one.
  const workspan::TriangleMesh box =
      workspan::box_mesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(0.01),
                         workspan::BoxDiagonal::OtherDiagonal);
  workspan::write_mesh_ply(dir / "box.ply", box);
  const auto named =
      run_workspan("apply map.json --in m.csv -o b.csv --clamp --boundary box.ply", dir.path());
  REQUIRE(named.exit_code == 0);
  CHECK_THAT(named.out, Contains("'box.ply'"));
  const Eigen::MatrixX3d B = workspan::read_csv_points(dir / "b.csv");
  CHECK(B.minCoeff() >= -1e-12);
  CHECK(B.maxCoeff() <= 0.01 + 1e-12);
}

TEST_CASE("cli map: the same result as the single-stage commands, byte for byte",
          "[pipeline][cli]") {
  ScratchDir dir;
  write_demos(dir);
  // The recommended preset's stages with the paper's spline model.
  REQUIRE(run_workspan("map --master m.csv --slave s.csv -o map.json --filter none --model tps "
                       "--allow-folds --export ex",
                       dir.path())
              .exit_code == 0);
  REQUIRE(run_workspan("boundary --method convex --in m.csv -o bm.ply", dir.path()).exit_code == 0);
  REQUIRE(run_workspan("boundary --method convex --in s.csv -o bs.ply", dir.path()).exit_code == 0);
  REQUIRE(run_workspan("landmarks --master bm.ply --slave bs.ply --method fibonacci --centre "
                       "deepest -o pairs.csv",
                       dir.path())
              .exit_code == 0);
  CHECK(read_text(dir / "bm.ply") == read_text(dir / "ex/master_boundary.ply"));
  CHECK(read_text(dir / "bs.ply") == read_text(dir / "ex/slave_boundary.ply"));
  CHECK(read_text(dir / "pairs.csv") == read_text(dir / "ex/landmarks.csv"));
  const workspan::CsvTable pairs = workspan::read_csv(dir / "pairs.csv");
  workspan::write_csv(dir / "src.csv", {"x", "y", "z"}, pairs.values.leftCols(3));
  workspan::write_csv(dir / "dst.csv", {"x", "y", "z"}, pairs.values.rightCols(3));
  REQUIRE(run_workspan("tps fit --source src.csv --target dst.csv --kernel biharmonic -o fit.json",
                       dir.path())
              .exit_code == 0);
  const auto fit = nlohmann::json::parse(read_text(dir / "fit.json"));
  auto map = nlohmann::json::parse(read_text(dir / "map.json"));
  CHECK(map.contains("slave_boundary"));
  CHECK(map.contains("pipeline"));
  map.erase("slave_boundary");
  map.erase("pipeline");
  CHECK(map == fit);
}

TEST_CASE("cli map: --export writes every intermediate result", "[pipeline][cli]") {
  ScratchDir dir;
  write_demos(dir);
  const auto r = run_workspan(
      "map --master m.csv --slave s.csv -o map.json --preset paper --allow-folds --export out/ex",
      dir.path());
  REQUIRE(r.exit_code == 0);
  for (const char* f : {"master_samples.csv", "slave_samples.csv", "master_boundary.ply",
                        "slave_boundary.ply", "landmarks.csv", "landmark_rays.ply",
                        "landmark_rays_tubes.ply", "mapped_master_boundary.ply", "report.json"}) {
    INFO(f);
    CHECK(std::filesystem::is_regular_file(dir / "out/ex" / f));
  }
  const workspan::CsvTable samples = workspan::read_csv(dir / "out/ex/master_samples.csv");
  CHECK(samples.columns == std::vector<std::string>{"t", "x", "y", "z"});
  CHECK(samples.values.rows() == 2000);  // the paper preset's eq. 8
  const workspan::CsvTable pairs = workspan::read_csv(dir / "out/ex/landmarks.csv");
  CHECK(pairs.columns == std::vector<std::string>{"mx", "my", "mz", "sx", "sy", "sz"});
  CHECK(pairs.values.rows() == 100);
  CHECK_THAT(read_text(dir / "out/ex/landmark_rays.ply"), Contains("element edge 200"));
  const auto report = nlohmann::json::parse(read_text(dir / "out/ex/report.json"));
  CHECK(report.at("pipeline").at("preset") == "paper");
  CHECK(report.at("fit").at("max_residual_m").get<double>() < 1e-12);
  const double inside =
      report.at("check").at("master_boundary_vertices_inside_slave").get<double>();
  CHECK(inside >= 0.0);
  CHECK(inside <= 1.0);
  const workspan::TriangleMesh mapped =
      workspan::read_mesh(dir / "out/ex/mapped_master_boundary.ply");
  const workspan::TriangleMesh master = workspan::read_mesh(dir / "out/ex/master_boundary.ply");
  // g(master boundary) is measured and written on a subdivision of the master boundary.
  CHECK(mapped.F.rows() >= master.F.rows());
  CHECK(report.at("check").at("quality").at("grid").at("points").get<int>() > 0);
  // The demonstrations were recorded at 500 Hz (their t column): the smoothness per second
  // is per sample times 500, not the 1 kHz a recording without t is taken to have.
  const auto& q = report.at("check").at("quality");
  CHECK(q.at("sample_rate_hz").get<double>() == Approx(500.0).epsilon(1e-9));
  CHECK(q.at("smoothness_p999_per_s").get<double>() ==
        Approx(500.0 * q.at("smoothness_p999").get<double>()));
}

TEST_CASE("cli map: --slave-boundary with --export writes the export, slave_samples.csv a header",
          "[pipeline][cli]") {
  ScratchDir dir;
  write_demos(dir);
  workspan::write_mesh_ply(dir / "object.ply",
                           workspan::icosphere_mesh(0.08, 3, Eigen::Vector3d(0.3, 0.0, 0.1)));
  const auto r = run_workspan(
      "map --master m.csv --slave-boundary object.ply -o map.json --export ex", dir.path());
  REQUIRE(r.exit_code == 0);
  CHECK(read_text(dir / "ex/slave_samples.csv") == "x,y,z\n");
  for (const char* f : {"master_samples.csv", "master_boundary.ply", "slave_boundary.ply",
                        "landmarks.csv", "mapped_master_boundary.ply", "report.json"}) {
    INFO(f);
    CHECK(std::filesystem::is_regular_file(dir / "ex" / f));
  }
  const auto report = nlohmann::json::parse(read_text(dir / "ex/report.json"));
  CHECK(report.at("check").at("quality").at("samples").at("fraction").get<double>() == 0.0);
}

TEST_CASE("cli map: a fine slave object is thinned to an inner polytope for the radial hull",
          "[pipeline][cli]") {
  ScratchDir dir;
  write_demos(dir);
  // 20,480 triangles, each its own plane: more than the radial model's slave hull takes as it
  // is (kMaxSlavePlanes in pipeline.cpp).
  const workspan::TriangleMesh object =
      workspan::icosphere_mesh(0.08, 5, Eigen::Vector3d(0.3, 0.0, 0.1));
  workspan::write_mesh_ply(dir / "object.ply", object);
  const auto r =
      run_workspan("map --master m.csv --slave-boundary object.ply -o map.json", dir.path());
  REQUIRE(r.exit_code == 0);
  const workspan::Mapping g = workspan::read_map(dir / "map.json");
  REQUIRE(g.radial() != nullptr);
  const Eigen::MatrixX3d& planes = g.radial()->parts().hulls.slave_planes;
  CHECK(planes.rows() > 100);
  CHECK(planes.rows() < object.F.rows() / 4);
  // A polytope inside the object and close to it: in the slave frame each plane a . q = 1,
  // at distance 1 / |a| from the ray origin along n = a / |a|, lies no farther out than the
  // object's support h(n) = max over its vertices of n . q, and within 1 % of its extent.
  const workspan::RadialFrame& f = g.radial()->parts().slave;
  const Eigen::MatrixX3d Q =
      (object.V.rowwise() - f.origin.transpose()).array().rowwise() / f.scale.transpose().array();
  double deepest = 0.0, beyond = -1.0;
  for (Eigen::Index p = 0; p < planes.rows(); ++p) {
    const Eigen::Vector3d a = planes.row(p).transpose();
    const double h = (Q * a.normalized()).maxCoeff(), d = 1.0 / a.norm();
    deepest = std::max(deepest, h - d);
    beyond = std::max(beyond, d - h);
  }
  INFO("deepest " << deepest << ", beyond " << beyond);
  CHECK(beyond <= 1e-12);
  CHECK(deepest <= 0.01);
}

TEST_CASE("cli map: flags override the preset wherever they stand", "[pipeline][cli]") {
  ScratchDir dir;
  write_demos(dir);
  REQUIRE(run_workspan("map --kernel paper --preset paper --boundary convex --master m.csv "
                       "--slave s.csv -o a.json --allow-folds",
                       dir.path())
              .exit_code == 0);
  REQUIRE(run_workspan("map --preset paper --allow-folds --master m.csv --slave s.csv -o b.json "
                       "--kernel paper --boundary convex",
                       dir.path())
              .exit_code == 0);
  CHECK(read_text(dir / "a.json") == read_text(dir / "b.json"));
  const auto a = nlohmann::json::parse(read_text(dir / "a.json"));
  CHECK(a.at("pipeline").at("preset") == "paper");
  CHECK(a.at("pipeline").at("boundary").at("method") == "convex");
  CHECK(a.at("pipeline").at("filter") == "downsample=2000");
  CHECK(a.at("kernel") == "paper");

  REQUIRE(run_workspan("map --master m.csv --slave s.csv -o c.json --model tps --allow-folds "
                       "--kernel wendland --support 0.2 --lambda 1e-9",
                       dir.path())
              .exit_code == 0);
  const auto c = nlohmann::json::parse(read_text(dir / "c.json"));
  CHECK(c.at("kernel") == "wendland");
  CHECK(c.at("support") == 0.2);
  CHECK(c.at("lambda") == 1e-9);
  CHECK(c.at("pipeline").at("preset") == "recommended");
}

TEST_CASE("cli map: bad input exits 1 with one error line and leaves no output",
          "[pipeline][cli]") {
  ScratchDir dir;
  write_demos(dir);
  workspan::test::write_text(dir / "flat.csv",
                             "x,y,z\n0,0,0\n1,0,0\n0,1,0\n1,1,0\n0.5,0.2,0\n"
                             "0.2,0.5,0\n0.3,0.3,0\n0.7,0.1,0\n0.1,0.9,0\n"
                             "0.9,0.9,0\n0.4,0.6,0\n0.6,0.4,0\n0.2,0.2,0\n"
                             "0.8,0.3,0\n0.3,0.8,0\n0.5,0.5,0\n0.1,0.1,0\n"
                             "0.9,0.2,0\n0.2,0.7,0\n0.6,0.6,0\n0.4,0.4,0\n");
  workspan::test::write_text(dir / "afile", "not a folder\n");
  const std::size_t files = dir.file_count();
  const struct {
    const char* args;
    const char* says;
  } cases[] = {
      {"--master missing.csv --slave s.csv -o map.json --export ex", "missing.csv"},
      {"--master m.csv --slave s.csv -o map.json --filter downsample=5 --export ex",
       "only 5 of 3000"},
      {"--master m.csv --slave flat.csv -o map.json --export ex", "flat.csv"},
      {"--master m.csv --slave s.csv -o map.json --filter 'sor;bogus' --export ex", "bogus"},
      {"--master m.csv --slave s.csv -o map.json --lambda -1 --export ex", "lambda"},
      {"--master m.csv --slave s.csv -o map.json --model tps --kernel wendland --export ex",
       "--support"},
      {"--master m.csv --slave s.csv -o map.json --kernel paper --export ex",
       "radial model has no kernel"},
      {"--master m.csv --slave-boundary missing.ply -o map.json --export ex", "missing.ply"},
      // The paper's spline folds on these demonstrations: refused, nothing written.
      {"--master m.csv --slave s.csv -o map.json --preset paper --export ex", "--allow-folds"},
      {"--master m.csv --slave s.csv -o map.json --export afile", "afile"},
      {"--master m.csv --slave s.csv -o nowhere/map.json --export ex", "nowhere"},
      // A singular fit: with lambda = 0 a Wendland support 10^5 times the workspace makes K
      // a matrix of ones to within rounding (measured: "not positive definite").
      {"--master m.csv --slave s.csv -o map.json --model tps --kernel wendland --support 10000 "
       "--export ex",
       "spline fit"},
  };
  for (const auto& c : cases) {
    INFO(c.args);
    const auto r = run_workspan(std::string("map ") + c.args, dir.path());
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, StartsWith("workspan: error: ") && Contains(c.says));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(dir.file_count() == files);  // no map.json, no export folder, no temporary
  }
  // Bad usage: exit 2.
  CHECK(run_workspan("map --master m.csv -o map.json", dir.path()).exit_code == 2);
  CHECK(run_workspan("map --master m.csv --slave s.csv --slave-boundary b.ply -o map.json",
                     dir.path())
            .exit_code == 2);
  CHECK(run_workspan("map --master m.csv --slave s.csv -o map.json --preset best", dir.path())
            .exit_code == 2);
}
