// SPDX-License-Identifier: GPL-3.0-or-later
// The findings of the twelfth hostile pass, each reproduced small on a map the workspan binary
// wrote (the Python module's are in python/tests/test_pipeline.py).
#include <catch2/catch.hpp>

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "common/error.h"
#include "mapping/mapping_file.h"
#include "support/support.h"

using nlohmann::json;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;

TEST_CASE(
    "cli hostile 12: a radial map's file with one slave plane removed is refused, wherever the "
    "plane lies",
    "[cli][hardening][mapping_file]") {
  ScratchDir dir;
  REQUIRE(run_workspan("simulate --scenario mug --seed 1 --duration 2 -o m.csv", dir.path())
              .exit_code == 0);
  REQUIRE(run_workspan("simulate --scenario pot --seed 2 --duration 2 -o s.csv", dir.path())
              .exit_code == 0);
  REQUIRE(run_workspan("map --master m.csv --slave s.csv -o map.json", dir.path()).exit_code == 0);
  const std::string text = workspan::test::read_text(dir / "map.json");
  REQUIRE_NOTHROW(workspan::parse_map(text, "map.json"));
  const json j = json::parse(text);
  const std::size_t planes = j["hulls"]["slave_planes"].size();
  REQUIRE(planes > 20);
  // Before the check of the planes against the carried slave boundary, the removal of a plane
  // that no landmark direction sees was read (27 of 174 in the pass's file) and evaluated.
  std::size_t read = 0, by_plane_check = 0;
  for (std::size_t k = 0; k < planes; ++k) {
    json edited = j;
    edited["hulls"]["slave_planes"].erase(k);
    try {
      (void)workspan::parse_map(edited.dump(), "map.json");
      ++read;
    } catch (const workspan::InputError& e) {
      by_plane_check +=
          std::string(e.what()).find("lacks the plane of a face") != std::string::npos;
    }
  }
  CHECK(read == 0);
  CHECK(by_plane_check > 0);  // some only this check sees
  // The carried boundary itself moved: not compared (apply and replay --clamp refuse it, and
  // without --clamp it is not used; test_cli_hostile11.cpp).
  json moved = j;
  for (json& v : moved["slave_boundary"]["vertices"]) v[0] = v[0].get<double>() + 5.0;
  CHECK_NOTHROW(workspan::parse_map(moved.dump(), "map.json"));
}
