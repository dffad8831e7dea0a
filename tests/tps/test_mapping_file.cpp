// SPDX-License-Identifier: GPL-3.0-or-later
// The mapping file (mapping/mapping_file.h): bit-exact round trip, schema and version checks.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "mapping/mapping_file.h"
#include "support/support.h"

using namespace workspan;
using Catch::Matchers::Contains;
using workspan::test::random_points;
using workspan::test::read_text;
using workspan::test::same_bits;
using workspan::test::ScratchDir;
using workspan::test::write_text;

namespace {

ThinPlateSpline example_spline(Kernel k) {
  const auto S = random_points(50, 3, 0.2);
  Eigen::MatrixX3d T = S * 1.7;
  T.col(2) += S.col(0).array().square().matrix();
  FitOptions o{k, 1e-7, k == Kernel::Wendland ? 0.3 : 0.0};
  return fit_tps(S, T, o);
}

}  // namespace

TEST_CASE("mapping file: write/read round trip is bit-exact and evaluates to the same bits",
          "[tps][mapping_file]") {
  ScratchDir dir;
  for (Kernel k : {Kernel::Paper, Kernel::Biharmonic, Kernel::Wendland}) {
    INFO(kernel_name(k));
    const ThinPlateSpline g = example_spline(k);
    write_mapping(dir / "map.json", g);
    const ThinPlateSpline h = read_mapping(dir / "map.json");
    const SplineParts &a = g.parts(), &b = h.parts();
    CHECK(a.kernel == b.kernel);
    CHECK(std::memcmp(&a.support, &b.support, sizeof(double)) == 0);
    CHECK(std::memcmp(&a.lambda, &b.lambda, sizeof(double)) == 0);
    CHECK(std::memcmp(&a.scale, &b.scale, sizeof(double)) == 0);
    CHECK(same_bits(a.centre, b.centre));
    CHECK(same_bits(a.centres, b.centres));
    CHECK(same_bits(a.weights, b.weights));
    CHECK(same_bits(a.affine, b.affine));
    CHECK(same_bits(a.source, b.source));
    CHECK(same_bits(a.target, b.target));
    CHECK(h.bending_energy() == g.bending_energy());
    CHECK(h.condition_estimate() == g.condition_estimate());
    const auto X = random_points(200, 9, 0.3);
    CHECK(same_bits(g.evaluate(X), h.evaluate(X)));
    // Writing the re-read spline gives the same text.
    CHECK(mapping_json(h) == read_text(dir / "map.json"));
  }
}

TEST_CASE(
    "mapping file: a large file written in pieces is the text of mapping_json, its rows "
    "on one line each and every number read back exactly",
    "[tps][mapping_file]") {
  // 3,000 centres: the file passes the writer's 64 KiB pieces many times over.
  SplineParts p;
  p.kernel = Kernel::Paper;
  p.centres = random_points(3000, 21, 0.3);
  p.weights = random_points(3000, 22, 1e-9);
  p.weights.row(0) << 1.0, -2.0, 0.0;        // integral doubles keep a decimal point
  p.weights.row(1) << 1e-300, 5e-324, -0.0;  // the extremes: tiny, subnormal, negative zero
  p.source = p.centres;
  p.affine.setZero();
  p.affine.row(1) << 1.5, 0.0, 0.0;
  p.affine.row(2) << 0.0, 1.5, 0.0;
  p.affine.row(3) << 0.0, 0.0, 1.5;
  p.condition = std::numeric_limits<double>::quiet_NaN();  // written as null
  // What a fit makes of its sources, which reading checks: normalised on their mean and largest
  // distance from it, the weights meeting the side conditions sum w_i = 0, sum w_i c_i = 0 (the
  // rows after the first two corrected, so that those keep their extremes).
  p.centre = p.centres.colwise().mean().transpose();
  p.scale = (p.centres.rowwise() - p.centre.transpose()).rowwise().norm().maxCoeff();
  {
    Eigen::MatrixXd P(3000, 4);
    P << Eigen::VectorXd::Ones(3000), (p.centres.rowwise() - p.centre.transpose()) / p.scale;
    const Eigen::MatrixXd rest = P.bottomRows(2998);
    const Eigen::MatrixXd side = P.transpose() * p.weights;
    p.weights.bottomRows(2998) -= rest * (rest.transpose() * rest).ldlt().solve(side);
  }
  // The targets where the spline sends its sources, as a fitted spline's are (to rounding):
  // reading checks that it hits them.
  p.target = ThinPlateSpline(p).evaluate(p.source);
  const ThinPlateSpline g(p);
  ScratchDir dir;
  write_mapping(dir / "big.json", g);
  const std::string text = read_text(dir / "big.json");
  CHECK(text == mapping_json(g));
  CHECK(text.size() > 100000);
  CHECK_THAT(text, Contains("  [1.0, -2.0, 0.0],\n"));
  CHECK_THAT(text, Contains("[1e-300, 5e-324, -0.0]"));
  CHECK_THAT(text, Contains("\"condition\": null"));
  const nlohmann::json j = nlohmann::json::parse(text);  // valid JSON
  CHECK(j["centres"].size() == 3000);
  const ThinPlateSpline h = parse_mapping(text, "big.json");
  CHECK(same_bits(h.parts().centres, p.centres));
  CHECK(same_bits(h.parts().weights, p.weights));
  CHECK(same_bits(h.parts().target, p.target));
  CHECK(std::signbit(h.parts().weights(1, 2)));
}

TEST_CASE("mapping file: read_mapping refuses a spline whose weights were edited, as read_map does",
          "[tps][mapping_file]") {
  const ThinPlateSpline g = example_spline(Kernel::Paper);
  nlohmann::json j = nlohmann::json::parse(mapping_json(g));
  j["weights"][0][0] = j["weights"][0][0].get<double>() + 0.01;
  const std::string edited = j.dump();
  CHECK_THROWS_WITH(parse_mapping(edited, "edited.json"),
                    Contains("edited.json") && Contains("does not send its landmarks"));
  CHECK_THROWS_AS(parse_map(edited, "edited.json"), InputError);
  CHECK_NOTHROW(parse_mapping(mapping_json(g), "good.json"));
}

TEST_CASE("mapping file: unknown fields are ignored and extra fields can be added",
          "[tps][mapping_file]") {
  const ThinPlateSpline g = example_spline(Kernel::Paper);
  const std::string text = mapping_json(g, R"({"boundary": {"path": "slave.ply"}})");
  CHECK_THAT(text, Contains("\"boundary\""));
  const ThinPlateSpline h = parse_mapping(text, "map.json");
  CHECK(same_bits(h.parts().weights, g.parts().weights));
  CHECK_THROWS_AS(mapping_json(g, R"({"kernel": "x"})"), InputError);
  ScratchDir dir;  // refused before the file is opened: nothing written
  CHECK_THROWS_AS(write_mapping(dir / "x.json", g, R"({"kernel": "x"})"), InputError);
  CHECK_FALSE(std::filesystem::exists(dir / "x.json"));
}

TEST_CASE("mapping file: bad files are rejected with a message naming the file",
          "[tps][mapping_file]") {
  const std::string good = mapping_json(example_spline(Kernel::Paper));
  auto rejects = [](const std::string& text, const std::string& needle) {
    INFO(needle);
    try {
      (void)parse_mapping(text, "bad.json");
      FAIL("no error");
    } catch (const InputError& e) {
      CHECK_THAT(e.what(), Contains("bad.json") && Contains(needle));
    }
  };
  auto replaced = [&good](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    REQUIRE(at != std::string::npos);
    return s.replace(at, from.size(), to);
  };
  rejects(good.substr(0, good.size() / 2), "truncated");
  rejects("", "truncated");
  rejects("{\"a\": 1}", "not a workspan mapping file");
  rejects("[1, 2]", "not a workspan mapping file");
  rejects("{\"format\": \"workspan-mapping\", \"version\": 1, ]", "not valid JSON");
  rejects(replaced("\"version\": 1", "\"version\": 5"), "version 5 is not supported");
  rejects(replaced("\"version\": 1", "\"version\": 2"), "missing field \"model\"");
  rejects(replaced("\"kernel\": \"paper\"", "\"kernel\": \"gaussian\""), "kernel");
  rejects(replaced("\"units\": \"m\"", "\"units\": \"mm\""), "units");
  rejects(replaced("\"weights\"", "\"weightz\""), "missing field \"weights\"");
  rejects(replaced("\"affine\": [", "\"affine\": [[1, 2, 3], "), "affine");
  rejects(replaced("\"scale\": ", "\"scale\": -"), "scale");
  rejects(replaced("\"lambda\": ", "\"lambda\": \"x\", \"lambda_old\": "), "lambda");
  ScratchDir dir;
  CHECK_THROWS_WITH(read_mapping(dir / "missing.json"), Contains("missing.json"));
}

TEST_CASE(
    "mapping file: numbers beyond a double, a kernel name with a NUL and centres "
    "spanning an infinite box are clear errors",
    "[tps][mapping_file][hardening]") {
  const std::string good = mapping_json(example_spline(Kernel::Wendland));
  auto rejects = [](const std::string& text, const std::string& needle) {
    INFO(needle);
    try {
      (void)parse_map(text, "bad.json");
      FAIL("no error");
    } catch (const InputError& e) {
      CHECK_THAT(e.what(), Contains("bad.json") && Contains(needle));
      CHECK_THAT(e.what(), !Contains("internal") && !Contains("json.exception"));
    }
  };
  auto replaced = [&good](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    REQUIRE(at != std::string::npos);
    return s.replace(at, from.size(), to);
  };
  // 1e309 once escaped as "internal error: [json.exception.out_of_range.406]".
  const std::string huge = replaced("\"lambda\": ", "\"lambda\": 1e309, \"old\": ");
  rejects(huge, "'1e309'");
  rejects(huge, "at byte " + std::to_string(huge.find("1e309") + 5));
  rejects(replaced("\"kernel\": \"wendland\"", "\"kernel\": \"wendland\\u0000\""), "kernel");
  // Centres at -1e308 and 1e308: each finite, but the box between them is not; the neighbour
  // grid of the evaluator once searched for a cell size forever.
  nlohmann::json j = nlohmann::json::parse(good);
  REQUIRE(j["centres"].size() >= 2);
  j["centres"][0] = {-1e308, 0.0, 0.0};
  j["centres"][1] = {1e308, 0.0, 0.0};
  const std::string two = j.dump();
  rejects(two, "centres");
}
