// SPDX-License-Identifier: GPL-3.0-or-later
// Landmark pairs (lib/landmarks): normalisation, the ray sets of eq. 10-11 and the Fibonacci
// sphere, the AABB ray caster and its policies, and the three landmark methods.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <tuple>

#include "common/error.h"
#include "landmarks/landmarks.h"
#include "landmarks/normalisation.h"
#include "landmarks/ray_cast.h"
#include "landmarks/ray_sets.h"
#include "mesh/check.h"
#include "mesh/exact/measures.h"
#include "mesh/primitives.h"
#include "support/voxel_shapes.h"

using namespace workspan;
using workspan::test::c_shape;

namespace {

constexpr double kPi = 3.14159265358979323846;

double mesh_size(const TriangleMesh& m) {
  return (m.V.colwise().maxCoeff() - m.V.colwise().minCoeff()).norm();
}

// Largest distance from a row of P to the surface of `mesh` (boundary's own AABB closest
// points, independent of the landmark caster).
double max_distance_to(const TriangleMesh& mesh, const Eigen::MatrixX3d& P) {
  return (closest_points(mesh, P) - P).rowwise().norm().maxCoeff();
}

// Ray j repeats when an earlier ray lies within `tol`: counted pair by pair.
int brute_force_repeats(const Eigen::MatrixX3d& D, double tol) {
  int repeats = 0;
  for (Eigen::Index j = 0; j < D.rows(); ++j) {
    for (Eigen::Index i = 0; i < j; ++i) {
      if (angle_between(D.row(i), D.row(j)) <= tol) {
        ++repeats;
        break;
      }
    }
  }
  return repeats;
}

double brute_force_min_separation(const Eigen::MatrixX3d& D) {
  double best = 10.0;
  for (Eigen::Index j = 0; j < D.rows(); ++j)
    for (Eigen::Index i = 0; i < j; ++i) best = std::min(best, angle_between(D.row(i), D.row(j)));
  return best;
}

LandmarkOptions with_method(LandmarkMethod m) {
  LandmarkOptions o;
  o.method = m;
  return o;
}

}  // namespace

TEST_CASE(
    "landmarks: normalisation maps the extent to 1 and the median to the origin, and "
    "inverts exactly",
    "[landmarks]") {
  const TriangleMesh b = box_mesh({1, 2, 3}, {3, 6, 4});
  const Normalisation n = normalisation(b, CentreMethod::Median);
  CHECK(n.scale.isApprox(Eigen::Vector3d(2, 4, 1)));
  CHECK(n.centre.isApprox(Eigen::Vector3d(2, 4, 3.5)));
  const Eigen::MatrixX3d q = to_normalised(n, b.V);
  CHECK((q.colwise().maxCoeff() - q.colwise().minCoeff()).isApprox(Eigen::RowVector3d::Ones()));
  CHECK((from_normalised(n, q) - b.V).cwiseAbs().maxCoeff() < 1e-14);

  // The volume centroid of a C differs from its vertex median, and is recorded as such.
  const TriangleMesh c = c_shape();
  const Normalisation nc = normalisation(c, CentreMethod::VolumeCentroid);
  CHECK(nc.method == CentreMethod::VolumeCentroid);
  CHECK_FALSE(nc.centre.isApprox(normalisation(c, CentreMethod::Median).centre));
  // Centroid of the voxel C: 16 voxels (6 wall + 2 * 5 arm) per layer; x mean by hand.
  CHECK(nc.centre.x() == Approx(0.1 * (6 * 0.5 + 10 * 3.5) / 16.0));
  CHECK(nc.centre.z() == Approx(0.3));

  TriangleMesh flat = b;
  flat.V.col(2).setConstant(1.0);
  CHECK_THROWS_AS(normalisation(flat, CentreMethod::Median), InputError);
}

TEST_CASE(
    "landmarks: paper rays with d = 10 are 100 unit rays and the reported repeats "
    "match a direct count",
    "[landmarks]") {
  for (const auto& [ct, cp] : std::vector<std::pair<double, double>>{
           {0.1, 0.2}, {0.0, 0.0}, {0.0, 0.3}, {kPi / 10, 0.0}, {0.37, 1.1}}) {
    INFO("c_theta " << ct << " c_phi " << cp);
    PaperRayOptions o;
    o.c_theta = ct;
    o.c_phi = cp;
    const Eigen::MatrixX3d D = paper_ray_directions(o);
    REQUIRE(D.rows() == 100);
    CHECK((D.rowwise().norm().array() - 1.0).abs().maxCoeff() < 1e-15);
    const RaySetStatistics s = ray_set_statistics(D);
    CHECK(s.rays == 100);
    CHECK(s.repeats == brute_force_repeats(D, kRepeatTolerance));
    CHECK(s.min_separation == Approx(brute_force_min_separation(D)).margin(1e-15));
    const RaySetStatistics coarse = ray_set_statistics(D, 0.05);
    CHECK(coarse.repeats == brute_force_repeats(D, 0.05));
  }
  // c_theta = 0: theta = 2 pi is the north pole for all 10 phi (9 repeats), theta = pi the
  // south pole (9), and theta_k, theta_(10-k) with phi + pi repeat each other (4 * 10).
  PaperRayOptions zero;
  zero.c_theta = 0.0;
  zero.c_phi = 0.0;
  CHECK(ray_set_statistics(paper_ray_directions(zero)).repeats == 58);
  // The defaults repeat no direction, but their closest rays huddle near the poles.
  const RaySetStatistics def = ray_set_statistics(paper_ray_directions());
  CHECK(def.repeats == 0);
  CHECK(def.min_separation < 0.07);

  PaperRayOptions bad;
  bad.d = 1;
  CHECK_THROWS_AS(paper_ray_directions(bad), InputError);
}

TEST_CASE("landmarks: the constants of eq. 11 are angles within one turn", "[landmarks]") {
  // Any finite c was taken: c_theta = 1e308 swallowed 2 pi k / d and cast 10 directions 10
  // times each (90 repeats of 100 rays), reported as repeats only.
  for (const auto& [ct, cp, name] : std::vector<std::tuple<double, double, std::string>>{
           {1e308, 0.2, "landmarks.c_theta 1e+308 is not an angle within one turn"},
           {0.1, -1e17, "landmarks.c_phi -1e+17 is not an angle within one turn"},
           {2.0 * kPi, 0.2, "landmarks.c_theta 6.283185307179586 is not an angle within one turn"},
           {0.1, -7.0, "landmarks.c_phi -7 is not an angle within one turn"}}) {
    INFO("c_theta " << ct << " c_phi " << cp);
    PaperRayOptions o;
    o.c_theta = ct;
    o.c_phi = cp;
    CHECK_THROWS_WITH(
        paper_ray_directions(o),
        Catch::StartsWith(name) && Catch::Contains("between -2 pi and 2 pi exclusive"));
  }
  // Within a turn, either way, the grid is eq. 11's; a full turn less gives the same rays.
  for (const auto& [ct, cp] :
       std::vector<std::pair<double, double>>{{-0.1, 0.2}, {6.2, -6.2}, {0.1, 0.2 - 2.0 * kPi}}) {
    INFO("c_theta " << ct << " c_phi " << cp);
    PaperRayOptions o;
    o.c_theta = ct;
    o.c_phi = cp;
    CHECK(ray_set_statistics(paper_ray_directions(o)).rays == 100);
  }
  PaperRayOptions turned;
  turned.c_phi = 0.2 - 2.0 * kPi;
  CHECK((paper_ray_directions(turned) - paper_ray_directions()).cwiseAbs().maxCoeff() < 1e-14);
}

TEST_CASE("landmarks: fibonacci directions are unit, repeat nothing and are well separated",
          "[landmarks]") {
  for (int n : {5, 100, 1000, 5000}) {
    INFO("N " << n);
    const Eigen::MatrixX3d D = fibonacci_directions(n);
    REQUIRE(D.rows() == n);
    CHECK((D.rowwise().norm().array() - 1.0).abs().maxCoeff() < 1e-14);
    const RaySetStatistics s = ray_set_statistics(D, 1e-3);
    CHECK(s.repeats == 0);
    // Quasi-uniform: the closest pair is a fair fraction of the mean spacing sqrt(4 pi / N).
    CHECK(s.min_separation > 0.5 * std::sqrt(4 * kPi / n));
    if (n <= 1000) CHECK(s.min_separation == Approx(brute_force_min_separation(D)));
  }
  CHECK_THROWS_AS(fibonacci_directions(4), InputError);
}

TEST_CASE(
    "landmarks: the caster finds the outermost crossing, counts crossings and reports "
    "misses",
    "[landmarks]") {
  const TriangleMesh c = c_shape(1.0);  // x in [0, 6], y in [0, 2], z in [0, 6]
  const BoundaryRayCaster caster(c);
  // From inside the left wall, along +x at the height of the top arm: crossings at x = 6 only
  // (inside the arm all the way); along +x at mid height: leaves the wall at x = 1.
  const RayHit arm = caster.cast({0.5, 1.01, 5.5}, {1, 0, 0}, 10.0);
  CHECK(arm.hit);
  CHECK(arm.crossings == 1);
  CHECK(arm.point.x() == Approx(6.0));
  // From inside the bottom arm straight up: leaves it, enters the top arm, leaves it.
  const RayHit up = caster.cast({3.5, 1.01, 0.5}, {0, 0, 1}, 10.0);
  CHECK(up.crossings == 3);
  CHECK(up.point.z() == Approx(6.0));
  // A segment too short to reach the boundary is a miss.
  CHECK_FALSE(caster.cast({3.5, 1.01, 0.5}, {0, 0, 1}, 0.1).hit);
  CHECK(caster.contains({0.5, 1.01, 3.0}));
  CHECK_FALSE(caster.contains({3.0, 1.01, 3.0}));  // the hollow
  CHECK_FALSE(caster.contains({9.0, 9.0, 9.0}));
}

TEST_CASE(
    "landmarks: on concentric spheres of radii 1 and 2 every pair is radial and the "
    "slave point is twice the master point",
    "[landmarks]") {
  const TriangleMesh inner = icosphere_mesh(1.0, 3);
  const TriangleMesh outer = icosphere_mesh(2.0, 3);
  for (LandmarkMethod m :
       {LandmarkMethod::PaperRays, LandmarkMethod::Fibonacci, LandmarkMethod::AngleMatched}) {
    INFO(landmark_method_name(m));
    const LandmarkPairs p = compute_landmarks(inner, outer, with_method(m));
    REQUIRE(p.master.rows() >= 50);
    REQUIRE(p.slave.rows() == p.master.rows());
    CHECK((p.slave - 2.0 * p.master).cwiseAbs().maxCoeff() < 1e-12);
    for (Eigen::Index i = 0; i < p.master.rows(); ++i) {
      // Radial: the master point is parallel to the slave point, seen from the centre.
      CHECK(p.master.row(i).cross(p.slave.row(i)).norm() < 1e-12);
    }
    CHECK(max_distance_to(inner, p.master) < 1e-9 * mesh_size(inner));
    CHECK(max_distance_to(outer, p.slave) < 1e-9 * mesh_size(outer));
    CHECK_FALSE(p.report.master.origin_moved);
    CHECK(p.report.master.misses.empty());
    CHECK(p.report.master.multiple_crossings.empty());
    if (m != LandmarkMethod::AngleMatched) {
      CHECK(p.report.rays == 100);
      CHECK(p.master.rows() == 100 - p.report.merged);
    }
  }
}

TEST_CASE(
    "landmarks: paper rays with repeated directions merge the coincident landmarks "
    "and say how many",
    "[landmarks]") {
  LandmarkOptions o;
  o.paper.c_theta = 0.0;
  o.paper.c_phi = 0.0;
  const LandmarkPairs p = compute_landmarks(icosphere_mesh(1.0, 3), icosphere_mesh(2.0, 3), o);
  CHECK(p.report.ray_set.repeats == 58);
  CHECK(p.report.merged == 58);
  CHECK(p.master.rows() == 42);
  // The spline can be fitted: no two master landmarks coincide.
  CHECK(std::isfinite(landmark_bending_energy(p.master, p.slave)));
}

TEST_CASE("landmarks: every landmark lies on its boundary (box -> cylinder, every method)",
          "[landmarks]") {
  const TriangleMesh master = box_mesh({0.1, -0.2, 0.0}, {0.5, 0.1, 0.2});
  const TriangleMesh slave = cylinder_mesh(0.05, 0.0, 0.09, 48, 8);
  for (LandmarkMethod m :
       {LandmarkMethod::PaperRays, LandmarkMethod::Fibonacci, LandmarkMethod::AngleMatched}) {
    INFO(landmark_method_name(m));
    const LandmarkPairs p = compute_landmarks(master, slave, with_method(m));
    // Angle-matched pairs are vertices: a box has 8, so at most 8 pairs.
    CHECK(p.master.rows() >= (m == LandmarkMethod::AngleMatched ? 5 : 20));
    CHECK(max_distance_to(master, p.master) < 1e-9 * mesh_size(master));
    CHECK(max_distance_to(slave, p.slave) < 1e-9 * mesh_size(slave));
  }
}

TEST_CASE(
    "landmarks: angle-matched pairs have lower bending energy than paper-rays pairs "
    "(ellipsoid -> cylinder)",
    "[landmarks]") {
  // Non-trivial boundaries: an ellipsoid (a stretched, shifted icosphere) as the master,
  // a cylinder as the slave, so the map between them must bend.
  TriangleMesh master = icosphere_mesh(1.0, 3);
  master.V = (master.V * Eigen::Vector3d(0.2, 0.12, 0.08).asDiagonal()).rowwise() +
             Eigen::RowVector3d(0.3, 0.0, 0.1);
  const TriangleMesh slave = cylinder_mesh(0.06, 0.0, 0.1, 40, 6);
  const LandmarkPairs paper = compute_landmarks(master, slave, {});
  const LandmarkPairs angle =
      compute_landmarks(master, slave, with_method(LandmarkMethod::AngleMatched));
  const double e_paper = landmark_bending_energy(paper.master, paper.slave);
  const double e_angle = landmark_bending_energy(angle.master, angle.slave);
  INFO("paper-rays " << e_paper << " with " << paper.master.rows() << " pairs; angle-matched "
                     << e_angle << " with " << angle.master.rows() << " pairs");
  CHECK(e_angle < e_paper);
  // The reported energies: one per sweep, never rising, the last one the final pairs'.
  const auto& e = angle.report.energies;
  REQUIRE(e.size() >= 2);
  for (std::size_t i = 1; i < e.size(); ++i) CHECK(e[i] <= e[i - 1]);
  CHECK(e.back() == Approx(e_angle).epsilon(1e-9));
  CHECK(angle.report.dropped <= 0.2 * (angle.master.rows() + angle.report.dropped));
}

TEST_CASE(
    "landmarks: a C-shaped boundary whose median lies outside it still yields valid "
    "landmarks",
    "[landmarks]") {
  const TriangleMesh c = c_shape();
  const Normalisation n = normalisation(c, CentreMethod::Median);
  // The precondition of the test: the median is in the hollow.
  REQUIRE_FALSE(inside(c, n.centre.transpose())[0]);
  const TriangleMesh slave = cylinder_mesh(0.05, 0.0, 0.1, 48, 8);
  for (LandmarkMethod m :
       {LandmarkMethod::PaperRays, LandmarkMethod::Fibonacci, LandmarkMethod::AngleMatched}) {
    INFO(landmark_method_name(m));
    const LandmarkPairs p = compute_landmarks(c, slave, with_method(m));
    CHECK(p.report.master.origin_moved);
    CHECK_FALSE(p.report.slave.origin_moved);
    CHECK(inside(c, p.report.master.origin.transpose())[0]);
    // Every ray from the interior origin leaves the C (angle-matched seeds may find no
    // vertex within max_angle on a coarse boundary; that is reported, not a failure).
    if (m != LandmarkMethod::AngleMatched) CHECK(p.report.master.misses.empty());
    CHECK(p.master.rows() >= 20);
    CHECK(max_distance_to(c, p.master) < 1e-9 * mesh_size(c));
    CHECK(max_distance_to(slave, p.slave) < 1e-9 * mesh_size(slave));
    CHECK(std::isfinite(landmark_bending_energy(p.master, p.slave)));
    if (m == LandmarkMethod::PaperRays) {
      // Rays from the moved origin along the arms leave, re-enter and leave the C.
      CHECK_FALSE(p.report.master.multiple_crossings.empty());
    }
  }
}

TEST_CASE("landmarks: bad boundaries and options are clear errors", "[landmarks]") {
  const TriangleMesh sphere = icosphere_mesh(1.0, 2);
  TriangleMesh open = sphere;
  open.F.conservativeResize(open.F.rows() - 1, 3);
  CHECK_THROWS_AS(compute_landmarks(open, sphere), InputError);
  CHECK_THROWS_AS(compute_landmarks(sphere, TriangleMesh{}), InputError);
  LandmarkOptions d1;
  d1.paper.d = 1;
  CHECK_THROWS_AS(compute_landmarks(sphere, sphere, d1), InputError);
  LandmarkOptions n4 = with_method(LandmarkMethod::Fibonacci);
  n4.count = 4;
  CHECK_THROWS_AS(compute_landmarks(sphere, sphere, n4), InputError);
  // d = 2 casts 4 rays: fewer pairs than the spline needs.
  LandmarkOptions d2;
  d2.paper.d = 2;
  CHECK_THROWS_AS(compute_landmarks(sphere, sphere, d2), ComputeError);
  // A closed, outward tetrahedron 1e-12 m thick: a workspace of no volume, refused as map
  // --slave-boundary refuses it (it was accepted, rays and all).
  TriangleMesh flat;
  flat.V.resize(4, 3);
  flat.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0.3, 0.3, 1e-12;
  flat.F.resize(4, 3);
  flat.F << 0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3;
  REQUIRE(check_mesh(flat).ok());
  CHECK_THROWS_WITH(compute_landmarks(flat, sphere), Catch::Contains("encloses no volume"));
  CHECK_THROWS_WITH(compute_landmarks(sphere, flat), Catch::Contains("slave boundary"));
}
