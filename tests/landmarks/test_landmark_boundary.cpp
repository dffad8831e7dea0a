// SPDX-License-Identifier: GPL-3.0-or-later
// LandmarkBoundary (landmarks.h): a boundary prepared once gives the landmarks and the
// star-shapedness check of the mesh versions, bit for bit, and refuses a centre it was not
// prepared with.
#include <catch2/catch.hpp>

#include "common/error.h"
#include "landmarks/landmarks.h"
#include "mesh/primitives.h"
#include "mesh/query.h"
#include "support/support.h"
#include "support/voxel_shapes.h"

using namespace workspan;

namespace {

void check_same_report(const BoundaryLandmarkReport& a, const BoundaryLandmarkReport& b) {
  CHECK(test::same_bits(a.origin, b.origin));
  CHECK(test::same_bits(a.normalisation.centre, b.normalisation.centre));
  CHECK(test::same_bits(a.normalisation.scale, b.normalisation.scale));
  CHECK(a.origin_method == b.origin_method);
  CHECK(a.inscribed_radius == b.inscribed_radius);
  CHECK(a.misses == b.misses);
  CHECK(a.multiple_crossings == b.multiple_crossings);
}

}  // namespace

TEST_CASE("landmark boundary: prepared once, the same landmarks as the mesh version",
          "[landmarks]") {
  const TriangleMesh master = test::c_shape();
  const TriangleMesh slave = cylinder_mesh(0.05, -0.04, 0.06, 40, 3);
  for (const CentreMethod centre : {CentreMethod::Median, CentreMethod::Deepest}) {
    const LandmarkBoundary m(master, centre, "master boundary");
    const LandmarkBoundary s(slave, centre, "slave boundary");
    CHECK(m.centre() == centre);
    // On the boundaries' own queries (the pipeline's way: their hierarchies mapped, not built).
    const MeshQuery master_query(master), slave_query(slave);
    const LandmarkBoundary mq(master, centre, "master boundary", &master_query);
    const LandmarkBoundary sq(slave, centre, "slave boundary", &slave_query);
    check_same_report(m.report(), mq.report());
    check_same_report(s.report(), sq.report());
    CHECK_THROWS_AS(LandmarkBoundary(master, centre, "master boundary", &slave_query),
                    ComputeError);
    for (const LandmarkMethod method :
         {LandmarkMethod::PaperRays, LandmarkMethod::Fibonacci, LandmarkMethod::AngleMatched}) {
      INFO(centre_method_name(centre) << ", " << landmark_method_name(method));
      LandmarkOptions o;
      o.method = method;
      o.centre = centre;
      o.count = 60;
      const LandmarkPairs a = compute_landmarks(master, slave, o);
      const LandmarkPairs b = compute_landmarks(m, s, o);
      CHECK(test::same_bits(a.master, b.master));
      CHECK(test::same_bits(a.slave, b.slave));
      const LandmarkPairs c = compute_landmarks(mq, sq, o);
      CHECK(test::same_bits(a.master, c.master));
      CHECK(test::same_bits(a.slave, c.slave));
      CHECK(a.source == c.source);
      CHECK(a.source == b.source);
      CHECK(a.report.merged == b.report.merged);
      check_same_report(a.report.master, b.report.master);
      check_same_report(a.report.slave, b.report.slave);
    }
    // The star-shapedness check on the same preparation: the C-shape is not star-shaped.
    const BoundaryStarCheck a = check_star_shaped(master, centre, 300);
    const BoundaryStarCheck b = check_star_shaped(m, 300);
    CHECK_FALSE(b.rays.star_shaped);
    CHECK(a.rays.crossings == b.rays.crossings);
    CHECK(a.rays.multiple == b.rays.multiple);
    check_same_report(a.origin, b.origin);
    check_same_report(m.report(), b.origin);
    CHECK(check_star_shaped(s, 300).rays.star_shaped);
  }
}

TEST_CASE("landmark boundary: errors name the boundary and the centre", "[landmarks]") {
  const TriangleMesh box = box_mesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  TriangleMesh open = box;
  open.F.conservativeResize(box.F.rows() - 1, 3);
  CHECK_THROWS_WITH(LandmarkBoundary(TriangleMesh{}, CentreMethod::Median, "master boundary"),
                    Catch::Matchers::Contains("the master boundary is empty"));
  CHECK_THROWS_AS(LandmarkBoundary(open, CentreMethod::Median, "slave boundary"), InputError);
  const LandmarkBoundary m(box, CentreMethod::Median, "master boundary");
  const LandmarkBoundary s(box, CentreMethod::Median, "slave boundary");
  LandmarkOptions o;
  o.centre = CentreMethod::Deepest;
  CHECK_THROWS_WITH(compute_landmarks(m, s, o),
                    Catch::Matchers::Contains("prepared about its median"));
  o.centre = CentreMethod::Median;
  o.method = LandmarkMethod::Fibonacci;
  o.count = 3;  // fewer than 5 directions: the options fail as in the mesh version
  CHECK_THROWS_AS(check_landmark_options(o), InputError);
  CHECK(test::error_of([&] { compute_landmarks(m, s, o); }) ==
        test::error_of([&] { compute_landmarks(box, box, o); }));
}

TEST_CASE("landmark boundary: a boundary of several solids or with a cavity is no workspace",
          "[landmarks]") {
  const TriangleMesh ball = icosphere_mesh(0.1, 2);
  using test::joined;
  TriangleMesh cavity = icosphere_mesh(0.05, 2);
  cavity.F.col(1).swap(cavity.F.col(2));
  const TriangleMesh speck = joined(ball, icosphere_mesh(1e-4, 1, Eigen::Vector3d(1, 0, 0)));
  const TriangleMesh hollow = joined(ball, cavity);
  // Landmarks were cast on both (the rays of a speck 1 m away missed it or merged).
  CHECK_THROWS_WITH(LandmarkBoundary(speck, CentreMethod::Deepest, "slave boundary 's.off'"),
                    Catch::Matchers::StartsWith("slave boundary 's.off' is 2 separate solids"));
  CHECK_THROWS_WITH(LandmarkBoundary(hollow, CentreMethod::Median, "master boundary"),
                    Catch::Matchers::StartsWith("master boundary is a solid with 1 cavity"));
  CHECK_THROWS_AS(compute_landmarks(ball, speck), InputError);
  CHECK_THROWS_WITH(compute_landmarks(hollow, ball),
                    Catch::Matchers::StartsWith("master boundary is a solid with 1 cavity"));
  CHECK_NOTHROW(compute_landmarks(ball, ball));
}

TEST_CASE("landmark boundary: a check of the boundary given goes for the mesh, not made again",
          "[landmarks]") {
  // The pipeline checks each mesh once (compute_boundary, or build_map on a given slave
  // boundary) and passes the verdict along (Boundary::check): the constructor goes by it.
  const TriangleMesh ball = icosphere_mesh(0.1, 2);
  TriangleMesh two = ball;
  two.V.resize(2 * ball.V.rows(), 3);
  two.V << ball.V, ball.V.rowwise() + Eigen::RowVector3d(1, 0, 0);
  two.F.resize(2 * ball.F.rows(), 3);
  two.F << ball.F, (ball.F.array() + static_cast<int>(ball.V.rows())).matrix();
  const MeshCheck of_two = check_mesh(two), of_ball = check_mesh(ball);
  REQUIRE(of_two.solids == 2);
  CHECK_THROWS_WITH(
      LandmarkBoundary(ball, CentreMethod::Median, "slave boundary", nullptr, &of_two),
      Catch::Matchers::StartsWith("slave boundary is 2 separate solids"));
  CHECK_NOTHROW(LandmarkBoundary(two, CentreMethod::Median, "slave boundary", nullptr, &of_ball));
  // With its own verdict, the same boundary as without one.
  const LandmarkBoundary checked(ball, CentreMethod::Deepest, "b", nullptr, &of_ball);
  check_same_report(checked.report(), LandmarkBoundary(ball, CentreMethod::Deepest).report());
}
