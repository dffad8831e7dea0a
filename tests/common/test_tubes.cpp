// SPDX-License-Identifier: GPL-3.0-or-later
// common/tubes.h: each segment becomes a closed, outward prism of the asked radius around it.
#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "common/tubes.h"
#include "mesh/exact/measures.h"

using namespace workspan;

TEST_CASE("tubes: closed outward prisms around the segments", "[common]") {
  Eigen::MatrixX3d V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 1, 2, 0, 1, 2, 0;  // the last segment has no length
  Eigen::MatrixX2i E(3, 2);
  E << 0, 1, 1, 2, 2, 3;
  const double r = 0.01;
  const int sides = 6;
  const TriangleMesh t = line_tubes(V, E, r, sides);
  REQUIRE(t.V.rows() == 2 * 2 * sides);  // two segments kept
  REQUIRE(t.F.rows() == 2 * 4 * (sides - 1));
  // Every directed edge once and its reverse once: closed and consistently oriented.
  std::map<std::pair<int, int>, int> directed;
  for (Eigen::Index f = 0; f < t.F.rows(); ++f)
    for (int e = 0; e < 3; ++e) ++directed[{t.F(f, e), t.F(f, (e + 1) % 3)}];
  for (const auto& [edge, count] : directed) {
    CHECK(count == 1);
    CHECK(directed.count({edge.second, edge.first}) == 1);
  }
  // Outward, and the volume of two hexagonal prisms of lengths 1 and 2.
  const double hexagon = 0.5 * sides * r * r * std::sin(2.0 * std::numbers::pi / sides);
  CHECK(volume(t) == Approx(3.0 * hexagon).epsilon(1e-12));  // signed: outward
  // Every vertex lies at the radius from its segment's axis.
  for (Eigen::Index i = 0; i < t.V.rows(); ++i) {
    const Eigen::Vector3d p = t.V.row(i);
    const double off_axis = i < 2 * sides ? std::hypot(p.y(), p.z()) : std::hypot(p.x() - 1, p.z());
    CHECK(off_axis == Approx(r).epsilon(1e-12));
  }
  CHECK(tube_radius(V, E) == Approx(0.0015 * std::sqrt(5.0)).epsilon(1e-12));
  CHECK(tube_radius(V, Eigen::MatrixX2i(0, 2)) == 1e-3);
}
