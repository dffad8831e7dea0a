// SPDX-License-Identifier: GPL-3.0-or-later
// The inverse of the spline (mapping/inverse.h): exact on affine maps, g(invert(y)) = y on
// fitted non-affine splines, a bounded and clear report where g folds or y is out of reach,
// and non-finite input refused.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>

#include "common/error.h"
#include "mapping/inverse.h"
#include "support/support.h"
#include "tps/spline.h"

using namespace workspan;
using Catch::Matchers::Contains;
using workspan::test::random_points;

namespace {

// A smooth, fold-free bend of the cube [-1, 1]^3 (dg/dx = I + O(0.2) everywhere in it).
Eigen::MatrixX3d bend(const Eigen::MatrixX3d& S) {
  Eigen::MatrixX3d T = S;
  T.col(0) += 0.1 * S.col(1).array().square().matrix();
  T.col(1) += 0.1 * S.col(2).cwiseProduct(S.col(0));
  T.col(2) += 0.1 * S.col(0).array().square().matrix() - 0.05 * S.col(1);
  return T;
}

// g(x) = x + (0, 0, U(|x|)) with the paper kernel U(r) = r^2 ln r^2 and one centre at the
// origin. Along the z axis g_z(z) = z + z^2 ln z^2 has its minimum, about -1.09, at
// z_f ~ -0.82: det dg/dx = dg_z/dz is > 0 above z_f and < 0 below it (g folds there), and
// (0, 0, c) with c < -1.09 has no preimage at all.
ThinPlateSpline folding_spline() {
  SplineParts p;
  p.kernel = Kernel::Paper;
  p.centres = Eigen::MatrixX3d::Zero(1, 3);
  p.weights = Eigen::MatrixX3d::Zero(1, 3);
  p.weights(0, 2) = 1.0;
  p.affine.bottomRows<3>().setIdentity();
  return ThinPlateSpline(p);
}

}  // namespace

TEST_CASE("inverse: an affine map is inverted exactly, in one Newton step", "[mapping][inverse]") {
  const Eigen::MatrixX3d S = random_points(12, 1, 0.1);
  Eigen::Matrix3d A;
  A << 0.5, 0.1, 0.0, -0.2, 0.3, 0.05, 0.0, 0.1, 0.4;
  const Eigen::RowVector3d b(0.01, -0.02, 0.3);
  const Eigen::MatrixX3d T = (S * A.transpose()).rowwise() + b;
  for (Kernel k : {Kernel::Paper, Kernel::Biharmonic}) {
    INFO(kernel_name(k));
    const ThinPlateSpline g = fit_tps(S, T, FitOptions{k});
    REQUIRE(g.is_affine());
    const Eigen::MatrixX3d X = random_points(50, 2, 0.1);
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      const Eigen::Vector3d truth = X.row(i).transpose();
      const Eigen::Vector3d y = A * truth + b.transpose();
      const InverseResult r = invert(g, y, inverse_start(g, y));
      CHECK(r.converged);
      CHECK(r.status == InverseStatus::Converged);
      CHECK(r.iterations <= 2);  // one Newton step, and at most one to clean up rounding
      CHECK((r.x - truth).norm() <= 1e-12);
      CHECK(r.residual <= 1e-12);
      CHECK(r.determinant == Approx(A.determinant()).epsilon(1e-9));
    }
  }
}

TEST_CASE("inverse: g(invert(y)) = y to 1e-10 on a fitted non-affine spline",
          "[mapping][inverse]") {
  const Eigen::MatrixX3d S = random_points(60, 3, 1.0);
  const Eigen::MatrixX3d T = bend(S);
  for (Kernel k : {Kernel::Paper, Kernel::Biharmonic}) {
    INFO(kernel_name(k));
    const ThinPlateSpline g = fit_tps(S, T, FitOptions{k});
    REQUIRE_FALSE(g.is_affine());
    const Eigen::MatrixX3d X = random_points(200, 4, 0.9);
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      REQUIRE(g.jacobian(X.row(i).transpose()).determinant() > 0.0);  // fold-free here
      const Eigen::Vector3d y = g(X.row(i).transpose());
      const InverseResult r = invert(g, y, inverse_start(g, y));
      CHECK(r.converged);
      CHECK(r.iterations <= 10);
      CHECK((g(r.x) - y).norm() <= 1e-10);
      CHECK(r.residual == (g(r.x) - y).norm());
      CHECK((r.x - X.row(i).transpose()).norm() <= 1e-8);  // the one preimage
    }
  }
}

TEST_CASE("inverse: a path continues from each solution and needs few iterations a point",
          "[mapping][inverse]") {
  const Eigen::MatrixX3d S = random_points(60, 5, 1.0);
  const ThinPlateSpline g = fit_tps(S, bend(S), FitOptions{Kernel::Biharmonic});
  // The image of a circle of radius 0.6 in the master's z = 0.2 plane.
  const int n = 400;
  Eigen::MatrixX3d truth(n, 3);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    truth.row(i) << 0.6 * std::cos(a), 0.6 * std::sin(a), 0.2;
  }
  const Eigen::MatrixX3d Y = g.evaluate(truth);
  const InversePath path = invert_path(g, Y, inverse_start(g, Y.row(0).transpose()));
  REQUIRE(path.X.rows() == n);
  REQUIRE(path.points.size() == std::size_t(n));
  CHECK(path.converged == n);
  CHECK(path.folded == 0);
  CHECK(path.max_residual <= 1e-10);
  CHECK(path.max_iterations <= 4);  // each point starts next to its solution
  CHECK((path.X - truth).cwiseAbs().maxCoeff() <= 1e-8);
  CHECK((g.evaluate(path.X) - Y).rowwise().norm().maxCoeff() <= 1e-10);
}

TEST_CASE("inverse: where g folds the solver reports the branch and stops at the fold",
          "[mapping][inverse]") {
  const ThinPlateSpline g = folding_spline();
  const Eigen::Vector3d y(0, 0, -0.5);  // preimages z ~ -0.29 (unfolded) and z ~ -1.27 (folded)

  SECTION("from the unfolded side: the preimage there, det > 0") {
    const InverseResult r = invert(g, y, Eigen::Vector3d(0, 0, 0.2));
    REQUIRE(r.converged);
    CHECK(r.x.z() > -0.4);
    CHECK(r.x.z() < -0.2);
    CHECK(r.determinant > 0.0);
    CHECK((g(r.x) - y).norm() <= 1e-12);
  }
  SECTION("from the folded side: the mirrored preimage, flagged by det <= 0") {
    const InverseResult r = invert(g, y, Eigen::Vector3d(0, 0, -1.6));
    REQUIRE(r.converged);
    CHECK(r.x.z() < -1.1);
    CHECK(r.determinant <= 0.0);
    CHECK((g(r.x) - y).norm() <= 1e-12);
  }
}

TEST_CASE("inverse: an unreachable point is reported as not converged, not a hang",
          "[mapping][inverse]") {
  const ThinPlateSpline g = folding_spline();
  const Eigen::Vector3d y(0, 0, -1.5);  // below the minimum of g_z, about -1.09
  for (const Eigen::Vector3d& x0 :
       {Eigen::Vector3d(0, 0, 0.3), Eigen::Vector3d(0, 0, -2.0), Eigen::Vector3d(0.2, -0.1, 0.5)}) {
    const InverseResult r = invert(g, y, x0);
    CHECK_FALSE(r.converged);
    CHECK(r.status == InverseStatus::Stalled);  // said so before the iterations ran out
    CHECK(r.iterations < InverseOptions{}.max_iterations);
    // It stops at the fold, the point of g's image nearest y: |g - y| = 1.5 - 1.09 there.
    CHECK(r.residual == Approx((g(r.x) - y).norm()));
    CHECK(r.residual > 0.35);
    CHECK(r.residual < 0.45);
    CHECK(std::abs(r.x.z() + 0.82) < 0.05);
    CHECK(std::abs(r.determinant) < 0.1);
  }
  // With one iteration allowed, a point still decreasing says so.
  InverseOptions one;
  one.max_iterations = 1;
  const InverseResult r = invert(g, Eigen::Vector3d(0.3, 0.3, 0.3), Eigen::Vector3d(2, 2, 2), one);
  CHECK(r.status == InverseStatus::MaxIterations);
  CHECK(r.iterations == 1);
  CHECK(std::string(inverse_status_name(r.status)) == "max-iterations");
}

TEST_CASE("inverse: a failed point on a path does not derail the next ones", "[mapping][inverse]") {
  const ThinPlateSpline g = folding_spline();
  Eigen::MatrixX3d Y(5, 3);
  Y << 0, 0, -0.2, 0, 0, -0.3, 0, 0, -1.5, 0, 0, -0.35, 0, 0, -0.4;  // row 2 is unreachable
  const InversePath path = invert_path(g, Y, Eigen::Vector3d(0, 0, 0));
  CHECK(path.converged == 4);
  CHECK_FALSE(path.points[2].converged);
  CHECK(path.max_residual > 0.35);  // the failed row counts
  for (int i : {0, 1, 3, 4}) {
    INFO("row " << i);
    CHECK(path.points[std::size_t(i)].converged);
    CHECK(path.points[std::size_t(i)].determinant > 0.0);  // stayed on the unfolded branch
  }
  CHECK(path.folded == 0);
}

TEST_CASE("inverse: non-finite positions and bad options are refused", "[mapping][inverse]") {
  const ThinPlateSpline g = folding_spline();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(invert(g, Eigen::Vector3d(0, nan, 0), Eigen::Vector3d::Zero()),
                    Contains("slave position") && Contains("not finite"));
  CHECK_THROWS_AS(invert(g, Eigen::Vector3d::Zero(), Eigen::Vector3d(inf, 0, 0)), InputError);
  CHECK_THROWS_WITH(invert(g, Eigen::Vector3d::Zero(), Eigen::Vector3d(inf, 0, 0)),
                    Contains("start"));
  Eigen::MatrixX3d Y = Eigen::MatrixX3d::Zero(4, 3);
  Y(2, 1) = -inf;
  CHECK_THROWS_WITH(invert_path(g, Y, Eigen::Vector3d::Zero()), Contains("row 2"));
  CHECK_THROWS_AS(invert_path(g, Y, Eigen::Vector3d::Zero()), InputError);
  CHECK_THROWS_AS(invert_path(g, Eigen::MatrixX3d::Zero(2, 3), Eigen::Vector3d(0, nan, 0)),
                  InputError);
  InverseOptions o;
  o.tolerance = 0.0;
  CHECK_THROWS_WITH(invert(g, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), o),
                    Contains("tolerance"));
  o = {};
  o.max_iterations = 0;
  CHECK_THROWS_AS(invert(g, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), o), InputError);
  o = {};
  o.max_step_fraction = nan;
  CHECK_THROWS_AS(invert(g, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), o), InputError);
  // An empty path is no error.
  CHECK(invert_path(g, Eigen::MatrixX3d(0, 3), Eigen::Vector3d::Zero()).converged == 0);
}

TEST_CASE("inverse: the start is the landmark whose partner is nearest", "[mapping][inverse]") {
  const Eigen::MatrixX3d S = random_points(20, 7, 1.0);
  const Eigen::MatrixX3d T = bend(S);
  const ThinPlateSpline g = fit_tps(S, T);
  for (Eigen::Index i = 0; i < S.rows(); ++i) {
    const Eigen::Vector3d y = T.row(i).transpose() + Eigen::Vector3d(1e-4, 0, 0);
    CHECK(inverse_start(g, y) == Eigen::Vector3d(S.row(i).transpose()));
  }
  // Without landmarks: the preimage under the affine part.
  const ThinPlateSpline f = folding_spline();
  CHECK(inverse_start(f, Eigen::Vector3d(0.1, 0.2, 0.3)).isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
}
