// SPDX-License-Identifier: GPL-3.0-or-later
// TpsSystem: the dense system of one set of sources, factored once and solved for many
// targets, bit for bit as fit_tps; its info() on sources that determine no spline.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "common/error.h"
#include "support/support.h"
#include "tps/spline.h"
#include "tps/system.h"

using namespace workspan;
using Catch::Matchers::Contains;

using workspan::test::random_rows;

namespace {

Eigen::MatrixX3d warp(const Eigen::MatrixX3d& P, double a) {
  Eigen::MatrixX3d T(P.rows(), 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d p = P.row(i);
    T.row(i) << 0.8 * p.x() - 0.3 * p.y() + a * std::sin(3 * p.z()),
        0.3 * p.x() + 0.9 * p.y() + a * p.x() * p.z(), 1.2 * p.z() + a * p.squaredNorm();
  }
  return T;
}

// Every bit of two matrices (NaN equal to NaN).
template <typename A, typename B>
bool same_bits(const A& a, const B& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      if (!(a(i, j) == b(i, j) || (std::isnan(a(i, j)) && std::isnan(b(i, j))))) return false;
  return true;
}

bool same_bits(double a, double b) {
  return a == b || (std::isnan(a) && std::isnan(b));
}

void check_same_spline(const ThinPlateSpline& g, const ThinPlateSpline& f) {
  const SplineParts& a = g.parts();
  const SplineParts& b = f.parts();
  CHECK(a.kernel == b.kernel);
  CHECK(same_bits(a.support, b.support));
  CHECK(same_bits(a.lambda, b.lambda));
  CHECK(same_bits(a.centre, b.centre));
  CHECK(same_bits(a.scale, b.scale));
  CHECK(same_bits(a.centres, b.centres));
  CHECK(same_bits(a.weights, b.weights));
  CHECK(same_bits(a.affine, b.affine));
  CHECK(same_bits(a.source, b.source));
  CHECK(same_bits(a.target, b.target));
  CHECK(same_bits(a.condition, b.condition));
  CHECK(same_bits(a.bending_energy, b.bending_energy));
}

struct Case {
  std::string name;
  FitOptions options;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  for (Solver solver : {Solver::NullSpace, Solver::LU}) {
    const std::string sname = solver == Solver::LU ? " lu" : " nullspace";
    for (double lambda : {0.0, 1e-4}) {
      const std::string lname = lambda > 0.0 ? " lambda 1e-4" : "";
      FitOptions paper{Kernel::Paper, lambda};
      paper.solver = solver;
      out.push_back({"paper" + sname + lname, paper});
      FitOptions biharmonic{Kernel::Biharmonic, lambda};
      biharmonic.solver = solver;
      out.push_back({"biharmonic" + sname + lname, biharmonic});
      FitOptions wendland{Kernel::Wendland, lambda, 0.2};
      wendland.solver = solver;
      out.push_back({"wendland" + sname + lname, wendland});
    }
  }
  return out;
}

}  // namespace

TEST_CASE("tps: a TpsSystem factored once solves several targets bit for bit as fit_tps", "[tps]") {
  // A workspace in metres off the origin, with an identical pair (merged at lambda = 0).
  Eigen::MatrixX3d S = random_rows(60, 11, 0.12, Eigen::Vector3d(0.4, -0.2, 0.9));
  S.row(41) = S.row(7);
  std::vector<Eigen::MatrixX3d> targets;
  for (double a : {0.0, 0.02, 0.05, 0.1}) targets.push_back(warp(S, a));
  targets.push_back(S);  // the identity: an affine target, zero kernel weights
  const Eigen::MatrixX3d queries = random_rows(50, 12, 0.15, Eigen::Vector3d(0.4, -0.2, 0.9));
  for (const Case& c : cases()) {
    INFO(c.name);
    const TpsSystem system(S, c.options);
    REQUIRE(system.info() == Eigen::Success);
    CHECK(system.message().empty());
    CHECK(system.rows() == S.rows());
    CHECK(std::isfinite(system.condition_estimate()));
    for (std::size_t k = 0; k < targets.size(); ++k) {
      INFO("target " << k);
      const ThinPlateSpline g = system.solve(targets[k]);
      const ThinPlateSpline f = fit_tps(S, targets[k], c.options);
      check_same_spline(g, f);
      CHECK(same_bits(g.evaluate(queries), f.evaluate(queries)));
      CHECK(same_bits(system.bending_energy(targets[k]), f.bending_energy()));
      CHECK(same_bits(system.condition_estimate(), f.condition_estimate()));
    }
  }
}

TEST_CASE("tps: TpsSystem::bending_energy is the energy of the fitted spline", "[tps]") {
  const Eigen::MatrixX3d S = random_rows(80, 21);
  for (const Case& c : cases()) {
    INFO(c.name);
    const TpsSystem system(S, c.options);
    REQUIRE(system.info() == Eigen::Success);
    for (double a : {0.03, 0.1}) {
      const Eigen::MatrixX3d T = warp(S, a);
      const double e = system.bending_energy(T);
      CHECK(same_bits(e, fit_tps(S, T, c.options).bending_energy()));
      // The O(n^2) sum of ThinPlateSpline::bending_energy over the centres, computed from the
      // weights alone: the same energy up to rounding.
      SplineParts parts = system.solve(T).parts();
      parts.bending_energy = std::numeric_limits<double>::quiet_NaN();
      const double summed = ThinPlateSpline(parts).bending_energy();
      CHECK(e > 0.0);
      CHECK(std::abs(e - summed) <= 1e-8 * std::abs(summed));
    }
    // An affine target bends nothing.
    CHECK(std::abs(system.bending_energy(S)) <= 1e-12);
  }
}

TEST_CASE("tps: TpsSystem reports sources that determine no spline through info()", "[tps]") {
  const Eigen::MatrixX3d S = random_rows(20, 31);
  const Eigen::MatrixX3d T = warp(S, 0.1);
  const double inf = std::numeric_limits<double>::infinity();
  // What fit_tps throws, as `what`.
  const auto fit_error = [](const Eigen::MatrixX3d& s, const Eigen::MatrixX3d& t,
                            const FitOptions& o) -> std::string {
    try {
      (void)fit_tps(s, t, o);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "no error";
  };

  SECTION("nearly coincident sources: a singular or badly conditioned system") {
    Eigen::MatrixX3d near = S;
    Eigen::MatrixX3d Tn = T;
    near.row(9) = S.row(3) + Eigen::RowVector3d(1e-11, 0, 0);
    Tn.row(9) = T.row(3) + Eigen::RowVector3d(0.5, 0, 0);
    for (Solver solver : {Solver::NullSpace, Solver::LU}) {
      FitOptions o;
      o.solver = solver;
      const TpsSystem system(near, o);
      CHECK(system.info() == Eigen::NumericalIssue);
      CHECK_THAT(system.message(), Contains("conditioned") || Contains("singular"));
      CHECK_THAT(system.message(), Contains("spline.lambda"));
      CHECK(system.message() == fit_error(near, Tn, o));
      CHECK(system.bending_energy(Tn) == inf);
      CHECK_THROWS_AS(system.solve(Tn), ComputeError);
      // Smoothing makes the same sources solvable.
      o.lambda = 1e-6;
      CHECK(TpsSystem(near, o).info() == Eigen::Success);
    }
  }

  SECTION("coplanar, collinear, one point, too few or non-finite sources: invalid input") {
    Eigen::MatrixX3d flat = S;
    flat.col(2).setConstant(0.3);
    Eigen::MatrixX3d line(5, 3);
    line << 0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4;
    const Eigen::MatrixX3d point = Eigen::MatrixX3d::Constant(6, 3, 0.25);
    Eigen::MatrixX3d nan = S;
    nan(6, 1) = std::numeric_limits<double>::quiet_NaN();
    const std::vector<std::pair<Eigen::MatrixX3d, std::string>> bad = {
        {flat, "coplanar"},
        {line, "coplanar"},
        {point, "the same point"},
        {S.topRows(3), "at least 4"},
        {nan, "source landmark 7 is not finite"}};
    for (const auto& [source, needle] : bad) {
      INFO(needle);
      const TpsSystem system(source, {});
      CHECK(system.info() == Eigen::InvalidInput);
      CHECK_THAT(system.message(), Contains(needle));
      const Eigen::MatrixX3d target = random_rows(int(source.rows()), 32);
      CHECK(system.bending_energy(target) == inf);
      CHECK_THROWS_AS(system.solve(target), InputError);
      CHECK(system.message() == fit_error(source, target, {}));
    }
  }

  SECTION("a merged source with two targets: solve throws, bending_energy is +inf") {
    Eigen::MatrixX3d dup = S;
    dup.row(12) = S.row(4);
    const TpsSystem system(dup, {});
    REQUIRE(system.info() == Eigen::Success);
    try {
      (void)system.solve(T);
      FAIL("no error");
    } catch (const InputError& e) {
      CHECK_THAT(e.what(), Contains("source landmarks 5 and 13 are the same point"));
      CHECK(std::string(e.what()) == fit_error(dup, T, {}));
    }
    CHECK(system.bending_energy(T) == inf);
    Eigen::MatrixX3d same = T;
    same.row(12) = T.row(4);
    CHECK(std::isfinite(system.bending_energy(same)));
  }

  SECTION("targets of the wrong size or not finite, and bad options, throw InputError") {
    const TpsSystem system(S, {});
    CHECK_THROWS_AS(system.solve(T.topRows(19)), InputError);
    CHECK_THROWS_AS(system.bending_energy(T.topRows(19)), InputError);
    Eigen::MatrixX3d bad = T;
    bad(2, 0) = inf;
    CHECK_THROWS_WITH(system.solve(bad), Contains("target landmark 3 is not finite"));
    CHECK(system.bending_energy(bad) == inf);
    CHECK_THROWS_AS(TpsSystem(S, FitOptions{Kernel::Paper, -1.0}), InputError);
    CHECK_THROWS_AS(TpsSystem(S, FitOptions{Kernel::Wendland}), InputError);
  }
}

TEST_CASE("tps: a TpsSystem moved keeps its factorisation", "[tps]") {
  const Eigen::MatrixX3d S = random_rows(30, 41);
  const Eigen::MatrixX3d T = warp(S, 0.1);
  TpsSystem a(S, {});
  TpsSystem b(std::move(a));
  CHECK(b.info() == Eigen::Success);
  CHECK(same_bits(b.solve(T).parts().weights, fit_tps(S, T).parts().weights));
  TpsSystem c(S.topRows(10), {});
  c = std::move(b);
  CHECK(c.rows() == 30);
  CHECK(same_bits(c.bending_energy(T), fit_tps(S, T).bending_energy()));
}

// --- Precision::Auto: a float factorisation refined in double, for large systems.
//
// At a thousand landmarks and more, two solves of the same system are equal only up to
// rounding: OpenBLAS's kernels sum in an order that depends on the alignment of the matrix's
// memory, which depends on what the process allocated before. So these tests compare to
// tolerances where the tests above compare bits.

namespace {

// max |a - b| <= tol max |b|
template <typename A, typename B>
bool close(const A& a, const B& b, double tol) {
  return (a - b).cwiseAbs().maxCoeff() <= tol * b.cwiseAbs().maxCoeff();
}
bool close(double a, double b, double tol) {
  return std::abs(a - b) <= tol * std::abs(b);
}

// n random sources in a cube of side 2 with 19 of them within `cluster` of the first (the
// nearer, the worse the system's condition), and a smooth target.
struct ClusteredCase {
  Eigen::MatrixX3d source, target;
};
ClusteredCase clustered(Eigen::Index n, double cluster, unsigned seed) {
  ClusteredCase c{random_rows(n, seed, 1.0), {}};
  const Eigen::MatrixX3d offsets = random_rows(19, seed + 1, 1.0);
  for (Eigen::Index k = 1; k < 20 && cluster > 0.0; ++k)
    c.source.row(k) = c.source.row(0) + cluster * offsets.row(k - 1);
  c.target = warp(c.source, 0.1);
  return c;
}

}  // namespace

TEST_CASE(
    "tps: Precision::Auto factors a large system in float and refines it to double's "
    "accuracy",
    "[tps]") {
  const ClusteredCase c = clustered(1200, 0.0, 31);
  const Eigen::MatrixX3d queries = random_rows(300, 32, 1.1);
  for (Kernel kernel : {Kernel::Paper, Kernel::Biharmonic}) {
    INFO(kernel_name(kernel));
    FitOptions mixed{kernel};
    FitOptions dbl{kernel};
    dbl.precision = Precision::Double;
    const ThinPlateSpline g = fit_tps(c.source, c.target, mixed);
    const ThinPlateSpline h = fit_tps(c.source, c.target, dbl);
    CHECK(g.refinement_steps() > 0);
    CHECK(g.refinement_steps() <= 10);
    CHECK(h.refinement_steps() == 0);
    // Both solve the same system to a backward error of a few eps: their values agree to far
    // below the condition number times eps, and both interpolate the landmarks.
    const Eigen::MatrixX3d a = g.evaluate(queries), b = h.evaluate(queries);
    CHECK((a - b).cwiseAbs().maxCoeff() <= 1e-9 * b.cwiseAbs().maxCoeff());
    CHECK(g.landmark_residuals().cwiseAbs().maxCoeff() <= 1e-12);
    CHECK(std::abs(g.bending_energy() - h.bending_energy()) <= 1e-9 * h.bending_energy());
    // The condition estimate is the float factor's, of the same order as the double one.
    CHECK(g.condition_estimate() >= 0.1 * h.condition_estimate());
    CHECK(g.condition_estimate() <= 100.0 * h.condition_estimate());
    // A TpsSystem refines each target as fit_tps does.
    const TpsSystem system(c.source, mixed);
    REQUIRE(system.info() == Eigen::Success);
    for (double w : {0.0, 0.05}) {
      const Eigen::MatrixX3d T = warp(c.source, w);
      const ThinPlateSpline s = system.solve(T);
      const ThinPlateSpline f = fit_tps(c.source, T, mixed);
      CHECK(s.refinement_steps() > 0);
      CHECK(close(s.parts().weights, f.parts().weights, 1e-9));
      CHECK(close(s.parts().affine, f.parts().affine, 1e-9));
      CHECK(close(s.condition_estimate(), f.condition_estimate(), 1e-6));
      CHECK(close(system.bending_energy(T), f.bending_energy(), 1e-9));
    }
  }
}

TEST_CASE(
    "tps: a mixed TpsSystem's condition estimate is settled once, by whichever comes first: a "
    "solve (even two at once) or info()",
    "[tps]") {
  const ClusteredCase c = clustered(1100, 0.0, 35);
  const Eigen::MatrixX3d T2 = warp(c.source, 0.05);
  const ThinPlateSpline f1 = fit_tps(c.source, c.target), f2 = fit_tps(c.source, T2);
  REQUIRE(f1.refinement_steps() > 0);
  // The estimate made by the first solve's refinement is the one info() makes by its own
  // solves (the same vectors through the same factor), and solves after it agree with fit_tps.
  const TpsSystem by_info(c.source), by_solve(c.source);
  REQUIRE(by_info.info() == Eigen::Success);
  const ThinPlateSpline a = by_solve.solve(c.target);
  CHECK(close(by_info.condition_estimate(), by_solve.condition_estimate(), 1e-6));
  CHECK(close(a.condition_estimate(), by_solve.condition_estimate(), 1e-15));
  CHECK(close(by_info.solve(c.target).parts().weights, f1.parts().weights, 1e-9));
  // Two first solves at once: one settles the estimate, the other waits for it.
  const TpsSystem system(c.source);
  Eigen::MatrixXd w1, w2;
  std::thread t1([&] { w1 = system.solve(c.target).parts().weights; });
  std::thread t2([&] { w2 = system.solve(T2).parts().weights; });
  t1.join();
  t2.join();
  CHECK(close(w1, f1.parts().weights, 1e-9));
  CHECK(close(w2, f2.parts().weights, 1e-9));
  CHECK(close(system.condition_estimate(), f1.condition_estimate(), 1e-6));
}

TEST_CASE("tps: Precision::Auto keeps double below kMixedPrecisionLandmarks and for the LU",
          "[tps]") {
  const ClusteredCase small = clustered(kMixedPrecisionLandmarks - 1, 0.0, 33);
  FitOptions dbl;
  dbl.precision = Precision::Double;
  const ThinPlateSpline g = fit_tps(small.source, small.target);
  const ThinPlateSpline h = fit_tps(small.source, small.target, dbl);
  CHECK(g.refinement_steps() == 0);
  CHECK(close(g.parts().weights, h.parts().weights, 1e-12));
  CHECK(close(g.condition_estimate(), h.condition_estimate(), 1e-12));
  FitOptions lu;
  lu.solver = Solver::LU;
  const ClusteredCase large = clustered(kMixedPrecisionLandmarks, 0.0, 34);
  CHECK(fit_tps(large.source, large.target, lu).refinement_steps() == 0);
}

TEST_CASE(
    "tps: Precision::Auto on an ill-conditioned system: double where float does not pay, "
    "Precision::Double's answer",
    "[tps]") {
  // A cluster of 20 sources within a few millimetres in a 2 m cube: the paper kernel's system
  // has a condition estimate of 1e8 to 1e10. Auto then refines the float factor (up to 10
  // steps at this size), or, where the float factor's estimate is too large
  // (kMixedPrecisionLimit) or a refinement stops paying, solves by a double factorisation: what
  // Precision::Double gives (the fallback's condition estimate stays the float one's).
  // Seed 19 with clusters of 3.7 and 3.9 mm are two of the few cases (2 of 600 fits over seeds
  // 1 to 40 and clusters of 3.5 to 4.2 mm) where a refinement whose float factor passes the
  // limit stops: the fallback, which the float factor's rounding decides.
  int fallbacks = 0, doubles = 0, refined = 0;
  std::vector<std::pair<unsigned, double>> cases;
  for (unsigned seed : {5u, 8u})
    for (double cluster : {0.008, 0.005, 0.0035, 0.003, 0.002}) cases.emplace_back(seed, cluster);
  cases.emplace_back(19u, 0.0037);
  cases.emplace_back(19u, 0.0039);
  for (const auto& [seed, cluster] : cases) {
    INFO("seed " << seed << ", cluster " << cluster);
    const ClusteredCase c = clustered(1000, cluster, seed);
    FitOptions dbl;
    dbl.precision = Precision::Double;
    const ThinPlateSpline g = fit_tps(c.source, c.target);
    const ThinPlateSpline h = fit_tps(c.source, c.target, dbl);
    CHECK(g.landmark_residuals().cwiseAbs().maxCoeff() <= 1e-9);
    // The two answers differ by about the condition number times eps, as two double
    // solves in another order of summation would.
    const double tol = 1e-16 * h.condition_estimate() * 100.0;
    CHECK(close(g.parts().weights, h.parts().weights, tol));
    CHECK(close(g.parts().affine, h.parts().affine, tol));
    if (g.refinement_steps() > 0) {
      ++refined;
    } else {
      // Double from the start (the double condition estimate), or after a refinement that
      // stopped (the float factor's, which differs by far more than rounding).
      (close(g.condition_estimate(), h.condition_estimate(), 1e-6) ? doubles : fallbacks) += 1;
    }
  }
  INFO("refined " << refined << ", double " << doubles << ", fallback " << fallbacks);
  // Every path is taken on this machine's OpenBLAS kernels (the counts may shift on others).
  CHECK(refined > 0);
  CHECK(doubles > 0);
  CHECK(fallbacks > 0);
}
