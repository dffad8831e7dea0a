// SPDX-License-Identifier: GPL-3.0-or-later
// The command-line contract (docs/command-line.md): exit codes, one-line errors, no
// partial output. Runs the real `workspan` binary.
#include <catch2/catch.hpp>

#include "common/version.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;
using workspan::test::write_text;

TEST_CASE("cli: --version prints the library version and exits 0", "[cli]") {
  const auto r = run_workspan("--version");
  CHECK(r.exit_code == 0);
  // The version, then the instruction set chosen at run time and the LAPACK.
  CHECK_THAT(r.out, StartsWith("workspan " + workspan::version() + "\nsimd: "));
  CHECK_THAT(r.out, Contains("\nlapack: OpenBLAS"));
}

TEST_CASE("cli: --threads before the command sets the thread count; a bad one is a usage error",
          "[cli]") {
  CHECK_THAT(run_workspan("--threads 1 --version").out, Contains(", 1 thread\n"));
  CHECK_THAT(run_workspan("--threads 3 --version").out, Contains(", 3 threads\n"));
  ScratchDir dir;
  const auto ok = run_workspan("--threads 1 simulate --scenario mug --seed 1 --duration 0.5 -o " +
                               (dir / "m.csv").string());
  CHECK(ok.exit_code == 0);
  for (const char* bad :
       {"--threads 0 --version", "--threads x --version", "--threads --version"}) {
    INFO(bad);
    const auto r = run_workspan(bad);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, StartsWith("workspan: usage: ") && Contains("--threads"));
  }
}

TEST_CASE("cli: --help lists the commands and exits 0", "[cli]") {
  const auto r = run_workspan("--help");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Contains("reproduce") && Contains("convert"));
}

TEST_CASE("cli: bad usage exits 2 with a usage line", "[cli]") {
  for (const char* args : {"--no-such-flag", "", "no-such-command", "convert --in a.csv",
                           "convert --in a.csv -o b.csv --bogus"}) {
    INFO(args);
    const auto r = run_workspan(args);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, StartsWith("workspan: usage: "));
  }
}

TEST_CASE("cli: bad input exits 1 with one error line naming the file, and writes nothing",
          "[cli]") {
  ScratchDir dir;
  write_text(dir / "bad.csv", "x,y,z\n1,2,3\n4,five,6\n");
  const auto r = run_workspan("convert --in bad.csv -o out.csv", dir.path());
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.err, StartsWith("workspan: error: ") && Contains("bad.csv:3:2"));
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK(dir.file_count() == 1);  // only bad.csv: no out.csv, no temporary

  const auto missing = run_workspan("convert --in missing.csv -o out.csv", dir.path());
  CHECK(missing.exit_code == 1);
  CHECK_THAT(missing.err, StartsWith("workspan: error: ") && Contains("missing.csv"));

  const auto no_folder = run_workspan("convert --in bad.csv -o nowhere/out.csv", dir.path());
  CHECK(no_folder.exit_code == 1);
  CHECK_THAT(no_folder.err, Contains("nowhere"));
}

TEST_CASE("cli: a successful command writes its output whole", "[cli]") {
  ScratchDir dir;
  write_text(dir / "p.csv", "t,x,y,z\n0,1,2,3\n");
  const auto r = run_workspan("convert --in p.csv -o q.csv", dir.path());
  CHECK(r.exit_code == 0);
  CHECK(workspan::test::read_text(dir / "q.csv") == "t,x,y,z\n0,1,2,3\n");
  CHECK(dir.file_count() == 2);
}

TEST_CASE("cli: a library error names the flags of the command that ran", "[cli]") {
  ScratchDir dir;
  const auto sim = [&](const std::string& args) {
    REQUIRE(run_workspan("simulate " + args, dir.path()).exit_code == 0);
  };
  sim("--scenario mug --seed 1 --duration 5 -o mug.csv --truth mug.ply");
  sim("--scenario pot --seed 2 --duration 5 -o pot.csv");
  write_text(dir / "open.ply",
             "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double "
             "y\nproperty double z\nelement face 2\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n");
  struct Case {
    const char *args, *says;
  };
  for (const Case& c : {
           Case{"landmarks --master mug.ply --slave mug.ply --method fibonacci --count 3 -o l.csv",
                "--count 3 is too small"},
           Case{"map --master mug.csv --slave pot.csv --count 3 -o m.json",
                "--count 3 is too small"},
           Case{"map --master mug.csv --slave pot.csv --master-sharpness 0 -o m.json",
                "--master-sharpness 0 is outside [1, 1e4]"},
           Case{"map --master mug.csv --slave pot.csv --model tps --margin 0 -o m.json",
                "need --model radial"},
           Case{"map --master mug.csv --slave pot.csv --end-slope 0.01 -o m.json",
                "--end-slope 0.01 is outside [0.05, 1]"},
           Case{"map --master mug.csv --slave pot.csv --model flow --end-slope 1 -o m.json",
                "--end-slope and --smoothness-goal need --model radial"},
           Case{"map --master mug.csv --slave pot.csv --smoothness-goal -1 -o m.json",
                "--smoothness-goal -1 must be a finite number >= 0"},
           Case{"map --master mug.csv --slave pot.csv --model flow --smoothness-goal 50 -o m.json",
                "--smoothness-goal need --model radial"},
           Case{"map --master mug.csv --slave pot.csv --rate 0 -o m.json",
                "--rate 0 must be the master recording's sample rate in Hz"},
           Case{"boundary --in mug.csv --method alpha-shape --alpha 1e-12 -o b.ply",
                "use --alpha >= "},
           Case{"simulate --scenario wrist --seed 1 --dimensions 0.1 0.2 -o w.csv",
                "--dimensions sets an object's size; the arm scenario 'wrist' takes "
                "--body-height instead"},
           // A parameter another command sets: named with that command.
           Case{"landmarks --master open.ply --slave mug.ply --method fibonacci -o l.csv",
                "recompute it with workspan boundary --method alpha-wrap or convex"},
       }) {
    INFO(c.args);
    const auto r = run_workspan(c.args, dir.path());
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, StartsWith("workspan: error: ") && Contains(c.says));
    CHECK_THAT(r.err, !Contains("\\x01") && !Contains("landmarks.") && !Contains("boundary."));
  }
}
