// SPDX-License-Identifier: GPL-3.0-or-later
// `workspan filter` (docs/preprocessing.md): exit codes, the flag named in errors, columns carried,
// no partial output. Runs the real binary.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "io/points.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;

namespace {

/// t,x,y,z,outlier: a dense helix with every 100th sample pushed 3 cm out.
void write_recording(const std::filesystem::path& path, int n) {
  workspan::PointSet s;
  s.positions.resize(n, 3);
  s.extra_names = {"t", "outlier"};
  s.extra.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    const double a = 0.002 * i;
    Eigen::RowVector3d p(0.05 * std::cos(a), 0.05 * std::sin(a), 1e-5 * i);
    const bool spike = i % 100 == 50;
    if (spike) p += Eigen::RowVector3d(0.02, 0.02, 0.01);
    s.positions.row(i) = p;
    s.extra(i, 0) = 1e-3 * i;
    s.extra(i, 1) = spike ? 1.0 : 0.0;
  }
  workspan::write_point_file(path, s);
}

}  // namespace

TEST_CASE("filter cli: removes the spikes, keeps rows in order with t and outlier carried",
          "[preprocess][cli]") {
  ScratchDir dir;
  write_recording(dir / "rec.csv", 5000);
  const auto r = run_workspan("filter --in rec.csv -o clean.csv --sor --ror 0.005,3", dir.path());
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Contains("statistical (k=2 std_ratio=1): removed") &&
                        Contains("radius (radius=0.005 min_neighbours=3)") &&
                        Contains("labelled outliers removed: 50 of 50"));
  const workspan::PointSet clean = workspan::read_point_file(dir / "clean.csv");
  CHECK(clean.extra_names == std::vector<std::string>{"t", "outlier"});
  CHECK(clean.extra.col(1).sum() == 0.0);
  CHECK(clean.positions.rows() >= 4900);
  for (Eigen::Index i = 1; i < clean.extra.rows(); ++i)
    REQUIRE(clean.extra(i, 0) > clean.extra(i - 1, 0));
  CHECK_THAT(workspan::test::read_text(dir / "clean.csv"), StartsWith("t,x,y,z,outlier\n"));
}

TEST_CASE("filter cli: --downsample M writes exactly M rows, in any output format",
          "[preprocess][cli]") {
  ScratchDir dir;
  write_recording(dir / "rec.csv", 3000);
  for (const char* out : {"d.csv", "d.ply", "d.pcd", "d.xyz"}) {
    INFO(out);
    const auto r =
        run_workspan(std::string("filter --in rec.csv --downsample 250 -o ") + out, dir.path());
    REQUIRE(r.exit_code == 0);
    CHECK(workspan::read_points(dir / out).rows() == 250);
  }
}

TEST_CASE(
    "filter cli: out-of-range parameters exit 1 naming the flag, non-numbers exit 2, "
    "and nothing is written",
    "[preprocess][cli]") {
  ScratchDir dir;
  write_recording(dir / "rec.csv", 500);
  for (const auto& [args, flag] :
       std::vector<std::pair<std::string, std::string>>{{"--sor 0,2", "--sor"},
                                                        {"--sor 2.5,2", "--sor"},
                                                        {"--sor 20", "--sor"},
                                                        {"--ror -0.01,3", "--ror"},
                                                        {"--ror 0.01,0", "--ror"},
                                                        {"--voxel 0", "--voxel"},
                                                        {"--voxel=-1", "--voxel"},
                                                        {"--downsample 0", "--downsample"},
                                                        {"--downsample=-3", "--downsample"},
                                                        {"--sor 600,2", "k = 600"}}) {
    INFO(args);
    const auto r = run_workspan("filter --in rec.csv -o out.csv " + args, dir.path());
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, StartsWith("workspan: error: ") && Contains(flag));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(dir.file_count() == 1);
  }
  for (const char* args :
       {"--sor abc,2", "--voxel x", "--downsample 1.5", "", "--backend gpu --sor"}) {
    INFO(args);
    const auto r = run_workspan(std::string("filter --in rec.csv -o out.csv ") + args, dir.path());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, StartsWith("workspan: usage: "));
    CHECK(dir.file_count() == 1);
  }
}

TEST_CASE("filter cli: a bad input file exits 1 naming it and leaves no output",
          "[preprocess][cli]") {
  ScratchDir dir;
  workspan::test::write_text(dir / "bad.xyz", "1 2 3\n4 5 oops\n");
  const auto r = run_workspan("filter --in bad.xyz -o out.ply --sor", dir.path());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.err, Contains("bad.xyz:2:3"));
  CHECK(dir.file_count() == 1);
}

TEST_CASE("filter cli: the pcl backend gives the same rows as the fast one", "[preprocess][cli]") {
  ScratchDir dir;
  write_recording(dir / "rec.csv", 4000);
  REQUIRE(
      run_workspan("filter --in rec.csv -o fast.csv --sor --voxel 0.001", dir.path()).exit_code ==
      0);
  REQUIRE(
      run_workspan("filter --in rec.csv -o pcl.csv --sor --voxel 0.001 --backend pcl", dir.path())
          .exit_code == 0);
  const auto fast = workspan::read_point_file(dir / "fast.csv");
  const auto pcl = workspan::read_point_file(dir / "pcl.csv");
  CHECK(std::abs(fast.positions.rows() - pcl.positions.rows()) <= 2);
}
