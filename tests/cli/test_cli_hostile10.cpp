// SPDX-License-Identifier: GPL-3.0-or-later
// The command line against the tenth hostile-input sweep: each finding reproduced small, on
// the workspan binary.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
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

namespace {

/// The last line of `text` (without its newline).
std::string last_line(const std::string& text) {
  const std::size_t end = text.find_last_not_of('\n');
  if (end == std::string::npos) return "";
  const std::size_t start = text.rfind('\n', end);
  return text.substr(start == std::string::npos ? 0 : start + 1, end - (start + 1) + 1);
}

/// The processes whose command line holds `needle` (from /proc/PID/cmdline, arguments joined
/// by spaces).
std::vector<std::string> processes_with(const std::string& needle) {
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream f(e.path() / "cmdline", std::ios::binary);
    std::string cmdline((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    if (cmdline.find(needle) != std::string::npos) found.push_back(pid + ": " + cmdline);
  }
  return found;
}

}  // namespace

TEST_CASE("cli hostile 10: a benchmark's tables are written whole or not at all",
          "[cli][hardening]") {
#ifdef WORKSPAN_TESTS_NO_BENCH
  WARN("not run: built without the benchmark programs (WORKSPAN_BUILD_BENCH=OFF)");
  return;
#endif
  ScratchDir dir;
  for (const std::string bench : {"boundary", "cli"}) {
    INFO(bench);
    workspan::test::RunResult r;
    {
      // Was, for boundary: exit 0 with boundary.md cut at 1,024 bytes; for cli: the benchmark
      // aborted (an uncaught exception, exit status 134), its inputs left in b/cli-inputs/.
      const workspan::test::FileSizeLimit limit(1024);
      r = run_workspan("bench --quick --only " + bench + " --out b", dir.path());
    }
    CHECK(r.exit_code == 1);
    CHECK(last_line(r.err) ==
          "workspan: error: benchmark '" + bench + "' failed with exit status 1; run " +
              (fs::path(WORKSPAN_EXE).parent_path() / ("workspan_bench_" + bench)).string() +
              " --out b to see why");
    CHECK_THAT(r.err, Catch::Matchers::Contains("File too large") ||
                          Catch::Matchers::Contains("the disk has room"));
    CHECK_FALSE(fs::exists(dir / "b"));  // the folder bench made is removed again
  }
}

TEST_CASE("cli hostile 10: a signal that ends workspan bench ends the benchmark it runs",
          "[cli][hardening]") {
#ifdef WORKSPAN_TESTS_NO_BENCH
  WARN("not run: built without the benchmark programs (WORKSPAN_BUILD_BENCH=OFF)");
  return;
#endif
  ScratchDir dir;
  const std::string out = (dir / "tables").string();
  // The benchmark's own scratch folder in `dir`: a benchmark ended by a signal leaves it.
  fs::create_directory(dir / "tmp");
  const char* tmpdir = std::getenv("TMPDIR");
  const std::string old_tmpdir = tmpdir ? tmpdir : "";
  ::setenv("TMPDIR", (dir / "tmp").c_str(), 1);
  // The replay benchmark runs about 7 s: a SIGTERM after 1 s ended workspan, and the benchmark
  // ran on without it, writing replay.csv and replay.md into the folder afterwards.
  const pid_t pid = workspan::test::start_workspan(
      dir.path(), {"bench", "--quick", "--only", "replay", "--out", out});
  if (tmpdir) {
    ::setenv("TMPDIR", old_tmpdir.c_str(), 1);
  } else {
    ::unsetenv("TMPDIR");
  }
  REQUIRE(pid > 0);
  ::usleep(1000 * 1000);
  REQUIRE(!processes_with("workspan_bench_replay --out " + out).empty());
  ::kill(pid, SIGTERM);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  CHECK((WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM));
  std::vector<std::string> left;
  for (int i = 0; i < 40; ++i) {  // up to 2 s for the benchmark to go
    left = processes_with("workspan_bench_replay --out " + out);
    if (left.empty()) break;
    ::usleep(50 * 1000);
  }
  CHECK(left == std::vector<std::string>{});
  CHECK_FALSE(fs::exists(dir / "tables"));
  // workspan bench waits for it, and it removes its scratch folder and ends its peer first (it
  // died at once, leaving workspan_bench_replay.XXXXXX/ and the peer replaying; pass 11).
  CHECK(fs::is_empty(dir / "tmp"));
  CHECK(processes_with((dir / "tmp").string()).empty());
}

namespace {

/// The maps of `workspan map` (radial, the default; a flow of smoothing steps; the spline) from
/// two simulated demonstrations, in `dir` as radial.json, smooth_flow.json and tps.json.
void make_maps(const ScratchDir& dir) {
  REQUIRE(run_workspan("simulate --scenario mug --seed 1 --duration 2 -o m.csv", dir.path())
              .exit_code == 0);
  REQUIRE(run_workspan("simulate --scenario pot --seed 2 --duration 2 -o s.csv", dir.path())
              .exit_code == 0);
  REQUIRE(run_workspan("map --master m.csv --slave s.csv -o radial.json", dir.path()).exit_code ==
          0);
  REQUIRE(run_workspan("map --master m.csv --slave s.csv --model flow --lambda 1e-3 -o "
                       "smooth_flow.json",
                       dir.path())
              .exit_code == 0);
  REQUIRE(run_workspan("map --master m.csv --slave s.csv --model tps --allow-folds -o tps.json",
                       dir.path())
              .exit_code == 0);
}

}  // namespace

TEST_CASE("cli hostile 10: a mapping file without its landmarks is refused", "[cli][hardening]") {
  ScratchDir dir;
  make_maps(dir);
  for (const std::string map : {"radial.json", "smooth_flow.json", "tps.json"}) {
    INFO(map);
    REQUIRE(run_workspan("apply " + map + " --in m.csv -o q.csv", dir.path()).exit_code == 0);
    // Was exit 0: with the landmarks deleted nothing was checked, and an edited weight applied.
    nlohmann::json j = nlohmann::json::parse(workspan::test::read_text(dir / map));
    j["landmarks"] = {{"source", nlohmann::json::array()}, {"target", nlohmann::json::array()}};
    nlohmann::json& weights = map == "smooth_flow.json" ? j["steps"][0]["weights"] : j["weights"];
    weights[0] = map == "radial.json" ? nlohmann::json(0.5) : nlohmann::json({0.5, 0.5, 0.5});
    workspan::test::write_text(dir / "edited.json", j.dump());
    check_one_line(run_workspan("apply edited.json --in m.csv -o e.csv", dir.path()), 1,
                   "edited.json: field \"landmarks.source\" is empty: a mapping holds the landmark "
                   "pairs it was fitted to, which reading checks it against");
    CHECK_FALSE(fs::exists(dir / "e.csv"));
  }
}

TEST_CASE("cli hostile 10: each step of a flow of smoothing steps is held to its landmarks",
          "[cli][hardening]") {
  ScratchDir dir;
  make_maps(dir);
  REQUIRE(run_workspan("apply smooth_flow.json --in m.csv -o q.csv", dir.path()).exit_code == 0);
  REQUIRE(run_workspan("replay smooth_flow.json --in m.csv --seconds 0.01", dir.path()).exit_code ==
          0);
  const nlohmann::json flow =
      nlohmann::json::parse(workspan::test::read_text(dir / "smooth_flow.json"));
  const std::size_t steps = flow["steps"].size();
  REQUIRE(steps >= 2);
  // Was exit 0: a flow whose steps smooth (lambda > 0) was not checked at all, and a weight of
  // any step moved by a millionth of itself was applied.
  for (const std::size_t k : {std::size_t{0}, steps - 1}) {
    INFO(k);
    nlohmann::json edited = flow;
    double& w = edited["steps"][k]["weights"][5][1].get_ref<double&>();
    w += 1e-6 * std::abs(w) + 1e-9;
    workspan::test::write_text(dir / "edited.json", edited.dump());
    check_one_line(run_workspan("apply edited.json --in m.csv -o e.csv", dir.path()), 1,
                   "edited.json: step " + std::to_string(k + 1) + " of " + std::to_string(steps) +
                       " of the flow map does not send its landmarks where its smoothing puts "
                       "them (landmark ");
    CHECK_FALSE(fs::exists(dir / "e.csv"));
  }
  // Steps that interpolate (lambda 0) are still held to the landmarks of the whole flow.
  REQUIRE(run_workspan("map --master m.csv --slave s.csv --model flow -o flow.json", dir.path())
              .exit_code == 0);
  nlohmann::json interpolating =
      nlohmann::json::parse(workspan::test::read_text(dir / "flow.json"));
  double& w = interpolating["steps"][0]["weights"][5][1].get_ref<double&>();
  w += 1e-3 * std::abs(w) + 1e-6;
  workspan::test::write_text(dir / "edited.json", interpolating.dump());
  check_one_line(run_workspan("apply edited.json --in m.csv -o e.csv", dir.path()), 1,
                 "edited.json: the flow map does not send its landmarks onto their targets");
}
