// SPDX-License-Identifier: GPL-3.0-or-later
// The sparse Wendland fit (tps/sparse/): interpolation, agreement with the dense fit, affine
// reproduction, the neighbour grid and the fast evaluator, and bad input.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "common/error.h"
#include "landmarks/ray_sets.h"
#include "support/support.h"
#include "tps/sparse/neighbour_grid.h"
#include "tps/sparse/sparse_evaluator.h"
#include "tps/sparse/wendland_fit.h"

using Catch::Matchers::Contains;
using workspan::ComputeError;
using workspan::FitOptions;
using workspan::InputError;
using workspan::Kernel;
using workspan::test::error_of;

namespace {

Eigen::MatrixX3d random_points(Eigen::Index n, unsigned seed, double half = 0.1) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-half, half);
  Eigen::MatrixX3d P(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) P.row(i) << u(rng), u(rng), u(rng);
  return P;
}

// A lattice of k^3 points with spacing h, offset from the origin (a workspace in metres).
Eigen::MatrixX3d lattice(int k, double h) {
  Eigen::MatrixX3d P(k * k * k, 3);
  int r = 0;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j)
      for (int l = 0; l < k; ++l) P.row(r++) << 0.3 + i * h, -0.2 + j * h, 0.1 + l * h;
  return P;
}

// n points on a sphere (the Fibonacci directions), radius 0.08 m around (0.4, 0, 0.2):
// boundary landmarks as the paper's rays produce them.
Eigen::MatrixX3d sphere_points(int n) {
  return (0.08 * workspan::fibonacci_directions(n)).rowwise() + Eigen::RowVector3d(0.4, 0.0, 0.2);
}

// A smooth nonlinear target map.
Eigen::MatrixX3d warp(const Eigen::MatrixX3d& S) {
  Eigen::MatrixX3d T(S.rows(), 3);
  for (Eigen::Index i = 0; i < S.rows(); ++i) {
    const Eigen::RowVector3d s = S.row(i);
    T.row(i) << 1.5 * s.x() + 0.02 * std::sin(20 * s.y()), 0.8 * s.y() + 0.03 * s.x() * s.z() * 10,
        s.z() + 0.01 * std::cos(15 * s.x());
  }
  return T;
}

FitOptions wendland(double support, double lambda = 0.0) {
  FitOptions o;
  o.kernel = Kernel::Wendland;
  o.support = support;
  o.lambda = lambda;
  return o;
}

double rel_max(const Eigen::MatrixXd& diff, const Eigen::MatrixXd& ref) {
  return diff.cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
}

struct NamedSet {
  std::string name;
  Eigen::MatrixX3d source;
  double support;
};

std::vector<NamedSet> landmark_sets() {
  return {{"random cube", random_points(400, 1), 0.08},
          {"lattice", lattice(7, 0.02), 0.05},
          {"sphere surface", sphere_points(300), 0.06},
          {"random, tiny support (K diagonal)", random_points(200, 2), 1e-4},
          {"random, support covering all", random_points(150, 3), 1.0}};
}

}  // namespace

TEST_CASE("tps_sparse: the sparse Wendland fit interpolates its landmarks to 1e-9 relative",
          "[tps_sparse]") {
  for (const auto& set : landmark_sets()) {
    INFO(set.name);
    const Eigen::MatrixX3d T = warp(set.source);
    const auto g = workspan::fit_wendland_sparse(set.source, T, wendland(set.support));
    CHECK(g.kernel() == Kernel::Wendland);
    CHECK(g.centre_count() == set.source.rows());
    const workspan::SparseSplineEvaluator fast(g);
    CHECK(rel_max(fast.evaluate(set.source) - T, T) < 1e-9);
    CHECK(rel_max(g.landmark_residuals(), T) < 1e-9);  // the spline's own (dense) evaluation
  }
}

TEST_CASE("tps_sparse: a larger random volume set (n = 5000) interpolates its landmarks",
          "[tps_sparse]") {
  const Eigen::MatrixX3d S = random_points(5000, 7);
  const Eigen::MatrixX3d T = warp(S);
  const auto g = workspan::fit_wendland_sparse(S, T, wendland(0.025));  // ~40 neighbours
  const workspan::SparseSplineEvaluator fast(g);
  CHECK(rel_max(fast.evaluate(S) - T, T) < 1e-9);
}

TEST_CASE("tps_sparse: the sparse fit agrees with the dense fit_tps(Kernel::Wendland)",
          "[tps_sparse]") {
  const Eigen::MatrixX3d Q = random_points(500, 11, 0.12);  // also outside the landmarks
  for (const auto& set : landmark_sets()) {
    for (const double lambda : {0.0, 1e-3}) {
      INFO(set.name << ", lambda " << lambda);
      const Eigen::MatrixX3d T = warp(set.source);
      const auto sparse =
          workspan::fit_wendland_sparse(set.source, T, wendland(set.support, lambda));
      const auto dense = workspan::fit_tps(set.source, T, wendland(set.support, lambda));
      const Eigen::MatrixX3d ref = dense.evaluate(Q);
      CHECK(rel_max(sparse.evaluate(Q) - ref, ref) < 1e-9);
      CHECK(rel_max(workspan::SparseSplineEvaluator(sparse).evaluate(Q) - ref, ref) < 1e-9);
      CHECK(sparse.bending_energy() == Approx(dense.bending_energy()).epsilon(1e-7).margin(1e-12));
    }
  }
}

TEST_CASE("tps_sparse: affine targets are reproduced exactly with all weights ~ 0",
          "[tps_sparse]") {
  Eigen::Matrix3d A;
  A << 1.2, 0.1, -0.3, 0.05, 0.9, 0.2, -0.1, 0.4, 1.1;
  const Eigen::RowVector3d c(0.05, -0.2, 0.3);
  const Eigen::MatrixX3d Q = random_points(300, 5, 0.15);
  for (const auto& set : landmark_sets()) {
    INFO(set.name);
    const Eigen::MatrixX3d T = (set.source * A.transpose()).rowwise() + c;
    const auto g = workspan::fit_wendland_sparse(set.source, T, wendland(set.support));
    CHECK(g.is_affine(1e-9));
    const Eigen::MatrixX3d expect = (Q * A.transpose()).rowwise() + c;
    CHECK(rel_max(workspan::SparseSplineEvaluator(g).evaluate(Q) - expect, expect) < 1e-9);
  }
}

TEST_CASE("tps_sparse: the fast evaluator matches the spline's values and Jacobians",
          "[tps_sparse]") {
  const Eigen::MatrixX3d S = random_points(300, 21);
  const Eigen::MatrixX3d T = warp(S);
  const auto g = workspan::fit_wendland_sparse(S, T, wendland(0.07));
  const workspan::SparseSplineEvaluator fast(g);
  const Eigen::MatrixX3d Q = random_points(200, 22, 0.13);
  const Eigen::MatrixX3d ref = g.evaluate(Q);
  const Eigen::MatrixXd refJ = g.evaluate_jacobians(Q);
  CHECK(rel_max(fast.evaluate(Q) - ref, ref) < 1e-12);
  CHECK(rel_max(fast.evaluate_jacobians(Q) - refJ, refJ) < 1e-10);
  // And the analytic Jacobian against central differences.
  for (Eigen::Index i = 0; i < 20; ++i) {
    const Eigen::Vector3d x = Q.row(i).transpose();
    const Eigen::Matrix3d J = fast.jacobian(x);
    Eigen::Matrix3d fd;
    const double h = 1e-6;
    for (int d = 0; d < 3; ++d) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(d) * h;
      fd.col(d) = (fast(x + e) - fast(x - e)) / (2 * h);
    }
    CHECK((J - fd).cwiseAbs().maxCoeff() < 1e-6 * (1.0 + J.cwiseAbs().maxCoeff()));
  }
}

TEST_CASE("tps_sparse: the neighbour grid finds exactly the points within the radius",
          "[tps_sparse]") {
  const Eigen::MatrixX3d P = random_points(2000, 31);
  for (const double build_radius : {0.01, 0.05, 1e-5}) {
    const workspan::NeighbourGrid grid(P, build_radius);
    const Eigen::MatrixX3d Q = random_points(100, 32, 0.13);
    for (const double radius : {build_radius, 0.03, 0.2}) {
      for (Eigen::Index q = 0; q < Q.rows(); ++q) {
        std::set<Eigen::Index> found, expect;
        grid.for_each_within(Q.row(q).transpose(), radius,
                             [&](Eigen::Index k, double) { found.insert(grid.order()[k]); });
        for (Eigen::Index i = 0; i < P.rows(); ++i)
          if ((P.row(i) - Q.row(q)).squaredNorm() < radius * radius) expect.insert(i);
        REQUIRE(found == expect);
      }
    }
  }
}

TEST_CASE("tps_sparse: the neighbour grid refuses points that span no finite box", "[tps_sparse]") {
  Eigen::MatrixX3d P = random_points(20, 33);
  for (const double bad : {std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN(), 1.7e308}) {
    P(3, 1) = bad;
    P(4, 1) = -1.7e308;  // with 1.7e308, a span beyond the largest double
    CHECK_THROWS_AS(workspan::NeighbourGrid(P, 0.1), workspan::InputError);
  }
}

TEST_CASE("tps_sparse: bad input is rejected with a clear error", "[tps_sparse]") {
  const Eigen::MatrixX3d S = random_points(50, 41);
  const Eigen::MatrixX3d T = warp(S);
  using workspan::fit_wendland_sparse;

  SECTION("support <= 0 or not finite") {
    for (const double R : {0.0, -0.1, std::nan(""), HUGE_VAL}) {
      CHECK_THAT(error_of<InputError>([&] { fit_wendland_sparse(S, T, wendland(R)); }),
                 Contains("support"));
    }
  }
  SECTION("another kernel") {
    FitOptions o = wendland(0.1);
    o.kernel = Kernel::Paper;
    CHECK_THAT(error_of<InputError>([&] { fit_wendland_sparse(S, T, o); }), Contains("wendland"));
  }
  SECTION("NaN or Inf in a landmark names the row") {
    Eigen::MatrixX3d bad = T;
    bad(17, 1) = std::nan("");
    CHECK_THAT(error_of<InputError>([&] { fit_wendland_sparse(S, bad, wendland(0.1)); }),
               Contains("18"));
    Eigen::MatrixX3d bad_s = S;
    bad_s(3, 0) = HUGE_VAL;
    CHECK_THAT(error_of<InputError>([&] { fit_wendland_sparse(bad_s, T, wendland(0.1)); }),
               Contains("4"));
  }
  SECTION("counts that differ, too few landmarks, coplanar sources") {
    CHECK_THROWS_AS(fit_wendland_sparse(S, T.topRows(49), wendland(0.1)), InputError);
    CHECK_THROWS_AS(fit_wendland_sparse(S.topRows(3), T.topRows(3), wendland(0.1)), InputError);
    Eigen::MatrixX3d flat = S;
    flat.col(2).setConstant(0.5);
    CHECK_THAT(error_of<InputError>([&] { fit_wendland_sparse(flat, T, wendland(0.1)); }),
               Contains("coplanar"));
  }
  SECTION("a duplicate source with another target names both rows and suggests lambda") {
    Eigen::MatrixX3d dup = S;
    dup.row(30) = S.row(7);
    CHECK_THAT(error_of<InputError>([&] { fit_wendland_sparse(dup, T, wendland(0.1)); }),
               Contains("8 and 31") && Contains("lambda"));
    // With smoothing the duplicate is legitimate (two noisy measurements of one point).
    const auto g = fit_wendland_sparse(dup, T, wendland(0.1, 1e-3));
    CHECK(g.centre_count() == 50);
    // An identical pair is merged, as in fit_tps.
    Eigen::MatrixX3d dup_t = T;
    dup_t.row(30) = T.row(7);
    const auto merged = fit_wendland_sparse(dup, dup_t, wendland(0.1));
    CHECK(merged.centre_count() == 49);
    CHECK(rel_max(merged.landmark_residuals(), dup_t) < 1e-9);
  }
  SECTION("nearly coincident sources with different targets fail and suggest lambda") {
    Eigen::MatrixX3d near = S;
    near.row(30) = S.row(7) + Eigen::RowVector3d(1e-11, 0, 0);
    CHECK_THAT(error_of<ComputeError>([&] { fit_wendland_sparse(near, T, wendland(0.1)); }),
               Contains("lambda"));
  }
  SECTION("a support so large that K would not fit in memory fails early with advice") {
    const Eigen::MatrixX3d big = random_points(20000, 42);
    workspan::SparseFitLimits tight;
    tight.max_bytes = 1e8;  // 100 MB: K of 20000 landmarks all coupled needs ~3.2 GB
    CHECK_THAT(
        error_of<ComputeError>([&] { fit_wendland_sparse(big, warp(big), wendland(1.0), tight); }),
        Contains("support of at most") && Contains("GB"));
  }
}
