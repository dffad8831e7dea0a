// SPDX-License-Identifier: GPL-3.0-or-later
// `workspan tps fit` and `workspan apply` (shared CLI contract): outputs, exit codes, no
// partial output.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <random>

#include "common/csv.h"
#include "mapping/mapping_file.h"
#include "support/support.h"
#include "tps/sparse/sparse_evaluator.h"

using namespace workspan;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using workspan::test::run_workspan;
using workspan::test::ScratchDir;
using workspan::test::write_text;

namespace {

void write_landmarks(const ScratchDir& dir) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  Eigen::MatrixX3d S(30, 3);
  for (Eigen::Index i = 0; i < S.size(); ++i) S.data()[i] = u(rng);
  Eigen::MatrixX3d T = 2.0 * S;
  T.col(2) += 3.0 * S.col(0).cwiseProduct(S.col(1));
  write_csv_points(dir / "s.csv", S);
  write_csv_points(dir / "t.csv", T);
  write_csv_points(dir / "p.csv", S.topRows(10) * 0.9);
}

}  // namespace

TEST_CASE("cli tps: fit then apply reproduces the targets and the spline", "[tps][cli]") {
  ScratchDir dir;
  write_landmarks(dir);
  for (const char* kernel : {"paper", "biharmonic", "wendland --support 0.2"}) {
    INFO(kernel);
    const auto fit = run_workspan(
        std::string("tps fit --source s.csv --target t.csv --kernel ") + kernel + " -o map.json",
        dir.path());
    REQUIRE(fit.exit_code == 0);
    CHECK_THAT(fit.out, Contains("30 landmark pairs") && Contains("bending energy") &&
                            Contains("condition"));
    const auto app = run_workspan("apply map.json --in s.csv -o q.csv", dir.path());
    REQUIRE(app.exit_code == 0);
    const CsvTable q = read_csv(dir / "q.csv");
    CHECK(q.columns == std::vector<std::string>{"x", "y", "z"});
    const Eigen::MatrixX3d T = read_csv_points(dir / "t.csv");
    CHECK((q.values - T).cwiseAbs().maxCoeff() <= 1e-12);

    const auto jac = run_workspan("apply map.json --in p.csv -o qj.csv --jacobian", dir.path());
    REQUIRE(jac.exit_code == 0);
    const CsvTable qj = read_csv(dir / "qj.csv");
    CHECK(qj.columns == std::vector<std::string>{"x", "y", "z", "j11", "j12", "j13", "j21", "j22",
                                                 "j23", "j31", "j32", "j33"});
    const ThinPlateSpline g = read_mapping(dir / "map.json");
    const Eigen::MatrixX3d P = read_csv_points(dir / "p.csv");
    // apply evaluates a Wendland map through the sparse evaluator (only the centres within
    // the support): bit-identical to it, and equal to the spline to rounding.
    if (g.kernel() == Kernel::Wendland) {
      const SparseSplineEvaluator sparse(g);
      CHECK(qj.values.leftCols<3>() == sparse.evaluate(P));
      CHECK(qj.values.rightCols<9>() == sparse.evaluate_jacobians(P));
      CHECK((qj.values.leftCols<3>() - g.evaluate(P)).cwiseAbs().maxCoeff() <= 1e-12);
      CHECK((qj.values.rightCols<9>() - g.evaluate_jacobians(P)).cwiseAbs().maxCoeff() <= 1e-10);
    } else {
      CHECK(qj.values.leftCols<3>() == g.evaluate(P));
      CHECK(qj.values.rightCols<9>() == g.evaluate_jacobians(P));
    }
  }
}

TEST_CASE("cli tps: fit says when it factored in float; --precision double keeps double",
          "[tps][cli]") {
  ScratchDir dir;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  Eigen::MatrixX3d S(kMixedPrecisionLandmarks, 3);
  for (Eigen::Index i = 0; i < S.size(); ++i) S.data()[i] = u(rng);
  const Eigen::MatrixX3d T = 1.5 * S + 0.1 * S.cwiseProduct(S);
  write_csv_points(dir / "s.csv", S);
  write_csv_points(dir / "t.csv", T);
  const auto mixed = run_workspan("tps fit --source s.csv --target t.csv -o a.json", dir.path());
  REQUIRE(mixed.exit_code == 0);
  CHECK_THAT(mixed.out, Contains("(float factor, ") && Contains(" refinement steps)"));
  const auto dbl = run_workspan(
      "tps fit --source s.csv --target t.csv --precision double -o b.json", dir.path());
  REQUIRE(dbl.exit_code == 0);
  CHECK_THAT(dbl.out, !Contains("float factor"));
  const Eigen::MatrixX3d a = read_mapping(dir / "a.json").evaluate(S);
  const Eigen::MatrixX3d b = read_mapping(dir / "b.json").evaluate(S);
  CHECK((a - T).cwiseAbs().maxCoeff() <= 1e-12);
  CHECK((a - b).cwiseAbs().maxCoeff() <= 1e-12);
  const auto bad =
      run_workspan("tps fit --source s.csv --target t.csv --precision half -o c.json", dir.path());
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.err, Contains("--precision"));
}

TEST_CASE("cli tps: bad input exits 1 with one error line and leaves no output", "[tps][cli]") {
  ScratchDir dir;
  write_landmarks(dir);
  write_text(dir / "short.csv", "x,y,z\n0,0,0\n1,0,0\n0,1,0\n");
  write_text(dir / "flat.csv", "x,y,z\n0,0,0\n1,0,0\n0,1,0\n1,1,0\n2,3,0\n");
  write_text(dir / "flat_t.csv", "x,y,z\n0,0,0\n1,0,0\n0,1,0\n1,1,0\n2,3,1\n");
  write_text(dir / "trunc.json", "{\"format\": \"workspan-mapping\", \"version\": 1, \"kern");
  const std::size_t files = dir.file_count();
  struct Case {
    std::string args, needle;
  };
  for (const Case& c : std::vector<Case>{
           {"tps fit --source s.csv --target short.csv -o m.json", "short.csv"},
           {"tps fit --source flat.csv --target flat_t.csv -o m.json", "coplanar"},
           {"tps fit --source s.csv --target t.csv --kernel wendland -o m.json", "--support"},
           {"tps fit --source s.csv --target t.csv --lambda -1 -o m.json", "lambda"},
           {"tps fit --source missing.csv --target t.csv -o m.json", "missing.csv"},
           {"apply trunc.json --in p.csv -o q.csv", "truncated"},
           {"apply nothere.json --in p.csv -o q.csv", "nothere.json"},
       }) {
    INFO(c.args);
    const auto r = run_workspan(c.args, dir.path());
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, StartsWith("workspan: error: ") && Contains(c.needle));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(dir.file_count() == files);
  }
  for (const char* args : {"tps", "tps fit --source s.csv", "apply --in p.csv -o q.csv",
                           "tps fit --source s.csv --target t.csv --kernel cubic -o m.json"}) {
    INFO(args);
    const auto r = run_workspan(args, dir.path());
    CHECK(r.exit_code == 2);
    CHECK(dir.file_count() == files);
  }
}
