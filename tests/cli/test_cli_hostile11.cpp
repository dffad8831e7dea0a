// SPDX-License-Identifier: GPL-3.0-or-later
// The command line against the open items of the tenth hostile sweep and the findings of the
// eleventh: each reproduced small, on the workspan binary.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/cli_checks.h"
#include "support/support.h"

using workspan::test::check_one_line;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

void make_map(const ScratchDir& dir) {
  REQUIRE(run_workspan("simulate --scenario mug --seed 1 --duration 2 -o m.csv", dir.path())
              .exit_code == 0);
  REQUIRE(run_workspan("simulate --scenario pot --seed 2 --duration 2 -o s.csv", dir.path())
              .exit_code == 0);
  REQUIRE(run_workspan("map --master m.csv --slave s.csv -o map.json", dir.path()).exit_code == 0);
}

}  // namespace

TEST_CASE(
    "cli hostile 11: a carried slave boundary that is not the mapping's is refused for "
    "the clamp",
    "[cli][hardening]") {
  ScratchDir dir;
  make_map(dir);
  REQUIRE(run_workspan("apply map.json --in m.csv -o y.csv --clamp", dir.path()).exit_code == 0);
  json j = json::parse(workspan::test::read_text(dir / "map.json"));
  const json vertices = j["slave_boundary"]["vertices"];
  struct Edit {
    const char* what;
    double shift, scale;
  };
  for (const Edit e : {Edit{"moved 5 m", 5.0, 1.0}, Edit{"scaled 1.5 times", 0.0, 1.5},
                       Edit{"moved 1 mm", 1e-3, 1.0}}) {
    INFO(e.what);
    json edited = vertices;
    for (json& v : edited) {
      for (int c = 0; c < 3; ++c) v[c] = v[c].get<double>() * e.scale;
      v[0] = v[0].get<double>() + e.shift;
    }
    j["slave_boundary"]["vertices"] = edited;
    workspan::test::write_text(dir / "edited.json", j.dump());
    // Was exit 0: every point clamped onto the boundary where it had been put.
    for (const std::string command : {"apply edited.json --in m.csv -o z.csv --clamp",
                                      "replay edited.json --in m.csv --clamp --rate 2000"}) {
      const auto r = run_workspan(command, dir.path());
      check_one_line(r, 1,
                     "edited.json: its \"slave_boundary\": it is not the boundary the "
                     "mapping was fitted to: slave landmark 1");
      CHECK_THAT(r.err, Catch::Matchers::Contains("--boundary SB.ply"));
    }
    CHECK_FALSE(fs::exists(dir / "z.csv"));
    // Without --clamp the boundary is not used, and not checked.
    CHECK(run_workspan("apply edited.json --in m.csv -o z.csv", dir.path()).exit_code == 0);
    fs::remove(dir / "z.csv");
  }
}

TEST_CASE(
    "cli hostile 11: -o inside a missing --export folder is written, or refused as one of "
    "its files",
    "[cli][hardening]") {
  ScratchDir dir;
  make_map(dir);
  // Was "folder 'ex' does not exist; create it first", though --export creates it (and with ex
  // there, -o ex/map.json was written).
  REQUIRE(run_workspan("map --master m.csv --slave s.csv -o ex/map.json --export ex", dir.path())
              .exit_code == 0);
  CHECK(fs::is_regular_file(dir / "ex" / "map.json"));
  CHECK(fs::is_regular_file(dir / "ex" / "report.json"));
  for (const std::string folder : {"ex2", "ex"}) {  // missing, then there
    INFO(folder);
    const auto r = run_workspan(
        "map --master m.csv --slave s.csv -o " + folder + "/report.json --export " + folder,
        dir.path());
    check_one_line(r, 1,
                   "-o '" + folder + "/report.json' is report.json, a file that --export '" +
                       folder + "' writes; name a file outside the export folder");
  }
  CHECK_FALSE(fs::exists(dir / "ex2"));  // made for the export, removed again
}
