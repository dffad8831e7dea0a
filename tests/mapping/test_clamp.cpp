// SPDX-License-Identifier: GPL-3.0-or-later
#include <catch2/catch.hpp>
#include <map>
#include <random>

#include "common/error.h"
#include "mapping/clamp.h"
#include "mesh/check.h"

using namespace workspan;

namespace {

// Axis-aligned box [lo, hi], 12 outward triangles.
TriangleMesh box_mesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    m.V.row(i) << (i & 1 ? hi.x() : lo.x()), (i & 2 ? hi.y() : lo.y()), (i & 4 ? hi.z() : lo.z());
  }
  m.F.resize(12, 3);
  m.F << 0, 2, 1, 1, 2, 3,  // z = lo
      4, 5, 6, 5, 7, 6,     // z = hi
      0, 1, 4, 1, 5, 4,     // y = lo
      2, 6, 3, 3, 6, 7,     // y = hi
      0, 4, 2, 2, 4, 6,     // x = lo
      1, 3, 5, 3, 7, 5;     // x = hi
  return m;
}

// Octahedron subdivided `levels` times and pushed onto the unit sphere.
TriangleMesh sphere_mesh(int levels) {
  std::vector<Eigen::Vector3d> V = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                    {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  std::vector<Eigen::Vector3i> F = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                    {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    const auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      V.push_back((V[a] + V[b]).normalized());
      return mid[key] = static_cast<int>(V.size()) - 1;
    };
    std::vector<Eigen::Vector3i> next;
    for (const auto& f : F) {
      const int ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      next.insert(next.end(), {{f[0], ab, ca}, {ab, f[1], bc}, {ca, bc, f[2]}, {ab, bc, ca}});
    }
    F = next;
  }
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = V[i];
  for (std::size_t i = 0; i < F.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = F[i];
  return m;
}

}  // namespace

TEST_CASE("clamp: inside test and closest point agree with a box's exact geometry",
          "[mapping][clamp]") {
  const Eigen::Vector3d lo(-0.1, -0.2, 0.0), hi(0.2, 0.1, 0.05);
  const BoundaryClamp clamp(box_mesh(lo, hi));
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
      sphere_mesh(4);  // 2048 faces; flat faces sit up to ~4e-3 inside the sphere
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
  TriangleMesh open = box_mesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  open.F.conservativeResize(11, 3);  // drop one triangle: three edges now have one face
  CHECK_THROWS_WITH(BoundaryClamp(open),
                    Catch::Matchers::Contains("not closed") && Catch::Matchers::Contains("edge"));
  CHECK_THROWS_AS(BoundaryClamp(TriangleMesh{}), InputError);
}

TEST_CASE("clamp: a flat, collapsed or inside-out boundary is refused, not clamped wrongly",
          "[mapping][clamp][hardening]") {
  using Catch::Matchers::Contains;
  const TriangleMesh cube = box_mesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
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
