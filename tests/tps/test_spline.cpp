// SPDX-License-Identifier: GPL-3.0-or-later
// Properties of the dense spline fit and its evaluation (section II, eq. 2-7).
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "common/error.h"
#include "support/support.h"
#include "tps/spline.h"

using namespace workspan;
using Catch::Matchers::Contains;

using workspan::test::random_rows;

namespace {

struct LandmarkSet {
  std::string name;
  Eigen::MatrixX3d source;
  Eigen::MatrixX3d target;
};

// A smooth nonlinear target: a mild bulge plus a rotation and scaling.
Eigen::MatrixX3d warp(const Eigen::MatrixX3d& P) {
  Eigen::MatrixX3d T(P.rows(), 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d p = P.row(i);
    T.row(i) << 0.8 * p.x() - 0.3 * p.y() + 0.1 * std::sin(3 * p.z()),
        0.3 * p.x() + 0.9 * p.y() + 0.05 * p.x() * p.z(), 1.2 * p.z() + 0.1 * p.squaredNorm();
  }
  return T;
}

Eigen::MatrixX3d grid_points(int k, double spacing) {
  Eigen::MatrixX3d P(k * k * k, 3);
  int r = 0;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j)
      for (int l = 0; l < k; ++l) P.row(r++) << i * spacing, j * spacing, l * spacing;
  return P;
}

// The six landmarks of Figure 2: the unit sphere's poles on each axis.
Eigen::MatrixX3d sphere_landmarks() {
  Eigen::MatrixX3d S(6, 3);
  S << 0, 0, 1, 0, 0, -1, 0, 1, 0, 0, -1, 0, 1, 0, 0, -1, 0, 0;
  return S;
}

std::vector<LandmarkSet> landmark_sets() {
  std::vector<LandmarkSet> sets;
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto S = random_rows(40 + 30 * int(seed), seed);
    sets.push_back({"random cube seed " + std::to_string(seed), S, warp(S)});
  }
  // Master workspace in metres, far from the origin (a Phantom's frame): tests normalisation.
  const auto M = random_rows(60, 7, 0.12, Eigen::Vector3d(0.4, -0.2, 0.9));
  sets.push_back({"small workspace off the origin", M, warp(M) * 0.5});
  const auto G = grid_points(4, 0.05);
  sets.push_back({"regular 4x4x4 grid", G, warp(G)});
  Eigen::MatrixX3d T = sphere_landmarks();
  T(0, 2) = 3.0;
  sets.push_back({"figure 2 sphere", sphere_landmarks(), T});
  return sets;
}

const Kernel kKernels[] = {Kernel::Paper, Kernel::Biharmonic};
const Solver kSolvers[] = {Solver::NullSpace, Solver::LU};

}  // namespace

TEST_CASE("tps: lambda = 0 interpolates every landmark (both kernels, both solvers)", "[tps]") {
  for (const auto& set : landmark_sets()) {
    for (Kernel k : kKernels) {
      for (Solver solver : kSolvers) {
        INFO(set.name << ", kernel " << kernel_name(k) << ", solver " << int(solver));
        FitOptions o;
        o.kernel = k;
        o.solver = solver;
        const ThinPlateSpline g = fit_tps(set.source, set.target, o);
        const double spread = set.target.cwiseAbs().maxCoeff();
        CHECK(g.landmark_residuals().cwiseAbs().maxCoeff() <= 1e-10 * spread);
        CHECK(std::isfinite(g.condition_estimate()));
        CHECK(g.bending_energy() > 0.0);
        CHECK_FALSE(g.is_affine(1e-9));
      }
    }
  }
}

TEST_CASE("tps: wendland through fit_tps interpolates its landmarks", "[tps]") {
  const auto S = random_rows(200, 11);
  FitOptions o;
  o.kernel = Kernel::Wendland;
  o.support = 0.8;
  const ThinPlateSpline g = fit_tps(S, warp(S), o);
  CHECK(g.landmark_residuals().cwiseAbs().maxCoeff() <= 1e-10);
  CHECK(g.bending_energy() > 0.0);
}

TEST_CASE("tps: the two solvers give the same spline", "[tps]") {
  const auto S = random_rows(150, 5);
  const auto T = warp(S);
  const auto X = random_rows(50, 6, 1.3);
  for (Kernel k : kKernels) {
    FitOptions a, b;
    a.kernel = b.kernel = k;
    b.solver = Solver::LU;
    const auto ga = fit_tps(S, T, a).evaluate(X), gb = fit_tps(S, T, b).evaluate(X);
    CHECK((ga - gb).cwiseAbs().maxCoeff() <= 1e-9);
  }
}

TEST_CASE("tps: affine targets are reproduced exactly with zero kernel weights", "[tps]") {
  Eigen::Matrix3d A;
  A << 1.5, -0.2, 0.3, 0.1, 0.7, -0.4, 0.25, 0.5, 2.0;
  const Eigen::RowVector3d t(0.3, -1.0, 2.5);
  for (const auto& set : landmark_sets()) {
    for (Kernel k : kKernels) {
      INFO(set.name << ", kernel " << kernel_name(k));
      const Eigen::MatrixX3d T = (set.source * A.transpose()).rowwise() + t;
      FitOptions o;
      o.kernel = k;
      const ThinPlateSpline g = fit_tps(set.source, T, o);
      CHECK(g.is_affine(1e-9));
      CHECK(std::abs(g.bending_energy()) <= 1e-12);
      const auto X = random_rows(100, 99, 2.0);  // also far outside the landmarks
      const Eigen::MatrixX3d expected = (X * A.transpose()).rowwise() + t;
      CHECK((g.evaluate(X) - expected).cwiseAbs().maxCoeff() <= 1e-10);
      CHECK((g.jacobian(X.row(3).transpose()) - A).cwiseAbs().maxCoeff() <= 1e-10);
    }
  }
}

TEST_CASE("tps: figure 2 sphere keeps five landmarks fixed and moves the top one exactly",
          "[tps]") {
  const Eigen::MatrixX3d S = sphere_landmarks();
  for (double top : {0.0, 3.0}) {
    for (Kernel k : kKernels) {
      INFO("top to z = " << top << ", kernel " << kernel_name(k));
      Eigen::MatrixX3d T = S;
      T(0, 2) = top;
      const ThinPlateSpline g = fit_tps(S, T, {k});
      for (int i = 0; i < 6; ++i) {
        const Eigen::Vector3d gi = g(S.row(i).transpose());
        CHECK((gi - T.row(i).transpose()).norm() <= 1e-12);
      }
      // The deformation is nonlinear and moves the north pole region the way the top went.
      CHECK_FALSE(g.is_affine(1e-6));
      const double z = g(Eigen::Vector3d(0, 0, 0.5)).z();
      if (top > 1.0)
        CHECK(z > 0.5);
      else
        CHECK(z < 0.5);
    }
  }
}

TEST_CASE("tps: analytic Jacobian matches central finite differences", "[tps]") {
  const auto S = random_rows(80, 21);
  const auto T = warp(S);
  const auto X = random_rows(30, 22, 1.2);
  FitOptions w;
  w.kernel = Kernel::Wendland;
  w.support = 1.0;
  for (const FitOptions& o : {FitOptions{Kernel::Paper}, FitOptions{Kernel::Biharmonic}, w}) {
    INFO("kernel " << kernel_name(o.kernel));
    const ThinPlateSpline g = fit_tps(S, T, o);
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      const Eigen::Vector3d x = X.row(i);
      Eigen::Matrix3d fd;
      const double h = 1e-6;
      for (int d = 0; d < 3; ++d) {
        Eigen::Vector3d e = Eigen::Vector3d::Zero();
        e(d) = h;
        fd.col(d) = (g(x + e) - g(x - e)) / (2 * h);
      }
      CHECK((g.jacobian(x) - fd).cwiseAbs().maxCoeff() <= 1e-6 * (1 + fd.cwiseAbs().maxCoeff()));
    }
    const Eigen::MatrixXd Jb = g.evaluate_jacobians(X);
    const Eigen::Matrix3d J0 = g.jacobian(X.row(0).transpose());
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) CHECK(Jb(0, 3 * r + c) == J0(r, c));
  }
}

TEST_CASE("tps: batch evaluation (threaded) equals one-point evaluation", "[tps]") {
  const auto S = random_rows(300, 31);
  const ThinPlateSpline g = fit_tps(S, warp(S));
  const auto X = random_rows(5000, 32, 1.5);  // large enough to use threads
  const Eigen::MatrixX3d Y = g.evaluate(X);
  for (Eigen::Index i = 0; i < X.rows(); i += 97) {
    CHECK(Y.row(i) == g(X.row(i).transpose()).transpose());
  }
}

TEST_CASE("tps: smoothing with lambda > 0 trades residual for lower bending energy", "[tps]") {
  const auto S = random_rows(100, 41);
  auto T = warp(S);
  T += random_rows(100, 42, 0.02);  // noisy targets
  for (Kernel k : kKernels) {
    INFO("kernel " << kernel_name(k));
    double previous_energy = fit_tps(S, T, {k}).bending_energy();
    double previous_residual = 0.0;
    for (double lambda : {1e-4, 1e-2, 1.0}) {
      FitOptions o{k, lambda};
      const ThinPlateSpline g = fit_tps(S, T, o);
      const double residual = g.landmark_residuals().norm();
      CHECK(g.bending_energy() < previous_energy);
      CHECK(residual > previous_residual);
      previous_energy = g.bending_energy();
      previous_residual = residual;
    }
  }
}

TEST_CASE("tps: normalisation does not change the interpolant (scale invariance)", "[tps]") {
  // Fitting in millimetres and in metres gives the same map up to the unit change.
  const auto S = random_rows(60, 51, 0.1);
  const auto T = warp(S);
  const auto X = random_rows(40, 52, 0.12);
  for (Kernel k : kKernels) {
    const auto gm = fit_tps(S, T, {k});
    const auto gmm = fit_tps(S * 1000.0, T * 1000.0, {k});
    CHECK((gmm.evaluate(X * 1000.0) / 1000.0 - gm.evaluate(X)).cwiseAbs().maxCoeff() <= 1e-10);
    // Bending energy in original units: U and w scale with the units.
    CHECK(gm.bending_energy() > 0.0);
  }
}

TEST_CASE("tps: identical landmark pairs are merged at lambda = 0", "[tps]") {
  Eigen::MatrixX3d S = random_rows(30, 61);
  Eigen::MatrixX3d S2(32, 3);
  S2 << S, S.row(4), S.row(17);
  const Eigen::MatrixX3d T2 = warp(S2);
  const ThinPlateSpline g = fit_tps(S2, T2);
  CHECK(g.centre_count() == 30);
  CHECK(g.landmark_residuals().rows() == 32);
  CHECK(g.landmark_residuals().cwiseAbs().maxCoeff() <= 1e-10);
}

TEST_CASE("tps: bad landmarks are rejected with a message naming the problem", "[tps]") {
  const auto S = random_rows(20, 71);
  const auto T = warp(S);
  auto throws_input = [](const Eigen::MatrixX3d& s, const Eigen::MatrixX3d& t, FitOptions o,
                         const std::string& needle) {
    INFO(needle);
    try {
      (void)fit_tps(s, t, o);
      FAIL("no error");
    } catch (const InputError& e) {
      CHECK_THAT(e.what(), Contains(needle));
    }
  };
  throws_input(S.topRows(3), T.topRows(3), {}, "at least 4");
  throws_input(S, T.topRows(19), {}, "differ in number (20 and 19)");
  Eigen::MatrixX3d flat = S;
  flat.col(2).setConstant(0.3);
  throws_input(flat, T, {}, "coplanar");
  Eigen::MatrixX3d line(5, 3);
  line << 0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4;
  throws_input(line, line, {}, "coplanar");
  Eigen::MatrixX3d nan = S;
  nan(6, 1) = std::numeric_limits<double>::quiet_NaN();
  throws_input(nan, T, {}, "source landmark 7 is not finite");
  Eigen::MatrixX3d inf = T;
  inf(2, 0) = std::numeric_limits<double>::infinity();
  throws_input(S, inf, {}, "target landmark 3 is not finite");
  Eigen::MatrixX3d dup = S;
  dup.row(12) = S.row(4);
  throws_input(dup, T, {}, "source landmarks 5 and 13 are the same point but have different");
  throws_input(S, T, {Kernel::Paper, -1.0}, "lambda");
  throws_input(S, T, {Kernel::Wendland}, "support");
  // With smoothing the duplicate with two targets is a legitimate noisy measurement.
  FitOptions smooth{Kernel::Paper, 1e-3};
  CHECK_NOTHROW(fit_tps(dup, T, smooth));
}

TEST_CASE("tps: nearly coincident landmarks are refused as badly conditioned", "[tps]") {
  auto S = random_rows(20, 81);
  auto T = warp(S);
  S.row(9) = S.row(3) + Eigen::RowVector3d(1e-11, 0, 0);
  T.row(9) = T.row(3) + Eigen::RowVector3d(0.5, 0, 0);  // a huge slope between them
  for (Solver solver : kSolvers) {
    FitOptions o;
    o.solver = solver;
    try {
      (void)fit_tps(S, T, o);
      FAIL("no error");
    } catch (const ComputeError& e) {
      CHECK_THAT(e.what(), Contains("conditioned") || Contains("singular"));
      CHECK_THAT(e.what(), Contains("spline.lambda"));
    }
  }
}
