// SPDX-License-Identifier: GPL-3.0-or-later
// The command line against the second hostile-input campaign (issue 14, "tried again"): each
// class it found, reproduced small, exits 1 (or 2 for usage) with one line and leaves nothing.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <string>
#include <utility>

#include "io/mesh_io.h"
#include "mesh/primitives.h"
#include "support/cli_checks.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using workspan::test::check_one_line;
using workspan::test::read_text;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;
using workspan::test::write_text;

namespace {

// A closed, outward unit cube (PLY), with the faces' last line given: "3 1 7 3" keeps it
// consistent, "3 1 3 7" turns one face over.
std::string cube(const std::string& last_face) {
  return "ply\nformat ascii 1.0\nelement vertex 8\nproperty double x\nproperty double y\n"
         "property double z\nelement face 12\nproperty list uchar int vertex_indices\n"
         "end_header\n-.05 -.05 -.05\n-.05 -.05 .05\n-.05 .05 -.05\n-.05 .05 .05\n"
         ".05 -.05 -.05\n.05 -.05 .05\n.05 .05 -.05\n.05 .05 .05\n3 0 1 3\n3 0 3 2\n3 4 6 7\n"
         "3 4 7 5\n3 0 4 5\n3 0 5 1\n3 2 3 7\n3 2 7 6\n3 0 2 6\n3 0 6 4\n3 1 5 7\n" +
         last_face + "\n";
}

}  // namespace

TEST_CASE("cli hostile: a reader that goes away or a full standard output is an error",
          "[cli][hardening]") {
  ScratchDir dir;
  // The reader of the pipe is gone before the command starts (its end closed here), so the
  // command's printing fails with EPIPE, not killed by SIGPIPE, and it says so.
  int fds[2];
  REQUIRE(::pipe(fds) == 0);
  ::close(fds[0]);
  const pid_t pid = workspan::test::start_workspan(
      dir.path(),
      {"simulate", "--scenario", "mug", "--seed", "1", "--duration", "1", "-o", "x.csv"}, fds[1],
      "err");
  REQUIRE(pid > 0);
  ::close(fds[1]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 1);
  CHECK(std::filesystem::exists(dir / "x.csv"));  // the command's file is written
  const std::string err = read_text(dir / "err");
  CHECK_THAT(err, StartsWith("workspan: error: cannot write to the standard output"));
  CHECK(std::count(err.begin(), err.end(), '\n') == 1);
  // Standard output on a full disk, or closed: the same.
  for (const char* redirect : {">/dev/full", ">&-"}) {
    for (const char* args : {"--version", "--help",
                             "simulate --scenario mug --seed 1 "
                             "--duration 1 -o y.csv"}) {
      INFO(args << " " << redirect);
      const std::string c = "cd '" + dir.path().string() + "' && '" WORKSPAN_EXE "' " + args + " " +
                            redirect + " 2>err";
      const int s = std::system(c.c_str());
      REQUIRE(WIFEXITED(s));
      CHECK(WEXITSTATUS(s) == 1);
      const std::string e = read_text(dir / "err");
      CHECK_THAT(e, StartsWith("workspan: error: cannot write to the standard output"));
      CHECK(std::count(e.begin(), e.end(), '\n') == 1);
    }
  }
}

TEST_CASE("cli hostile: usage errors are one line and name the unknown command",
          "[cli][hardening]") {
  check_one_line(run_workspan("bogus"), 2, "unknown command 'bogus'");
  check_one_line(run_workspan("--threads 2 bogus"), 2, "unknown command 'bogus'");
  check_one_line(run_workspan("tps bogus"), 2, "unknown command 'tps bogus'");
  check_one_line(run_workspan("convert --in a.csv -o b.csv --bogus"), 2, "--bogus");
}

TEST_CASE("cli hostile: an empty value is refused, not read as the flag's default",
          "[cli][hardening]") {
  ScratchDir dir;
  REQUIRE(run_workspan("simulate --scenario mug --seed 1 --duration 1 -o s.csv", dir.path())
              .exit_code == 0);
  // A missing value: a usage error (exit 2), as `--method=` and `--c-theta 0.1abc` are (an
  // empty one exited 1).
  for (const char* args :
       {"boundary --method slices --in s.csv -o e.ply --slice-thickness ''",
        "boundary --method alpha-wrap --in s.csv -o e.ply --alpha ''",
        "filter --in s.csv -o e.csv --sor ''", "simulate --scenario mug --seed '' -o e.csv",
        "boundary --method '' --in s.csv -o e.ply"}) {
    INFO(args);
    const auto r = run_workspan(args, dir.path());
    check_one_line(r, 2, "an empty argument after '");
    CHECK(dir.file_count() == 1);  // s.csv only
  }
  // Commas alone: CLI11 split `--ror ,` into no values, so the defaults ran.
  for (const char* args :
       {"filter --in s.csv -o e.csv --ror ,", "filter --in s.csv -o e.csv --sor ,,"}) {
    INFO(args);
    check_one_line(run_workspan(args, dir.path()), 2, "an argument of commas only");
    CHECK(dir.file_count() == 1);
  }
  // After '=': `--sor=` and `--sor=,` ran the default steps of `--sor` alone (exit 0).
  check_one_line(run_workspan("filter --in s.csv -o e.csv --sor=", dir.path()), 2,
                 "an empty value in '--sor='; give a value, or leave the flag out for its "
                 "default");
  check_one_line(run_workspan("filter --in s.csv -o e.csv --ror=,", dir.path()), 2,
                 "a value of commas only (',') in '--ror=,'");
  CHECK(dir.file_count() == 1);
}

TEST_CASE("cli hostile: an empty number is a usage error, as one that does not parse is",
          "[cli][hardening]") {
  ScratchDir dir;
  workspan::write_mesh_ply(dir / "b.ply", workspan::icosphere_mesh(0.1, 2));
  const std::string landmarks =
      "landmarks --master b.ply --slave b.ply --method paper-rays -o l.csv --c-theta ";
  // `--c-theta ''` exited 1 where `--c-theta 0.1abc` exited 2.
  check_one_line(run_workspan(landmarks + "''", dir.path()), 2,
                 "workspan: usage: an empty argument after '--c-theta'; give a value, or leave "
                 "the flag out for its default (workspan --help");
  check_one_line(run_workspan(landmarks + "0.1abc", dir.path()), 2,
                 "--c-theta: 0.1abc is not a decimal number");
  check_one_line(run_workspan(landmarks + "0.1 --c-phi ''", dir.path()), 2,
                 "an empty argument after '--c-phi'");
  CHECK(dir.file_count() == 1);  // b.ply only
}

TEST_CASE("cli hostile: numbers past what a flag can mean are refused", "[cli][hardening]") {
  ScratchDir dir;
  check_one_line(
      run_workspan("simulate --scenario mug --seed 1 --resolution 1e-320 -o s.csv", dir.path()), 1,
      "--resolution");
  check_one_line(run_workspan("simulate --scenario mug --seed 1 --tremor 500 -o s.csv", dir.path()),
                 1, "--tremor");
  check_one_line(
      run_workspan("simulate --scenario wrist --seed 1 --body-height 9 -o s.csv", dir.path()), 1,
      "--body-height");
  check_one_line(
      run_workspan("simulate --scenario mug --seed 1 --dimensions 1,2,3 -o s.csv", dir.path()), 1,
      "--dimensions");
  check_one_line(run_workspan("simulate --scenario container --seed 1 --dimensions 0 0.1 0.1 -o "
                              "s.csv",
                              dir.path()),
                 1, "container width (--dimensions) must be a positive number of metres (got 0)");
  check_one_line(
      run_workspan("simulate --scenario sphere --seed 1 --dimensions 1e-4 -o s.csv", dir.path()), 1,
      "(4.41 mm across); check its size in metres (--dimensions");
  REQUIRE(run_workspan("simulate --scenario mug --seed 1 --duration 1 -o s.csv", dir.path())
              .exit_code == 0);
  REQUIRE(run_workspan("map --master s.csv --slave s.csv -o m.json", dir.path()).exit_code == 0);
  check_one_line(run_workspan("replay m.json --in s.csv --rate 1e-320", dir.path()), 1, "--rate");
  check_one_line(run_workspan("replay m.json --in s.csv --seconds 1e-320", dir.path()), 1,
                 "--seconds 1e-320 is shorter than one tick at 1000 Hz");
  // WORKSPAN_THREADS as --threads: at most 1024.
  ::setenv("WORKSPAN_THREADS", "4096", 1);
  const auto threads = run_workspan("--version");
  ::unsetenv("WORKSPAN_THREADS");
  check_one_line(threads, 1, "WORKSPAN_THREADS=4096 is more than 1024");
  // A dense fit past its limit is refused before it assembles anything.
  std::string pairs = "x,y,z\n";
  for (int i = 0; i < 10001; ++i)
    pairs += std::to_string(i % 97) + "," + std::to_string(i / 97) + "," + std::to_string(i) + "\n";
  write_text(dir / "many.csv", pairs);
  check_one_line(run_workspan("tps fit --source many.csv --target many.csv -o t.json", dir.path()),
                 1, "too many landmarks (10001) for the dense fit");
  CHECK(!std::filesystem::exists(dir / "t.json"));
  // Pairs the spline cannot take name the two files they came from; a bad option names its flag.
  write_text(dir / "two.csv", "x,y,z\n0,0,0\n1,0,0\n");
  write_text(dir / "flat.csv", "x,y,z\n0,0,0\n1,0,0\n0,1,0\n1,1,0\n2,3,0\n");
  check_one_line(run_workspan("tps fit --source two.csv --target two.csv -o t.json", dir.path()), 1,
                 "the landmark pairs of 'two.csv' and 'two.csv': only 2 landmark pairs");
  check_one_line(run_workspan("tps fit --source flat.csv --target flat.csv -o t.json", dir.path()),
                 1,
                 "the landmark pairs of 'flat.csv' and 'flat.csv': the source landmarks are "
                 "coplanar");
  check_one_line(
      run_workspan("tps fit --source flat.csv --target flat.csv --lambda -1 -o t.json", dir.path()),
      1, "error: --lambda -1 is not a finite number");
  CHECK(!std::filesystem::exists(dir / "t.json"));
  // A filter step that cannot run on the samples names their file.
  check_one_line(run_workspan("filter --in two.csv --sor -o f.csv", dir.path()), 1,
                 "'two.csv': statistical outlier removal: k = 2 needs more than 2 points");
  // A spline's mapping file carries no slave boundary: --clamp names the file.
  write_text(dir / "five.csv", "x,y,z\n0,0,0\n1,0,0\n0,1,0\n0,0,1\n1,1,1\n");
  REQUIRE(
      run_workspan("tps fit --source five.csv --target five.csv -o f.json", dir.path()).exit_code ==
      0);
  check_one_line(run_workspan("apply f.json --in five.csv -o o.csv --clamp", dir.path()), 1,
                 "'f.json' carries none");
  CHECK(!std::filesystem::exists(dir / "o.csv"));
}

TEST_CASE("cli hostile: a clamp or slave boundary with a face turned, or flat, is refused",
          "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "good.ply", cube("3 1 7 3"));
  write_text(dir / "flip.ply", cube("3 1 3 7"));
  write_text(dir / "needle.ply",
             "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n"
             "property double z\nelement face 4\nproperty list uchar int vertex_indices\n"
             "end_header\n0 0 0\n0.05 0 0\n0 1e-12 0\n0 0 1e-12\n3 0 2 1\n3 0 1 3\n3 0 3 2\n"
             "3 1 2 3\n");
  REQUIRE(run_workspan("simulate --scenario mug --seed 1 --duration 2 -o s.csv", dir.path())
              .exit_code == 0);
  REQUIRE(run_workspan("map --master s.csv --slave s.csv -o m.json", dir.path()).exit_code == 0);
  CHECK(run_workspan("apply m.json --in s.csv -o g.csv --clamp --boundary good.ply", dir.path())
            .exit_code == 0);
  for (const char* args : {"apply m.json --in s.csv -o o.csv --clamp --boundary flip.ply",
                           "replay m.json --in s.csv --seconds 0.1 --clamp --boundary flip.ply"}) {
    INFO(args);
    check_one_line(run_workspan(args, dir.path()), 1, "inconsistent orientation");
  }
  check_one_line(
      run_workspan("map --master s.csv --slave-boundary needle.ply -o n.json", dir.path()), 1,
      "encloses no volume");
  CHECK(!std::filesystem::exists(dir / "o.csv"));
  CHECK(!std::filesystem::exists(dir / "n.json"));
}

TEST_CASE("cli hostile: an output over an input, in the wrong format or with too long a name",
          "[cli][hardening]") {
  ScratchDir dir;
  REQUIRE(run_workspan("simulate --scenario mug --seed 1 --duration 2 -o s.csv", dir.path())
              .exit_code == 0);
  const std::string demo = read_text(dir / "s.csv");
  std::filesystem::create_symlink("s.csv", dir / "link.csv");
  // Written over an input, under any spelling: refused, and the input is left as it was.
  for (const char* args : {"convert --in s.csv -o ./s.csv", "convert --in link.csv -o s.csv",
                           "filter --in s.csv -o s.csv --voxel 0.01"}) {
    INFO(args);
    const auto r = run_workspan(args, dir.path());
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, StartsWith("workspan: error: "));
    CHECK(read_text(dir / "s.csv") == demo);
  }
  check_one_line(run_workspan("convert --in s.csv -o ./s.csv", dir.path()), 1, "is the input");
  REQUIRE(run_workspan("boundary --method convex --in s.csv -o t.ply", dir.path()).exit_code == 0);
  const std::string mesh = read_text(dir / "t.ply");
  check_one_line(
      run_workspan(
          "landmarks --master t.ply --slave t.ply --method fibonacci -o l.csv --rays t.ply",
          dir.path()),
      1, "is the input 't.ply'");
  CHECK(read_text(dir / "t.ply") == mesh);
  CHECK(!std::filesystem::exists(dir / "l.csv"));
  // One format per output: the extension must say it.
  for (const char* args :
       {"boundary --method convex --in s.csv -o b.off",
        "boundary --method convex --in s.csv -o b.ply --report b.txt",
        "simulate --scenario mug --seed 1 -o s.ply", "map --master s.csv --slave s.csv -o m.csv"}) {
    INFO(args);
    check_one_line(run_workspan(args, dir.path()), 1, "give the file the extension");
  }
  // A name past 255 bytes is refused before anything is written (not after the first output).
  const std::string report(252, 'j');
  check_one_line(
      run_workspan("boundary --method convex --in s.csv -o b.ply --report " + report + ".json",
                   dir.path()),
      1, "more than the 255 a file name may have");
  CHECK(!std::filesystem::exists(dir / "b.ply"));
  CHECK(std::distance(std::filesystem::directory_iterator(dir.path()),
                      std::filesystem::directory_iterator()) == 3);  // s.csv, link.csv, t.ply
}

TEST_CASE("cli hostile: a seed that is no whole number, and 'none' with a filter step",
          "[cli][hardening]") {
  ScratchDir dir;
  // -1 is a number outside the seed's range (a bad value); the others are no whole number of
  // 64 bits at all, a usage error as for every number flag (cli hostile 4).
  for (const auto& [seed, status] : {std::pair<const char*, int>{"-1", 1},
                                     {"18446744073709551616", 2},
                                     {"1.5", 2},
                                     {"0x10", 2}}) {
    INFO(seed);
    check_one_line(run_workspan(std::string("simulate --scenario mug --seed ") + seed + " -o s.csv",
                                dir.path()),
                   status, "--seed");
  }
  CHECK(run_workspan("simulate --scenario mug --seed 18446744073709551615 --duration 1 -o s.csv",
                     dir.path())
            .exit_code == 0);
  check_one_line(
      run_workspan("map --master s.csv --slave s.csv --filter 'none;ror' -o m.json", dir.path()), 1,
      "--filter: filter steps 'none;ror' name 'none' and a step");
  CHECK(!std::filesystem::exists(dir / "m.json"));
}

TEST_CASE("cli hostile: number flags are decimal (CLI11 read 010 as 8, 0x10 as 16, 0x1p1 as 2)",
          "[cli][hardening]") {
  ScratchDir dir;
  // (0b11 and 0o7 are out of --threads' range as CLI11 reads them, and said so already.)
  for (const char* threads : {"0x10", "010", "0b11", "0o7"}) {
    INFO(threads);
    const std::string t = threads;
    check_one_line(
        run_workspan("--threads " + t + " simulate --scenario mug --seed 1 --duration 1 -o s.csv",
                     dir.path()),
        2, t[1] == 'x' || t[1] == '1' ? t + " is not a whole number" : t);
  }
  for (const char* flag : {"--duration 0x1p1", "--rate 0x10", "--dimensions 0x1 0.1"}) {
    INFO(flag);
    check_one_line(
        run_workspan(std::string("simulate --scenario mug --seed 1 ") + flag + " -o s.csv",
                     dir.path()),
        2, "is not a decimal number");
  }
  CHECK(!std::filesystem::exists(dir / "s.csv"));
  // Decimal spellings still read, and inf still gets the flag's own message.
  CHECK(run_workspan("--threads 1 simulate --scenario mug --seed 1 --duration .5 --rate 1e1 -o "
                     "s.csv",
                     dir.path())
            .exit_code == 0);
  check_one_line(
      run_workspan("simulate --scenario mug --seed 1 --duration inf -o t.csv", dir.path()), 1,
      "--duration inf s is not a positive number of seconds");
}

TEST_CASE("cli hostile: a signal in the middle of map --export leaves no folder it created",
          "[cli][hardening]") {
  ScratchDir dir;
  REQUIRE(run_workspan("simulate --scenario wrist --seed 1 -o m.csv", dir.path()).exit_code == 0);
  REQUIRE(run_workspan("simulate --scenario pot --seed 2 -o s.csv", dir.path()).exit_code == 0);
  // SIGUSR1 and SIGALRM left exp/ behind until the handler took every terminating signal.
  for (const int sig : {SIGINT, SIGTERM, SIGUSR1, SIGALRM}) {
    INFO(sig);
    const pid_t pid = workspan::test::start_workspan(
        dir.path(),
        {"map", "--master", "m.csv", "--slave", "s.csv", "-o", "o.json", "--export", "exp/deep"});
    REQUIRE(pid > 0);
    // Interrupt once the export folder exists (within 30 s), while the map is computed.
    bool seen = false;
    for (int i = 0; i < 30000 && !seen; ++i) {
      seen = std::filesystem::exists(dir / "exp" / "deep");
      if (!seen) ::usleep(1000);
    }
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    CHECK(seen);
    if (WIFSIGNALED(status)) {  // interrupted: nothing of it stays
      CHECK(WTERMSIG(status) == sig);
      CHECK(!std::filesystem::exists(dir / "exp"));
      CHECK(!std::filesystem::exists(dir / "o.json"));
    } else {  // the map was done before the signal came: all of it stays
      CHECK(std::filesystem::exists(dir / "o.json"));
    }
    std::error_code ignored;
    std::filesystem::remove_all(dir / "exp", ignored);
    std::filesystem::remove(dir / "o.json", ignored);
  }
}

TEST_CASE("cli hostile: bench --only with no such benchmark runs nothing and makes no folder",
          "[cli][hardening]") {
  ScratchDir dir;
  // A build without the benchmarks (-DWORKSPAN_BUILD_BENCH=OFF, as `make sanitize`) says so
  // first.
  const bool built = std::filesystem::exists(std::filesystem::path(WORKSPAN_EXE).parent_path() /
                                             "workspan_bench_spline");
  check_one_line(run_workspan("bench --quick --only bogus --out b", dir.path()), 1,
                 built ? "--only 'bogus': no such benchmark" : "no benchmark programs");
  CHECK(dir.file_count() == 0);
}

TEST_CASE("cli hostile: filter neighbour counts past 1000 are refused, not run for minutes",
          "[cli][hardening]") {
  ScratchDir dir;
  REQUIRE(run_workspan("simulate --scenario mug --seed 1 --duration 2 -o s.csv", dir.path())
              .exit_code == 0);
  check_one_line(run_workspan("filter --in s.csv -o f.csv --sor 1999,1", dir.path()), 1, "--sor");
  check_one_line(run_workspan("filter --in s.csv -o f.csv --ror 1,1999", dir.path()), 1, "--ror");
  check_one_line(
      run_workspan("map --master s.csv --slave s.csv --filter 'sor=1999,1' -o m.json", dir.path()),
      1, "--filter");
  CHECK(run_workspan("filter --in s.csv -o f.csv --sor 1000,1", dir.path()).exit_code == 0);
}

TEST_CASE("cli hostile: a Wendland support far below the landmarks' spread is named, not CHOLMOD",
          "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "five.csv", "x,y,z\n0,0,0\n1,0,0\n0,1,0\n0,0,1\n1,1,1\n");
  check_one_line(
      run_workspan("tps fit --kernel wendland --support 1e-300 --source five.csv --target "
                   "five.csv -o t.json",
                   dir.path()),
      1, "--support about a tenth of their extent");
  CHECK(!std::filesystem::exists(dir / "t.json"));
}
