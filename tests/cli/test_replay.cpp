// SPDX-License-Identifier: GPL-3.0-or-later
// workspan replay (cli/cmd_replay.cpp): the real-time loop over a recording reports its
// latency and allocates nothing inside the loop; bad input is refused as every command's.
#include <catch2/catch.hpp>

#include <string>

#include "support/cli_checks.h"
#include "support/support.h"

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;
using workspan::test::source_path;
using workspan::test::write_text;

using workspan::test::quoted;

TEST_CASE("replay: the loop over a recording allocates nothing and reports its latency", "[cli]") {
  ScratchDir dir;
  const std::string master = quoted(source_path("datasets/container_demo.csv"));
  const std::string slave = quoted(source_path("datasets/mug_demo.csv"));
  const auto m = run_workspan("map --master " + master + " --slave " + slave + " -o " +
                              quoted(dir / "map.json"));
  REQUIRE(m.exit_code == 0);
  for (const char* extra : {"", " --clamp"}) {
    INFO(extra);
    const auto r = run_workspan("replay " + quoted(dir / "map.json") + " --in " + master +
                                " --seconds 0.3" + extra);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out, StartsWith("replay: 300 ticks at 1000 Hz"));
    CHECK_THAT(r.out, Contains("compute per tick: p50 ") && Contains("wake-up lateness: p50 "));
    CHECK_THAT(r.out, Contains("heap allocations in the loop: 0\n"));
  }
  // Spinning through the end of each wait: the same loop, said on the first line.
  const auto spun = run_workspan("replay " + quoted(dir / "map.json") + " --in " + master +
                                 " --seconds 0.2 --spin 0.5");
  CHECK(spun.exit_code == 0);
  CHECK_THAT(spun.out, StartsWith("replay: 200 ticks at 1000 Hz") &&
                           Contains("spinning through the last 50 % of each period") &&
                           Contains("heap allocations in the loop: 0\n"));
  // Once through the recording by default, at the rate given.
  const auto once =
      run_workspan("replay " + quoted(dir / "map.json") + " --in " + master + " --rate 20000");
  CHECK(once.exit_code == 0);
  CHECK_THAT(once.out, StartsWith("replay: 4500 ticks at 20000 Hz"));
}

TEST_CASE("replay: bad input exits 1 with one line naming it", "[cli]") {
  ScratchDir dir;
  const std::string master = quoted(source_path("datasets/container_demo.csv"));
  const std::string slave = quoted(source_path("datasets/mug_demo.csv"));
  REQUIRE(run_workspan("map --master " + master + " --slave " + slave + " -o " +
                       quoted(dir / "map.json"))
              .exit_code == 0);
  write_text(dir / "one.csv", "x,y,z\n0,0,0\n");
  struct Case {
    std::string args, needle;
  };
  for (const Case& c : {Case{"--in " + quoted(dir / "one.csv"), "at least 2"},
                        Case{"--in " + quoted(dir / "missing.csv"), "missing.csv"},
                        Case{"--in " + master + " --rate 0", "--rate"},
                        Case{"--in " + master + " --seconds 1e9", "--seconds"},
                        Case{"--in " + master + " --spin 0.95", "--spin"},
                        Case{"--in " + master + " --spin -0.1", "--spin"},
                        Case{"--in " + master + " --boundary " + quoted(dir / "b.ply"),
                             "only used with --clamp"}}) {
    INFO(c.args);
    const auto r = run_workspan("replay " + quoted(dir / "map.json") + " " + c.args);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, StartsWith("workspan: error: ") && Contains(c.needle));
  }
}
