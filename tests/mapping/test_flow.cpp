// SPDX-License-Identifier: GPL-3.0-or-later
// The flow model (mapping/flow.h): it interpolates the landmarks, its Jacobian is the chain
// rule's, it does not fold on a C-shaped master where the plain spline does, K doubles only
// as far as needed, and what it cannot do (too few steps, crossing paths) is a clear error.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <vector>

#include "common/error.h"
#include "mapping/flow.h"
#include "support/support.h"
#include "tps/spline.h"

using namespace workspan;
using Catch::Matchers::Contains;
using workspan::test::random_points;

namespace {

// A thick C: the part of the solid torus (centre circle of radius R in the xy plane, tube
// radius a) with polar angle phi in [phi0, phi1], a 270 degree horseshoe open towards +x.
// It is not star-shaped: seen from any interior point, its tips hide behind the hollow.
// The slave is a solid cylinder along y. A point of the C at arc fraction s, tube angle th
// and tube radius fraction rho pairs with the cylinder point at the same (s, th, rho): the
// horseshoe is unbent onto the cylinder, turning its cross-sections by up to 135 degrees.
struct Horseshoe {
  double R = 0.3, a = 0.1;  // metres
  double phi0 = std::numbers::pi / 4, phi1 = 7 * std::numbers::pi / 4;
  double b = 0.12, L = 0.4, x0 = -0.3;  // cylinder radius, half-length, axis at x = x0

  Eigen::Vector3d master(double s, double th, double rho) const {
    const double phi = phi0 + s * (phi1 - phi0);
    const Eigen::Vector3d e(std::cos(phi), std::sin(phi), 0.0);
    return R * e + rho * a * (std::cos(th) * e + std::sin(th) * Eigen::Vector3d::UnitZ());
  }
  Eigen::Vector3d slave(double s, double th, double rho) const {
    return {x0 - rho * b * std::cos(th), L * (1 - 2 * s), rho * b * std::sin(th)};
  }
  // Strictly inside the C (by 2 % of the tube radius).
  bool inside(const Eigen::Vector3d& p) const {
    if (std::hypot(std::hypot(p.x(), p.y()) - R, p.z()) >= 0.98 * a) return false;
    double phi = std::atan2(p.y(), p.x());
    if (phi < 0) phi += 2 * std::numbers::pi;
    return phi > phi0 && phi < phi1;
  }
  // 10 rings of 8 on the tube wall and 7 on each end cap: 94 pairs.
  void landmarks(Eigen::MatrixX3d& S, Eigen::MatrixX3d& T) const {
    std::vector<Eigen::Vector3d> s, t;
    const auto add = [&](double u, double th, double rho) {
      s.push_back(master(u, th, rho));
      t.push_back(slave(u, th, rho));
    };
    const double turn = 2 * std::numbers::pi;
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 8; ++j) add(i / 9.0, turn * (j + 0.5 * (i % 2)) / 8, 1.0);
    for (double u : {0.0, 1.0}) {
      add(u, 0.0, 0.0);
      for (int j = 0; j < 6; ++j) add(u, turn * (j + 0.25) / 6, 0.55);
    }
    S.resize(Eigen::Index(s.size()), 3);
    T.resize(Eigen::Index(t.size()), 3);
    for (std::size_t i = 0; i < s.size(); ++i) {
      S.row(Eigen::Index(i)) = s[i].transpose();
      T.row(Eigen::Index(i)) = t[i].transpose();
    }
  }
  // The points of a grid of spacing h (metres), shifted by offset, inside the C.
  Eigen::MatrixX3d grid(double h, double offset) const {
    std::vector<Eigen::Vector3d> g;
    const double ext = R + a;
    for (double x = -ext + offset; x <= ext; x += h)
      for (double y = -ext + offset; y <= ext; y += h)
        for (double z = -a + offset; z <= a; z += h)
          if (inside({x, y, z})) g.emplace_back(x, y, z);
    Eigen::MatrixX3d G(Eigen::Index(g.size()), 3);
    for (std::size_t i = 0; i < g.size(); ++i) G.row(Eigen::Index(i)) = g[i].transpose();
    return G;
  }
};

// Row i of #X by 9 row-major Jacobians as a matrix.
Eigen::Matrix3d jacobian_row(const Eigen::MatrixXd& J, Eigen::Index i) {
  Eigen::Matrix3d M;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M(r, c) = J(i, 3 * r + c);
  return M;
}

// det dg/dx at every row of #X by 9 row-major Jacobians.
Eigen::VectorXd determinants(const Eigen::MatrixXd& J) {
  Eigen::VectorXd d(J.rows());
  for (Eigen::Index i = 0; i < J.rows(); ++i) d(i) = jacobian_row(J, i).determinant();
  return d;
}

// A fold-free, nearly affine map of [-1, 1]^3 (its Jacobian is within 0.03 of A).
Eigen::MatrixX3d nearly_affine(const Eigen::MatrixX3d& S) {
  Eigen::Matrix3d A;
  A << 1.1, 0.1, 0.0, -0.05, 0.9, 0.1, 0.0, 0.05, 1.2;
  Eigen::MatrixX3d T = (S * A.transpose()).rowwise() + Eigen::RowVector3d(0.2, -0.1, 0.05);
  T.col(0) += 0.01 * S.col(1).array().square().matrix();
  T.col(2) += 0.01 * S.col(0).cwiseProduct(S.col(1));
  return T;
}

}  // namespace

TEST_CASE("flow: the composed steps send every master landmark to its slave landmark",
          "[mapping][flow]") {
  const Horseshoe c;
  Eigen::MatrixX3d S, T;
  c.landmarks(S, T);
  const Eigen::MatrixX3d S2 = random_points(40, 7);
  for (Kernel k : {Kernel::Biharmonic, Kernel::Paper}) {
    INFO(kernel_name(k));
    FlowOptions o;
    o.fit.kernel = k;
    FlowReport report;
    const FlowMap f = fit_flow(S, T, c.grid(0.03, 0.0), o, &report);
    CHECK(report.steps > 1);
    CHECK((f.evaluate(S) - T).cwiseAbs().maxCoeff() <= 1e-9);
    for (Eigen::Index i = 0; i < S.rows(); ++i)
      CHECK((f(S.row(i).transpose()) - T.row(i).transpose()).norm() <= 1e-9);

    const Eigen::MatrixX3d T2 = nearly_affine(S2);
    CHECK((fit_flow(S2, T2, S2, o).evaluate(S2) - T2).cwiseAbs().maxCoeff() <= 1e-9);
  }
}

TEST_CASE("flow: the analytic Jacobian equals central differences", "[mapping][flow]") {
  const Horseshoe c;
  Eigen::MatrixX3d S, T;
  c.landmarks(S, T);
  const Eigen::MatrixX3d X = c.grid(0.045, 0.011);
  REQUIRE(X.rows() > 100);
  for (Kernel k : {Kernel::Biharmonic, Kernel::Paper}) {
    INFO(kernel_name(k));
    FlowOptions o;
    o.fit.kernel = k;
    const FlowMap f = fit_flow(S, T, c.grid(0.03, 0.0), o);
    const Eigen::MatrixXd batch = f.evaluate_jacobians(X);
    const double h = 1e-6;  // metres: truncation ~ h^2, rounding ~ 1e-16 / h, both << 1e-6
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      const Eigen::Vector3d x = X.row(i).transpose();
      Eigen::Vector3d y;
      Eigen::Matrix3d J;
      f.evaluate(x, y, J);
      CHECK((y - f(x)).norm() == 0.0);
      CHECK((J - f.jacobian(x)).norm() == 0.0);
      CHECK((J - jacobian_row(batch, i)).norm() == 0.0);
      Eigen::Matrix3d fd;
      for (int d = 0; d < 3; ++d) {
        const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(d);
        fd.col(d) = (f(x + e) - f(x - e)) / (2 * h);
      }
      INFO("point " << x.transpose());
      CHECK((fd - J).norm() <= 1e-6 * J.norm());
    }
  }
}

TEST_CASE("flow: fold-free on a C-shaped master where the plain spline folds", "[mapping][flow]") {
  const Horseshoe c;
  Eigen::MatrixX3d S, T;
  c.landmarks(S, T);
  const Eigen::MatrixX3d check = c.grid(0.02, 0.0);      // ~5000 points
  const Eigen::MatrixX3d other = c.grid(0.011, 0.0037);  // ~32000 points, none of them checked
  REQUIRE(check.rows() > 4000);
  REQUIRE(other.rows() > 30000);
  for (Kernel k : {Kernel::Biharmonic, Kernel::Paper}) {
    INFO(kernel_name(k));
    // Not trivially true: the spline through the same pairs folds inside the C.
    const ThinPlateSpline tps = fit_tps(S, T, FitOptions{k});
    const Eigen::VectorXd tps_det = determinants(tps.evaluate_jacobians(check));
    CHECK((tps_det.array() <= 0.0).count() >= 20);

    FlowOptions o;
    o.fit.kernel = k;
    FlowReport report;
    const FlowMap f = fit_flow(S, T, check, o, &report);
    CHECK(report.max_step_deviation <= o.margin);
    CHECK(determinants(f.evaluate_jacobians(check)).minCoeff() > 0.0);
    CHECK(determinants(f.evaluate_jacobians(other)).minCoeff() > 0.0);
  }
}

TEST_CASE("flow: K doubles from min_steps only as far as the pairs need", "[mapping][flow]") {
  FlowOptions o;
  o.min_steps = 2;

  const Eigen::MatrixX3d S = random_points(60, 11);
  FlowReport easy;
  fit_flow(S, nearly_affine(S), random_points(500, 12), o, &easy);
  CHECK(easy.steps == o.min_steps);
  CHECK(easy.attempts == 1);
  CHECK(easy.max_step_deviation <= o.margin);

  const Horseshoe c;
  Eigen::MatrixX3d CS, CT;
  c.landmarks(CS, CT);
  FlowReport hard;
  const FlowMap f = fit_flow(CS, CT, c.grid(0.03, 0.0), o, &hard);
  CHECK(hard.steps > o.min_steps);
  CHECK(hard.steps == o.min_steps << (hard.attempts - 1));  // 2, 4, 8, ...
  CHECK(int(f.steps().size()) == hard.steps);
  CHECK(hard.max_step_deviation <= o.margin);
  CHECK(hard.worst_step >= 1);
  CHECK(hard.worst_step <= hard.steps);

  // K need not be a power of 2, and max_steps itself is the last K tried (3, then 5, not 6).
  o.min_steps = 3;
  FlowReport three;
  fit_flow(S, nearly_affine(S), random_points(500, 12), o, &three);
  CHECK(three.steps == 3);
  o.max_steps = 5;
  CHECK_THROWS_WITH(fit_flow(CS, CT, c.grid(0.03, 0.0), o), Contains("5 steps are not enough"));
}

TEST_CASE("flow: too small a max_steps is a ComputeError naming the worst check point",
          "[mapping][flow]") {
  const Horseshoe c;
  Eigen::MatrixX3d S, T;
  c.landmarks(S, T);
  FlowOptions o;
  o.min_steps = 1;
  o.max_steps = 2;
  FlowReport report;
  try {
    fit_flow(S, T, c.grid(0.03, 0.0), o, &report);
    FAIL("fit_flow accepted 2 steps on the horseshoe");
  } catch (const ComputeError& e) {
    const std::string m = e.what();
    INFO(m);
    CHECK_THAT(m, Contains("2 steps are not enough"));
    CHECK(
        (m.find("check point ") != std::string::npos || m.find("landmark ") != std::string::npos));
    CHECK_THAT(m, Contains(") m step "));
    CHECK_THAT(m, Contains("|J_k - I|_2 = "));
    CHECK_THAT(m, Contains("raise max_steps"));
    CHECK(m.find('\n') == std::string::npos);
  }
  CHECK(report.steps == 0);  // untouched on failure
}

TEST_CASE("flow: landmark paths that meet are a ComputeError naming both pairs",
          "[mapping][flow]") {
  Eigen::MatrixX3d S = random_points(30, 21);
  Eigen::MatrixX3d T = nearly_affine(S);
  // Pairs 4 and 9 trade places: p_4(t) = p_9(t) at t = 1/2, their common midpoint.
  T.row(3) = S.row(8);
  T.row(8) = S.row(3);
  try {
    fit_flow(S, T, Eigen::MatrixX3d(0, 3));
    FAIL("fit_flow accepted crossing paths");
  } catch (const ComputeError& e) {
    INFO(e.what());
    CHECK_THAT(e.what(), Contains("landmark pairs 4 and 9 meet at t = 0.5"));
  }

  // Two master landmarks sent to one slave landmark.
  T = nearly_affine(S);
  T.row(5) = T.row(6);
  CHECK_THROWS_WITH(fit_flow(S, T, Eigen::MatrixX3d(0, 3)),
                    Contains("landmark pairs 6 and 7 have the same slave landmark"));
}

TEST_CASE("flow: bad options and check points are InputErrors naming the value",
          "[mapping][flow]") {
  const Eigen::MatrixX3d S = random_points(20, 31);
  const Eigen::MatrixX3d T = nearly_affine(S);
  const Eigen::MatrixX3d none(0, 3);
  FlowOptions o;
  o.min_steps = 0;
  CHECK_THROWS_AS(fit_flow(S, T, none, o), InputError);
  o = {};
  o.max_steps = 1;
  CHECK_THROWS_WITH(fit_flow(S, T, none, o), Contains("max_steps = 1"));
  o = {};
  o.margin = 1.0;
  CHECK_THROWS_WITH(fit_flow(S, T, none, o), Contains("margin = 1"));
  Eigen::MatrixX3d check = random_points(5, 32);
  check(2, 1) = std::nan("");
  CHECK_THROWS_WITH(fit_flow(S, T, check), Contains("check point 3"));
  // Bad landmarks are the same InputError as fit_tps's.
  CHECK_THROWS_AS(fit_flow(S.topRows(3), T.topRows(3), none), InputError);
}

TEST_CASE("flow: no steps is the identity", "[mapping][flow]") {
  const FlowMap f;
  const Eigen::Vector3d x(0.1, -0.2, 0.3);
  Eigen::Vector3d y;
  Eigen::Matrix3d J;
  f.evaluate(x, y, J);
  CHECK(y == x);
  CHECK(J == Eigen::Matrix3d::Identity());
  CHECK(f(x) == x);
}
