// SPDX-License-Identifier: GPL-3.0-or-later
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "common/csv.h"
#include "common/error.h"
#include "support/support.h"

using namespace workspan;
using workspan::test::ScratchDir;
using workspan::test::write_text;

TEST_CASE("csv: a write/read round trip is bit-exact", "[common][csv]") {
  ScratchDir dir;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  Eigen::MatrixXd V(200, 4);
  for (Eigen::Index i = 0; i < V.size(); ++i) V.data()[i] = u(rng) * std::pow(10.0, (i % 9) - 4);
  V(0, 0) = std::numeric_limits<double>::denorm_min();
  V(1, 1) = -0.0;
  V(2, 2) = std::numeric_limits<double>::max();
  write_csv(dir / "a.csv", {"t", "x", "y", "z"}, V);
  const CsvTable back = read_csv(dir / "a.csv", {"x", "y", "z"});
  REQUIRE(back.columns == std::vector<std::string>{"t", "x", "y", "z"});
  REQUIRE(back.values.rows() == V.rows());
  for (Eigen::Index i = 0; i < V.size(); ++i) {
    CHECK(std::memcmp(&back.values.data()[i], &V.data()[i], sizeof(double)) == 0);
  }
}

TEST_CASE("csv: columns may come in any order, with comments, blanks and extra columns",
          "[common][csv]") {
  ScratchDir dir;
  write_text(dir / "p.csv",
             "# recorded on a Phantom\n\nz, t ,x,y\n3,0.001,1,2\n# pause\n6,0.002,4,5\n");
  const Eigen::MatrixX3d P = read_csv_points(dir / "p.csv");
  REQUIRE(P.rows() == 2);
  CHECK(P.row(0) == Eigen::RowVector3d(1, 2, 3));
  CHECK(P.row(1) == Eigen::RowVector3d(4, 5, 6));
  const CsvTable t = read_csv(dir / "p.csv");
  CHECK(t.column("t") == 1);
  CHECK(t.column("w") == -1);
}

TEST_CASE("csv: every malformed input is rejected with file, line and column", "[common][csv]") {
  ScratchDir dir;
  const auto message = [&](const std::string& text) -> std::string {
    write_text(dir / "bad.csv", text);
    try {
      read_csv_points(dir / "bad.csv");
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  using Catch::Matchers::Contains;
  CHECK_THAT(message("x,y,z\n1,2,abc\n"),
             Contains("bad.csv:2:3") && Contains("'abc'") && Contains("'z'"));
  CHECK_THAT(message("x,y,z\n1,2,nan\n"),
             Contains("bad.csv:2:3") && Contains("not a finite number"));
  CHECK_THAT(message("x,y,z\n1,inf,2\n"), Contains("bad.csv:2:2"));
  CHECK_THAT(message("x,y,z\n1,2,3\n1,2\n"), Contains("bad.csv:3") && Contains("2 fields"));
  CHECK_THAT(message("x,y\n1,2\n"), Contains("no column 'z'"));
  CHECK_THAT(message(""), Contains("is empty"));
  CHECK_THAT(message("# only a comment\n"), Contains("is empty"));
  CHECK_THAT(message("x,y,z\n"), Contains("no data rows"));
  CHECK_THAT(message("x,y,z,x\n1,2,3,4\n"), Contains("named twice"));
  CHECK_THAT(message("x,,z\n1,2,3\n"), Contains("has no name"));
  // A NUL in a name went into every CSV written from the file.
  CHECK_THAT(message(std::string("x,y,z,a\0b\n1,2,3,4\n", 18)),
             Contains("bad.csv:1: column 4 of the header holds a NUL byte"));
  CHECK_THAT(message("x,y,z\n1,2,3 4\n"), Contains("bad.csv:2:3"));
  try {
    read_csv_points(dir / "missing.csv");
    FAIL("a missing file must throw");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Contains("missing.csv"));
  }
}

TEST_CASE("csv: parse_finite_double accepts numbers only", "[common][csv]") {
  double v = 0;
  CHECK(parse_finite_double(" +1.5e-3 ", v));
  CHECK(v == 1.5e-3);
  CHECK_FALSE(parse_finite_double("1e999", v));
  CHECK_FALSE(parse_finite_double("0x10", v));
  CHECK_FALSE(parse_finite_double("", v));
  CHECK_FALSE(parse_finite_double("-nan", v));
  CHECK_FALSE(parse_finite_double("+-0.06", v));  // from a fuzzer: once read as -0.06
  CHECK_FALSE(parse_finite_double("++1", v));
  CHECK_FALSE(parse_finite_double("+", v));
}
