// SPDX-License-Identifier: GPL-3.0-or-later
#include <catch2/catch.hpp>
#include <random>

#include "common/error.h"
#include "mapping/clamp.h"
#include "mesh/check.h"
#include "mesh/primitives.h"

using namespace workspan;

TEST_CASE("clamp: inside test and closest point agree with a box's exact geometry",
          "[mapping][clamp]") {
  const Eigen::Vector3d lo(-0.1, -0.2, 0.0), hi(0.2, 0.1, 0.05);
  const BoundaryClamp clamp(box_mesh(lo, hi, BoxDiagonal::OtherDiagonal));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  int outside = 0;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng) * 0.3);
    const Eigen::Vector3d box_clamped = p.cwiseMax(lo).cwiseMin(hi);
    const double outside_distance = (p - box_clamped).norm();
    const double inside_depth = std::min((p - lo).minCoeff(), (hi - p).minCoeff());
    const double sd = clamp.signed_distance(p);
    if (outside_distance > 0) {
      ++outside;
      CHECK_FALSE(clamp.contains(p));
      CHECK(sd == Approx(outside_distance).margin(1e-12));
      // Outside a box, the closest boundary point is the component-wise clamp.
      CHECK((clamp.clamp(p) - box_clamped).norm() < 1e-12);
    } else {
      CHECK(clamp.contains(p));
      CHECK(sd == Approx(-inside_depth).margin(1e-12));
      CHECK(clamp.clamp(p) == p);  // inside points are left alone
    }
  }
  CHECK(outside > 1000);
}

TEST_CASE("clamp: clamped points of a sphere lie on its surface, radially", "[mapping][clamp]") {
  const TriangleMesh sphere =
      octahedron_sphere_mesh(1.0, 4);  // 2048 faces; flat faces sit up to ~4e-3 inside the sphere
  const BoundaryClamp clamp(sphere);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixX3d P(2000, 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d dir = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    P.row(i) = dir * (i % 2 ? 1.5 : 0.9);  // half outside, half well inside the polyhedron
  }
  Eigen::Index moved = 0;
  const Eigen::MatrixX3d Q = clamp.clamp(P, &moved);
  CHECK(moved == P.rows() / 2);
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    if (i % 2) {
      CHECK(std::abs(clamp.signed_distance(Q.row(i).transpose())) < 1e-12);  // on the surface
      CHECK(Q.row(i).norm() == Approx(1.0).margin(5e-3));
      CHECK(Q.row(i).normalized().dot(P.row(i).normalized()) > 0.999);
    } else {
      CHECK(Q.row(i) == P.row(i));
    }
  }
}

TEST_CASE("clamp: a mesh that is not closed is rejected with the edge named", "[mapping][clamp]") {
  TriangleMesh open =
      box_mesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), BoxDiagonal::OtherDiagonal);
  open.F.conservativeResize(11, 3);  // drop one triangle: three edges now have one face
  CHECK_THROWS_WITH(BoundaryClamp(open),
                    Catch::Matchers::Contains("not closed") && Catch::Matchers::Contains("edge"));
  CHECK_THROWS_AS(BoundaryClamp(TriangleMesh{}), InputError);
}

TEST_CASE("clamp: a flat, collapsed or inside-out boundary is refused, not clamped wrongly",
          "[mapping][clamp][hardening]") {
  using Catch::Matchers::Contains;
  const TriangleMesh cube =
      box_mesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), BoxDiagonal::OtherDiagonal);
  TriangleMesh inverted = cube;
  inverted.F.col(1).swap(inverted.F.col(2));
  CHECK_THROWS_WITH(require_enclosing_boundary(inverted), Contains("inside out"));
  TriangleMesh flat = cube;
  flat.V.col(2).setZero();  // closed and manifold, zero volume
  CHECK_THROWS_WITH(require_enclosing_boundary(flat), Contains("no volume"));
  TriangleMesh collapsed = cube;
  collapsed.V.setConstant(0.5);
  CHECK_THROWS_WITH(require_enclosing_boundary(collapsed), Contains("no volume"));
  // The outward cube itself passes and clamps.
  CHECK_NOTHROW(require_enclosing_boundary(cube));
  const BoundaryClamp ok(cube);
  Eigen::MatrixX3d P(1, 3);
  P << 2.0, 0.5, 0.5;
  CHECK(ok.clamp(P).row(0).isApprox(Eigen::RowVector3d(1.0, 0.5, 0.5)));
}
