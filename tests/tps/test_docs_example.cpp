// SPDX-License-Identifier: GPL-3.0-or-later
// The control-loop example of docs/spline.md is examples/control_loop.cpp, verbatim, so the two
// cannot drift apart; and the fig2_sphere experiment runs and writes its table.
#include <catch2/catch.hpp>

#include "common/csv.h"
#include "support/support.h"

using workspan::test::read_text;
using workspan::test::source_path;

TEST_CASE("tps: docs/spline.md quotes examples/control_loop.cpp verbatim", "[tps]") {
  const std::string page = read_text(source_path("docs/spline.md"));
  const std::string example = read_text(source_path("examples/control_loop.cpp"));
  const auto section = page.find("<!-- section:spline -->");
  REQUIRE(section != std::string::npos);
  const auto open = page.find("```cpp\n", section);
  REQUIRE(open != std::string::npos);
  const auto begin = open + 7;
  const auto end = page.find("```\n", begin);
  REQUIRE(end != std::string::npos);
  REQUIRE(end < page.find("<!-- /section:spline -->"));
  CHECK(page.substr(begin, end - begin) == example);
}

TEST_CASE("tps: fig2_sphere experiment moves the top landmark exactly for both kernels",
          "[tps][experiments]") {
  workspan::test::ScratchDir dir;
  const auto r = workspan::test::run_workspan("reproduce --only fig2_sphere --out out", dir.path());
  REQUIRE(r.exit_code == 0);
  const workspan::CsvTable t = workspan::read_csv(dir / "out/fig2_sphere/fig2_sphere.csv");
  REQUIRE(t.values.rows() == 4);
  const int residual = t.column("max_landmark_residual");
  const int top = t.column("top_of_surface"), top_z = t.column("top_z");
  for (Eigen::Index i = 0; i < 4; ++i) {
    CHECK(t.values(i, residual) <= 1e-12);
    if (t.values(i, top_z) == 3.0) CHECK(t.values(i, top) == Approx(3.0));
  }
}
