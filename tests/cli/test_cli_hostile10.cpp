// SPDX-License-Identifier: GPL-3.0-or-later
// The command line against the tenth hostile-input sweep: each finding reproduced small, on
// the workspan binary.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "support/cli_checks.h"
#include "support/support.h"

using workspan::test::check_one_line;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;
namespace fs = std::filesystem;

TEST_CASE("cli hostile 10: a flag that the chosen method does not use is refused, not ignored",
          "[cli][hardening]") {
  ScratchDir dir;
  REQUIRE(run_workspan("simulate --scenario mug --seed 1 --duration 2 -o m.csv", dir.path())
              .exit_code == 0);
  REQUIRE(run_workspan("boundary --method convex --in m.csv -o b.ply", dir.path()).exit_code == 0);
  // Each was exit 0, the flag without effect: the hull written for --slice-thickness, 100
  // Fibonacci rays cast for --d 5, a paper-kernel spline fitted for --support, text for --binary.
  const std::string boundary = "boundary --in m.csv -o o.ply --method ";
  struct Refused {
    std::string args, message;
  };
  const std::vector<Refused> refused = {
      {boundary + "convex --slice-thickness 0.01",
       "--slice-thickness is only used with --method slices (got --method convex); leave it out"},
      {boundary + "alpha-shape --axis x", "--axis is only used with --method slices"},
      {boundary + "slices --hull cgal", "--hull is only used with --method convex"},
      {boundary + "convex --alpha 0.01",
       "--alpha is only used with --method alpha-shape or alpha-wrap (got --method convex)"},
      {boundary + "alpha-shape --offset 0.001", "--offset is only used with --method alpha-wrap"},
      {boundary + "slices --alpha-fraction 0.05",
       "--alpha-fraction is only used with --method alpha-wrap"},
      {boundary + "convex --offset-fraction 0.01",
       "--offset-fraction is only used with --method alpha-wrap"},
      // Both were taken, --alpha winning.
      {boundary + "alpha-wrap --alpha 0.01 --alpha-fraction 0.05",
       "--alpha and --alpha-fraction both set alpha-wrap's alpha; give one of them"},
      {boundary + "alpha-wrap --offset 0.001 --offset-fraction 0.01",
       "--offset and --offset-fraction both set alpha-wrap's offset"},
      {"landmarks --master b.ply --slave b.ply -o l.csv --method fibonacci --d 5",
       "--d is only used with --method paper-rays (got --method fibonacci)"},
      {"landmarks --master b.ply --slave b.ply -o l.csv --method angle-matched --c-theta 0.3",
       "--c-theta is only used with --method paper-rays"},
      {"landmarks --master b.ply --slave b.ply -o l.csv --method fibonacci --c-phi 0.3",
       "--c-phi is only used with --method paper-rays"},
      {"landmarks --master b.ply --slave b.ply -o l.csv --method paper-rays --count 50",
       "--count is only used with --method fibonacci or angle-matched (got --method paper-rays)"},
      {"tps fit --source m.csv --target m.csv -o f.json --support 0.1",
       "--support is only used with --kernel wendland (got --kernel paper)"},
      {"tps fit --source m.csv --target m.csv -o f.json --kernel biharmonic --support 0.1",
       "--support is only used with --kernel wendland (got --kernel biharmonic)"},
      {"tps fit --source m.csv --target m.csv -o f.json --kernel wendland --support 0.1 "
       "--solver lu",
       "--solver is only used with --kernel paper or biharmonic (got --kernel wendland)"},
      {"tps fit --source m.csv --target m.csv -o f.json --solver lu --precision double",
       "--precision is only used with --solver nullspace (got --solver lu)"},
      {"convert --in m.csv -o o.csv --binary",
       "--binary is only used with a .ply output (got -o 'o.csv', which is written as text)"},
      {"filter --in m.csv -o o.pcd --binary --voxel 0.001",
       "--binary is only used with a .ply output (got -o 'o.pcd'"},
      {"map --master m.csv --slave-boundary b.ply -o o.json --landmarks paper-rays --count 50",
       "--count sets the fibonacci directions or angle-matched seeds; the paper rays are d = 10"},
      {"map --master m.csv --slave-boundary b.ply -o o.json --model tps --support 0.1 "
       "--allow-folds",
       "--support is the wendland kernel's radius, and --kernel biharmonic has none"},
  };
  for (const Refused& r : refused) {
    INFO(r.args);
    check_one_line(run_workspan(r.args, dir.path()), 1, r.message);
  }
  // --list runs nothing, so an --out or --only beside it did nothing either.
  check_one_line(run_workspan("reproduce --list --only fig2_sphere", dir.path()), 2,
                 "--only excludes --list");
  check_one_line(run_workspan("reproduce --list --out r", dir.path()), 2, "--out excludes --list");
  const std::vector<std::string> written = {"m.csv", "b.ply"};
  for (const auto& e : fs::directory_iterator(dir.path())) {
    const std::string name = e.path().filename().string();
    CHECK(std::find(written.begin(), written.end(), name) != written.end());
  }
  // The same flags where they are used still work.
  CHECK(run_workspan(boundary + "slices --axis x --slice-thickness 0.01", dir.path()).exit_code ==
        0);
  CHECK(run_workspan(boundary + "alpha-wrap --alpha-fraction 0.05 --offset 0.001", dir.path())
            .exit_code == 0);
  CHECK(run_workspan("landmarks --master b.ply --slave b.ply -o l.csv --method paper-rays --d 5 "
                     "--c-theta 0.3",
                     dir.path())
            .exit_code == 0);
  CHECK(run_workspan("convert --in m.csv -o o.PLY --binary", dir.path()).exit_code == 0);
}
