// SPDX-License-Identifier: GPL-3.0-or-later
// MeshQuery::in_frame (mesh/query.h): a query mapped to the frame q = (p - c) ./ s on the
// hierarchy of the original gives the crossings and distances of a query built on the mapped
// vertices, bit for bit; its closest points agree up to ties between faces.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "common/error.h"
#include "mesh/primitives.h"
#include "mesh/query.h"
#include "support/support.h"

using namespace workspan;

TEST_CASE("mesh query in a frame: the answers of a query built on the mapped vertices",
          "[mesh][query]") {
  // An anisotropic scale, so that the mapped hierarchy is not the one a new build would make.
  const TriangleMesh world = ring_sector_mesh(0.05, 0.2, 0.1, 0.3, 4.5, 48);
  const Eigen::Vector3d centre(0.013, -0.071, 0.052), scale(0.41, 0.07, 0.19);
  const TriangleMesh mapped{
      (world.V.rowwise() - centre.transpose()).array().rowwise() / scale.transpose().array(),
      world.F};
  for (const bool closed : {true, false}) {
    INFO("closed " << closed);
    const MeshQueryOptions options{closed, "the mesh"};
    const MeshQuery built(mapped, options);
    const MeshQuery framed = MeshQuery(world, options).in_frame(centre, scale, options);
    CHECK(test::same_bits(framed.mesh().V, mapped.V));
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    std::vector<MeshHit> a, b;
    int decided = 0, hits = 0;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector3d p(u(rng), u(rng), u(rng)), q(u(rng), u(rng), u(rng));
      const bool da = built.segment_hits(p, q, a), db = framed.segment_hits(p, q, b);
      REQUIRE(da == db);
      if (!da) continue;
      ++decided;
      REQUIRE(a.size() == b.size());
      for (std::size_t i = 0; i < a.size(); ++i) {
        CHECK(test::same_bits(a[i].point, b[i].point));
        CHECK(a[i].face == b[i].face);
        ++hits;
      }
      CHECK(built.squared_distance(p) == framed.squared_distance(p));
      // A tie (two faces as near, their shared edge) may give the other face's point.
      CHECK((built.closest_point(p) - framed.closest_point(p)).norm() <= 1e-15);
      if (closed) {
        CHECK(std::abs(built.signed_distance(p)) == std::abs(framed.signed_distance(p)));
      }
    }
    CHECK(decided > 1900);
    CHECK(hits > 500);
  }
  CHECK_THROWS_AS(MeshQuery(world).in_frame(centre, Eigen::Vector3d(1, 0, 1), {}), ComputeError);
}
