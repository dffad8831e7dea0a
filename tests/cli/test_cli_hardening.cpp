// SPDX-License-Identifier: GPL-3.0-or-later
// The command-line contract on hostile input (issue 14), through the real binary: each case
// once crashed, hung, succeeded silently or printed an internal error.
#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>

#include "support/support.h"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using workspan::test::read_text;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;
using workspan::test::write_text;

namespace {

void one_error_line(const workspan::test::RunResult& r) {
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.err, StartsWith("workspan: error: "));
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK_THAT(r.err, !Contains("internal error") && !Contains(".partial-"));
}

const char* kTetra = "x,y,z\n0,0,0\n1,0,0\n0,1,0\n0,0,1\n0.2,0.2,0.2\n";

}  // namespace

TEST_CASE("cli hardening: reproduce and bench --out naming a file or nothing", "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "afile", "x");
  for (const char* args : {"reproduce --out afile --only fig2_sphere", "reproduce --out ''",
                           "bench --out afile --quick --only spline", "bench --out '' --quick"}) {
    INFO(args);
    const auto r = run_workspan(args, dir.path());
    one_error_line(r);
    CHECK_THAT(r.err, Contains("--out"));
  }
  CHECK(read_text(dir / "afile") == "x");
}

TEST_CASE("cli hardening: -o and --report naming one file two ways", "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "tet.csv", kTetra);
  std::filesystem::create_directory(dir / "real");
  std::filesystem::create_directory_symlink("real", dir / "alias");
  for (const char* outs : {"-o b.ply --report ./b.ply", "-o real/b.ply --report alias/b.ply",
                           "-o b.ply --report real/../b.ply"}) {
    INFO(outs);
    const auto r =
        run_workspan(std::string("boundary --method convex --in tet.csv ") + outs, dir.path());
    one_error_line(r);
    CHECK_THAT(r.err, Contains("same file"));
    CHECK_FALSE(std::filesystem::exists(dir / "b.ply"));
    CHECK(std::filesystem::is_empty(dir / "real"));
  }
  // A device at -o is refused, not replaced by a regular file.
  const auto dev = run_workspan("convert --in tet.csv -o /dev/null", dir.path());
  one_error_line(dev);
  CHECK(std::filesystem::is_character_file("/dev/null"));
}

TEST_CASE("cli hardening: a filter that removes every sample keeps the previous output",
          "[cli][hardening]") {
  ScratchDir dir;
  write_text(dir / "two.csv", "x,y,z\n0,0,0\n5,5,5\n");
  write_text(dir / "prev.csv", "old\n");
  const auto r = run_workspan("filter --in two.csv -o prev.csv --ror 0.001,3", dir.path());
  one_error_line(r);
  CHECK_THAT(r.err, Contains("two.csv") && Contains("removed every"));
  CHECK(read_text(dir / "prev.csv") == "old\n");
  CHECK(dir.file_count() == 2);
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
    one_error_line(run_workspan(args, dir.path()));
  }
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(10));
  CHECK_THAT(run_workspan("landmarks --help").out, Contains("20000"));
  CHECK_THAT(run_workspan("simulate --help").out, Contains("2e7"));
  // /dev/zero behind each kind of input path: refused, not read forever.
  std::filesystem::create_symlink("/dev/zero", dir / "z.csv");
  std::filesystem::create_symlink("/dev/zero", dir / "z.obj");
  std::filesystem::create_symlink("/dev/zero", dir / "z.json");
  for (const char* args : {"convert --in z.csv -o o.csv", "apply z.json --in s.csv -o o.csv",
                           "landmarks --master z.obj --slave t.ply --method fibonacci -o l.csv"}) {
    INFO(args);
    const auto r = run_workspan(args, dir.path());
    one_error_line(r);
    CHECK_THAT(r.err, Contains("not a regular file"));
  }
}
