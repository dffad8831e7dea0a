// SPDX-License-Identifier: GPL-3.0-or-later
// The command-line contract on hostile input (issue 14), through the real binary: each case
// once crashed, hung, succeeded silently or printed an internal error.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iterator>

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

const char* kTetra = "x,y,z\n0,0,0\n1,0,0\n0,1,0\n0,0,1\n0.2,0.2,0.2\n";

}  // namespace

TEST_CASE("cli hardening: reproduce and bench --out naming a file or nothing", "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "afile", "x");
  for (const char* args :
       {"reproduce --out afile --only fig2_sphere", "bench --out afile --quick --only spline"}) {
    INFO(args);
    const auto r = run_workspan(args, dir.path());
    check_one_line(r);
    CHECK_THAT(r.err, Contains("--out"));
  }
  // Nothing: a missing value, a usage error as every empty argument is.
  for (const char* args : {"reproduce --out ''", "bench --out '' --quick"}) {
    INFO(args);
    check_one_line(run_workspan(args, dir.path()), 2, "an empty argument after '--out'");
  }
  CHECK(read_text(dir / "afile") == "x");
}

TEST_CASE("cli hardening: -o and --report naming one file two ways", "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "tet.csv", kTetra);
  std::filesystem::create_directory(dir / "real");
  std::filesystem::create_directory_symlink("real", dir / "alias");
  // -o takes a .ply and --report a .json (each command checks the extension of what it
  // writes), so one file named two ways goes through links: a link to the mesh named as the
  // report, directly or through a linked folder.
  std::filesystem::create_symlink("b.ply", dir / "r.json");
  std::filesystem::create_symlink("../b.ply", dir / "real" / "r.json");
  for (const char* outs : {"-o b.ply --report r.json", "-o b.ply --report alias/r.json",
                           "-o ./b.ply --report real/../real/r.json"}) {
    INFO(outs);
    const auto r =
        run_workspan(std::string("boundary --method convex --in tet.csv ") + outs, dir.path());
    check_one_line(r);
    CHECK_THAT(r.err, Contains("same file"));
    CHECK_FALSE(std::filesystem::exists(dir / "b.ply"));
    CHECK(std::distance(std::filesystem::directory_iterator(dir / "real"),
                        std::filesystem::directory_iterator()) == 1);  // its link r.json only
  }
  // A device at -o is refused, not replaced by a regular file.
  const auto dev = run_workspan("convert --in tet.csv -o /dev/null", dir.path());
  check_one_line(dev);
  CHECK(std::filesystem::is_character_file("/dev/null"));
}

TEST_CASE("cli hardening: a filter that removes every sample keeps the previous output",
          "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "two.csv", "x,y,z\n0,0,0\n5,5,5\n");
  write_text(dir / "prev.csv", "old\n");
  const auto r = run_workspan("filter --in two.csv -o prev.csv --ror 0.001,3", dir.path());
  check_one_line(r);
  CHECK_THAT(r.err, Contains("two.csv") && Contains("removed every"));
  CHECK(read_text(dir / "prev.csv") == "old\n");
  CHECK(dir.file_count() == 2);
}

TEST_CASE("cli hardening: an arm truth that does not hold its own demonstration is refused",
          "[cli][hardening]") {
  // The healthy arm's postures are clipped to the device box, and their wrap held about half of
  // the demonstration (before the wrap took each position once, it crashed instead).
  ScratchDir dir;
  const auto r =
      run_workspan("simulate --scenario healthy --seed 7 -o s.csv --truth t.ply", dir.path());
  check_one_line(r);
  CHECK_THAT(r.err, Contains("not a trustworthy truth"));
  CHECK_FALSE(std::filesystem::exists(dir / "s.csv"));
  CHECK_FALSE(std::filesystem::exists(dir / "t.ply"));
  // An arm whose reach the device holds keeps its truth.
  REQUIRE(run_workspan("simulate --scenario wrist --seed 7 -o s.csv --truth t.ply", dir.path())
              .exit_code == 0);
  CHECK(std::filesystem::exists(dir / "t.ply"));
}

TEST_CASE("cli hardening: work limits end runaway requests at once", "[cli][hardening]") {
  ScratchDir dir;
  const auto sim =
      run_workspan("simulate --scenario mug --seed 1 -o s.csv --truth t.ply", dir.path());
  REQUIRE(sim.exit_code == 0);
  const auto start = std::chrono::steady_clock::now();
  for (const char* args :
       {"landmarks --master t.ply --slave t.ply --method fibonacci --count 1000000 -o l.csv",
        "landmarks --master t.ply --slave t.ply --method paper-rays --d 1000 -o l.csv",
        "simulate --scenario mug --seed 1 --duration 1e9 -o s2.csv"}) {
    INFO(args);
    check_one_line(run_workspan(args, dir.path()));
  }
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(10));
  CHECK_THAT(run_workspan("landmarks --help").out, Contains("20000"));
  CHECK_THAT(run_workspan("simulate --help").out, Contains("4e6"));
  // /dev/zero behind each kind of input path: refused, not read forever.
  std::filesystem::create_symlink("/dev/zero", dir / "z.csv");
  std::filesystem::create_symlink("/dev/zero", dir / "z.obj");
  std::filesystem::create_symlink("/dev/zero", dir / "z.json");
  for (const char* args : {"convert --in z.csv -o o.csv", "apply z.json --in s.csv -o o.csv",
                           "landmarks --master z.obj --slave t.ply --method fibonacci -o l.csv"}) {
    INFO(args);
    const auto r = run_workspan(args, dir.path());
    check_one_line(r);
    CHECK_THAT(r.err, Contains("not a regular file"));
  }
}

TEST_CASE("cli hardening: SIGINT and SIGTERM in the middle of a command leave no file",
          "[cli][hardening]") {
  const auto has_partial = [](const std::filesystem::path& dir) {
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      if (e.path().filename().string().find(".partial-") != std::string::npos) return true;
    }
    return false;
  };
  for (const int sig : {SIGINT, SIGTERM}) {
    INFO(sig);
    ScratchDir dir;
    // A 3e6-sample simulation writes its CSV for a second or more.
    const pid_t pid = workspan::test::start_workspan(
        dir.path(),
        {"simulate", "--scenario", "mug", "--seed", "1", "--duration", "3000", "-o", "s.csv"});
    REQUIRE(pid > 0);
    // Interrupt once the hidden temporary exists (within 30 s).
    bool seen = false;
    for (int i = 0; i < 3000 && !seen; ++i) {
      seen = has_partial(dir.path());
      if (!seen) ::usleep(10000);
    }
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    CHECK(seen);  // the signal came while the temporary existed
    CHECK(WIFSIGNALED(status));
    CHECK(WTERMSIG(status) == sig);  // died of the signal, after removing its temporaries
    CHECK(dir.file_count() == 0);    // no s.csv, no .partial
  }
}

TEST_CASE("cli hardening: control characters from the input are shown escaped",
          "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "esc.csv", std::string("x,y,z\n1,\x1b[31m\r2,3\n"));
  const auto r = run_workspan("convert --in esc.csv -o o.csv", dir.path());
  check_one_line(r);
  CHECK_THAT(r.err, Contains("\\x1b[31m"));
  CHECK(r.err.find('\x1b') == std::string::npos);
}

TEST_CASE("cli hardening: a writer's error names the output, not its hidden temporary",
          "[cli][hardening]") {
  ScratchDir dir;
  std::filesystem::create_directory(dir / "sub");
  write_text(dir / "sp.csv", "x,y,z,a b\n1,2,3,4\n");
  for (const char* out : {"out.ply", "sub/out.pcd"}) {
    INFO(out);
    const auto r = run_workspan(std::string("convert --in sp.csv -o ") + out, dir.path());
    check_one_line(r);  // checks that no ".partial-" is named
    CHECK_THAT(r.err, Contains(std::string("'") + out + "'"));
  }
}

TEST_CASE("cli hardening: the fuzz reproducers of the PLY and STL readers exit 1 naming the file",
          "[cli][hardening]") {
  // tests/fuzz/crashes/: CGAL's std::length_error escaped (ply_mesh), the binary point reader
  // looped on a huge element count (ply_points), assimp leaked on a facet after the solid's name
  // (stl_ascii); copied into a scratch folder under plain names.
  ScratchDir dir;
  const auto copy = [&](const std::string& crash, const std::string& name) {
    std::filesystem::copy_file(workspan::test::source_path("tests/fuzz/crashes/" + crash),
                               dir / name);
  };
  copy("ply_mesh/length-error-number-split-at-sign.ply", "sign.ply");
  copy("ply_points/timeout-huge-element-without-properties-min.ply", "huge.ply");
  copy("stl_ascii/leak-facet-after-solid-name.stl", "name.stl");
  struct Case {
    const char* args;
    const char* needle;
  };
  for (const Case& c :
       {Case{"landmarks --master sign.ply --slave sign.ply --method fibonacci -o l.csv",
             "sign.ply:18:1: '0.1-0.1'"},
        Case{"convert --in huge.ply -o o.csv", "huge.ply': element 'f' declares 177777777777"},
        Case{"landmarks --master name.stl --slave name.stl --method fibonacci -o l.csv",
             "name.stl:1:"}}) {
    INFO(c.args);
    const auto r = run_workspan(c.args, dir.path());
    check_one_line(r);
    CHECK_THAT(r.err, Contains(c.needle));
  }
  CHECK_FALSE(std::filesystem::exists(dir / "l.csv"));
  CHECK_FALSE(std::filesystem::exists(dir / "o.csv"));
}
