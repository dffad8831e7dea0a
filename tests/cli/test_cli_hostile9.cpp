// SPDX-License-Identifier: GPL-3.0-or-later
// The command line against the ninth hostile-input sweep: each finding reproduced small, on
// the workspan binary.
#include <catch2/catch.hpp>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "support/cli_checks.h"
#include "support/support.h"

using workspan::test::check_one_line;
using workspan::test::FileSizeLimit;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

/// The names in `dir`, hidden ones included.
std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

TEST_CASE("cli hostile 9: a write past ulimit -f is an error that leaves no file",
          "[cli][hardening]") {
  ScratchDir dir;
  REQUIRE(run_workspan("simulate --scenario mug --seed 1 --duration 10 -o m.csv", dir.path())
              .exit_code == 0);
  REQUIRE(fs::file_size(dir / "m.csv") > 200000);
  // Was: killed by SIGXFSZ (exit 153) with .o.partial-PID-0.csv left beside m.csv.
  for (const std::string out : {"o.csv", "o.ply", "o.pcd"}) {
    INFO(out);
    workspan::test::RunResult r;
    {
      const FileSizeLimit limit(64 * 1024);
      r = run_workspan("convert --in m.csv -o " + out, dir.path());
    }
    check_one_line(r, 1, "cannot write '" + out + "' (File too large)");
    CHECK_THAT(r.err, Catch::Matchers::Contains("the file size limit (ulimit -f)"));
    CHECK(names_in(dir.path()) == std::vector<std::string>{"m.csv"});
  }
  workspan::test::RunResult mesh;
  {
    const FileSizeLimit limit(4 * 1024);
    mesh = run_workspan("boundary --method convex --in m.csv -o b.ply", dir.path());
  }
  // Was "writing 'b.ply' failed; check the free disk space", with the disk far from full.
  check_one_line(mesh, 1, "writing 'b.ply' failed (File too large); check the free space");
  CHECK(names_in(dir.path()) == std::vector<std::string>{"m.csv"});
}

TEST_CASE("cli hostile 9: a boundary or region beyond 1e6 m or under 1e-6 m across is refused",
          "[cli][hardening]") {
  ScratchDir dir;
  // A closed outward cube with its corners at +-s (OFF).
  const auto scaled = [](const std::string& s) {
    std::string out = "OFF\n8 12 0\n";
    for (const char* x : {"-", ""}) {
      for (const char* y : {"-", ""}) {
        for (const char* z : {"-", ""}) out += x + s + " " + y + s + " " + z + s + "\n";
      }
    }
    return out +
           "3 0 1 3\n3 0 3 2\n3 4 6 7\n3 4 7 5\n3 0 4 5\n3 0 5 1\n3 2 3 7\n3 2 7 6\n"
           "3 0 2 6\n3 0 6 4\n3 1 5 7\n3 1 7 3\n";
  };
  workspan::test::write_text(dir / "cube.off", scaled("0.05"));
  workspan::test::write_text(dir / "huge.off", scaled("1e200"));
  workspan::test::write_text(dir / "tiny.off", scaled("1e-9"));
  REQUIRE(run_workspan("landmarks --method fibonacci --master cube.off --slave cube.off -o l.csv",
                       dir.path())
              .exit_code == 0);
  // Were exit 0: landmark rays 'from inf m' inside the huge cube, and a demonstration of
  // 1e200 m (or, of a sphere of 1e308 m, samples of 3e301 m) that every boundary method refuses.
  for (const std::string mesh : {"huge.off", "tiny.off"}) {
    INFO(mesh);
    check_one_line(
        run_workspan("landmarks --method fibonacci --master " + mesh + " --slave cube.off -o m.csv",
                     dir.path()),
        1, "master boundary '" + mesh + "' spans ");
    check_one_line(
        run_workspan("landmarks --method fibonacci --master cube.off --slave " + mesh + " -o m.csv",
                     dir.path()),
        1, "a boundary is 1e-06 to 1e+06 m across: give the coordinates in metres");
    check_one_line(run_workspan("simulate --scenario mesh --region " + mesh + " --seed 1 -o s.csv",
                                dir.path()),
                   1, "region mesh '" + mesh + "' spans ");
  }
  check_one_line(
      run_workspan("simulate --scenario sphere --dimensions 1e308 --seed 1 -o s.csv", dir.path()),
      1, "region 'sphere' spans inf m");
  check_one_line(run_workspan("simulate --scenario container --dimensions 1e200,1e200,1e200 "
                              "--seed 1 -o s.csv",
                              dir.path()),
                 1,
                 "more than the 1e+06 m a boundary may span; check its size in metres "
                 "(--dimensions)");
  CHECK(run_workspan("simulate --scenario sphere --dimensions 1e5 --seed 1 --duration 1 -o s.csv",
                     dir.path())
            .exit_code == 0);
  CHECK_FALSE(fs::exists(dir / "m.csv"));
}

TEST_CASE(
    "cli hostile 9: an empty field of a comma-separated flag or an empty filter step is a "
    "usage error",
    "[cli][hardening]") {
  ScratchDir dir;
  REQUIRE(run_workspan("simulate --scenario mug --seed 1 --duration 1 -o m.csv", dir.path())
              .exit_code == 0);
  // CLI11 dropped the empty fields: --ror ,8,1 ran as RADIUS 8, MIN 1, exit 0.
  for (const std::string flag : {"--ror ,8,1", "--ror 0.01,,2", "--sor 8,1,", "--sor=,8,1"}) {
    INFO(flag);
    check_one_line(run_workspan("filter --in m.csv -o f.csv " + flag, dir.path()), 2,
                   "an empty field in '");
  }
  check_one_line(run_workspan("simulate --scenario container --dimensions 0.1 0.2, 0.3 --seed 1 "
                              "-o s.csv",
                              dir.path()),
                 2, "an empty field in '0.2,' of '--dimensions'; give a value between every two");
  // map --filter ';' ran no filter at all, where the preset filters.
  for (const std::string spec : {";", "ror;", "sor;;ror"}) {
    INFO(spec);
    check_one_line(
        run_workspan("map --master m.csv --slave m.csv -o o.json --filter '" + spec + "'",
                     dir.path()),
        1, "--filter: filter steps '" + spec + "' hold an empty step");
  }
  CHECK(run_workspan("filter --in m.csv -o f.csv --ror 0.01,2", dir.path()).exit_code == 0);
  CHECK(run_workspan("convert --in m.csv -o ',,c.csv'", dir.path()).exit_code == 0);
  CHECK_FALSE(fs::exists(dir / "o.json"));
  CHECK_FALSE(fs::exists(dir / "s.csv"));
}

TEST_CASE("cli hostile 9: simulate --scenario mesh refuses --dimensions", "[cli][hardening]") {
  ScratchDir dir;
  workspan::test::write_text(dir / "tet.off",
                             "OFF\n4 4 0\n0 0 0\n0.1 0 0\n0 0.1 0\n0 0 0.1\n"
                             "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  // Was exit 0: the region kept the mesh's size and the flag was ignored.
  check_one_line(run_workspan("simulate --scenario mesh --region tet.off --dimensions 1 --seed 1 "
                              "--duration 1 -o s.csv",
                              dir.path()),
                 1,
                 "--dimensions sets the size of a built-in object; the scenario 'mesh' has the "
                 "size of its region mesh");
  CHECK_FALSE(fs::exists(dir / "s.csv"));
  CHECK(run_workspan("simulate --scenario mesh --region tet.off --seed 1 --duration 1 -o s.csv",
                     dir.path())
            .exit_code == 0);
}

TEST_CASE("cli hostile 9: the commands run on a 64 KiB stack (ulimit -s 64)", "[cli][hardening]") {
#ifdef WORKSPAN_TESTS_ASAN
  WARN("not run under AddressSanitizer: its larger stack frames do not fit in 64 KiB");
  return;
#endif
  ScratchDir dir;
  REQUIRE(run_workspan("simulate --scenario mug --seed 1 --duration 5 -o m.csv", dir.path())
              .exit_code == 0);
  // Every file was read through a 64 KiB buffer on the stack: SIGSEGV (exit 139) at once.
  for (const std::string args :
       {"convert --in m.csv -o o.ply", "boundary --method convex --in m.csv -o b.ply"}) {
    INFO(args);
    const std::string command = "cd " + workspan::test::quoted(dir.path()) +
                                " && (ulimit -s 64 && exec '" WORKSPAN_EXE "' " + args +
                                ") >/dev/null 2>&1";
    const int status = std::system(command.c_str());
    CHECK((WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status)) == 0);
  }
}
