// SPDX-License-Identifier: GPL-3.0-or-later
// interior_origin (landmarks/ray_cast.h): a preferred origin on the surface is moved inside.
#include <catch2/catch.hpp>
#include <cmath>

#include "landmarks/ray_cast.h"
#include "mesh/primitives.h"

using namespace workspan;

TEST_CASE("interior origin: a preferred point on the surface is moved inside", "[landmarks]") {
  // A hostile sweep: a cube whose vertex median lay on an edge cast its rays from there (exit 0,
  // inscribed radius 0, 74 of 100 rays merged).
  const TriangleMesh box = box_mesh(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1));
  const BoundaryRayCaster caster(box);
  const InteriorOrigin inside = interior_origin(caster, box.V, Eigen::Vector3d(0.2, 0.1, 0.3));
  CHECK_FALSE(inside.moved);
  for (const Eigen::Vector3d& on :
       {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 1, 0.25), Eigen::Vector3d(-1, 0.5, 0.5)}) {
    INFO(on.transpose());
    const InteriorOrigin o = interior_origin(caster, box.V, on);
    CHECK(o.moved);
    CHECK(std::sqrt(caster.squared_distance(o.point)) > 0.5);
  }
}
