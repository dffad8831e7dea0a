// SPDX-License-Identifier: GPL-3.0-or-later
// The deepest point of a boundary (CentreMethod::Deepest, deepest_point) and the
// star-shapedness check (check_star_shaped): centres known by hand, the depth properties on
// every test shape, and the star check on convex and C-shaped boundaries.
#include <catch2/catch.hpp>

#include <cmath>

#include "boundary/boundary.h"
#include "common/error.h"
#include "landmarks/landmarks.h"
#include "landmarks/normalisation.h"
#include "landmarks/ray_cast.h"
#include "landmarks/ray_sets.h"
#include "mesh/exact/measures.h"
#include "mesh/primitives.h"
#include "support/shapes.h"
#include "support/voxel_shapes.h"

using namespace workspan;
using workspan::test::c_shape;

namespace {

// The unit cube [0, 1]^3 with its corner (1, 1, 1) cut off by the plane x + y + z = 2.2,
// stretched to `scale` and moved to `lo`. The cut leaves every extent at 1 (the corners
// (1, 0, 0), (0, 1, 0), (0, 0, 1) stay), so the normalised boundary is the cut cube itself.
// Its largest inscribed ball touches x = 0, y = 0, z = 0 and the cut: centre (a, a, a) with
// a = (2.2 - 3 a) / sqrt(3), i.e. a = 2.2 / (3 + sqrt(3)) ~ 0.465 (the faces x = 1 etc. are
// 0.535 away).
constexpr double kCut = 2.2;
const double kCutCentre = kCut / (3.0 + std::sqrt(3.0));

TriangleMesh cut_cube(const Eigen::Vector3d& lo = Eigen::Vector3d::Zero(),
                      const Eigen::Vector3d& scale = Eigen::Vector3d::Ones()) {
  Eigen::MatrixX3d P(10, 3);
  P << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 0, 1, 0, 1, 0, 1, 1, 1, 1, kCut - 2, 1, kCut - 2,
      1, kCut - 2, 1, 1;
  TriangleMesh m = convex_hull(P);
  m.V = (m.V.array().rowwise() * scale.transpose().array()).matrix().rowwise() + lo.transpose();
  return m;
}

// A thin wedge: the triangle (0, 0), (0.3, 0), (0, 0.02) in x-y (a 4 degree tip at x = 0.3),
// extruded 0.1 along z.
TriangleMesh thin_wedge() {
  Eigen::MatrixX3d P(6, 3);
  P << 0, 0, 0, 0.3, 0, 0, 0, 0.02, 0, 0, 0, 0.1, 0.3, 0, 0.1, 0, 0.02, 0.1;
  return convex_hull(P);
}

double distance_to(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  return (closest_points(mesh, p.transpose()).row(0).transpose() - p).norm();
}

TriangleMesh normalised_mesh(const TriangleMesh& m, CentreMethod c) {
  return TriangleMesh{to_normalised(normalisation(m, c), m.V), m.F};
}

// Named boundaries for the properties: convex and not.
std::vector<std::pair<std::string, TriangleMesh>> shapes() {
  std::vector<std::pair<std::string, TriangleMesh>> out;
  for (TestShape s : test_shapes()) out.emplace_back(shape_name(s), shape_mesh(s, 64));
  out.emplace_back("voxel C", c_shape());
  out.emplace_back("cut cube", cut_cube({0.1, -0.2, 0.3}, {0.3, 0.2, 0.15}));
  out.emplace_back("thin wedge", thin_wedge());
  out.emplace_back("icosphere", icosphere_mesh(0.1, 3, {0.2, 0.1, -0.3}));
  return out;
}

// Whether the segment origin + t u, t in [0, length], leaves and re-enters the solid,
// sampled every `step` (independent of the ray caster: inside() per sample).
int sampled_exits(const TriangleMesh& mesh, const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                  double length, double step) {
  const auto n = static_cast<Eigen::Index>(std::ceil(length / step)) + 1;
  Eigen::MatrixX3d P(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    P.row(i) = (origin + std::min(length, static_cast<double>(i) * step) * u).transpose();
  }
  const std::vector<bool> in = inside(mesh, P);
  int exits = 0;
  for (std::size_t i = 1; i < in.size(); ++i) {
    if (in[i - 1] && !in[i]) ++exits;
  }
  return exits;
}

}  // namespace

TEST_CASE("deepest: the deepest point of an axis-aligned box is its centre", "[landmarks]") {
  const Eigen::Vector3d lo(0.1, -0.2, 0.0), hi(0.5, 0.1, 0.2);
  const TriangleMesh b = box_mesh(lo, hi);
  const Normalisation n = normalisation(b, CentreMethod::Deepest);
  CHECK(n.method == CentreMethod::Deepest);
  CHECK(n.scale.isApprox(hi - lo));
  CHECK((n.centre - 0.5 * (lo + hi)).cwiseAbs().maxCoeff() < 1e-9 * (hi - lo).maxCoeff());
  // In the normalised frame the box is the unit cube: the inscribed radius is 1/2.
  const DeepestPoint d = deepest_point(BoundaryRayCaster(normalised_mesh(b, CentreMethod::Median)));
  CHECK(d.point.cwiseAbs().maxCoeff() < 1e-9);
  CHECK(d.radius == Approx(0.5).epsilon(1e-12));
}

TEST_CASE("deepest: the deepest point of a sphere mesh is its centre", "[landmarks]") {
  const Eigen::Vector3d c(0.2, 0.1, -0.3);
  const TriangleMesh s = icosphere_mesh(0.1, 3, c);
  CHECK((normalisation(s, CentreMethod::Deepest).centre - c).cwiseAbs().maxCoeff() < 1e-10);
  const TriangleMesh uv = shape_mesh(TestShape::Sphere, 64);
  CHECK(normalisation(uv, CentreMethod::Deepest).centre.cwiseAbs().maxCoeff() < 1e-10);
}

TEST_CASE(
    "deepest: on a box with a corner cut off the deepest point is the Chebyshev centre "
    "computed by hand",
    "[landmarks]") {
  const DeepestPoint unit = deepest_point(BoundaryRayCaster(cut_cube()));
  CHECK((unit.point - Eigen::Vector3d::Constant(kCutCentre)).cwiseAbs().maxCoeff() < 1e-9);
  CHECK(unit.radius == Approx(kCutCentre).epsilon(1e-12));
  // Stretched and moved: the normalisation undoes the stretch, the centre maps back.
  const Eigen::Vector3d lo(0.1, -0.2, 0.3), scale(0.3, 0.2, 0.15);
  const TriangleMesh m = cut_cube(lo, scale);
  const Normalisation n = normalisation(m, CentreMethod::Deepest);
  const Eigen::Vector3d expected = lo + kCutCentre * scale;
  CHECK((n.centre - expected).cwiseAbs().maxCoeff() < 1e-9 * scale.maxCoeff());
  // Off-centre: neither the median nor the centroid is the deepest point.
  CHECK((normalisation(m, CentreMethod::Median).centre - expected).norm() > 1e-3);
  CHECK((normalisation(m, CentreMethod::VolumeCentroid).centre - expected).norm() > 1e-3);
}

TEST_CASE(
    "deepest: on every test shape the deepest point is inside, its distance to the surface "
    "is the reported radius, and no grid point is deeper",
    "[landmarks]") {
  for (const auto& [name, mesh] : shapes()) {
    INFO(name);
    const TriangleMesh q = normalised_mesh(mesh, CentreMethod::Median);
    const BoundaryRayCaster caster(q);
    const DeepestPoint d = deepest_point(caster);
    CHECK(inside(q, d.point.transpose())[0]);
    CHECK(d.radius > 0.0);
    CHECK(distance_to(q, d.point) == Approx(d.radius).epsilon(1e-12));
    // A fine grid over the bounding box: no inside point is deeper.
    const int g = 28;
    const Eigen::Vector3d lo = q.V.colwise().minCoeff(), hi = q.V.colwise().maxCoeff();
    Eigen::MatrixX3d P(g * g * g, 3);
    for (int i = 0; i < g; ++i)
      for (int j = 0; j < g; ++j)
        for (int k = 0; k < g; ++k)
          P.row((i * g + j) * g + k) =
              (lo + Eigen::Vector3d(i + 0.37, j + 0.61, k + 0.23).cwiseProduct(hi - lo) / g)
                  .transpose();
    const std::vector<bool> in = inside(q, P);
    const Eigen::VectorXd depth = (closest_points(q, P) - P).rowwise().norm();
    double deepest_grid = 0.0;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      if (in[static_cast<std::size_t>(i)]) deepest_grid = std::max(deepest_grid, depth(i));
    }
    CHECK(deepest_grid <= d.radius + 1e-12);
    // Deterministic: the same bits again.
    const DeepestPoint again = deepest_point(caster);
    CHECK(again.point == d.point);
    CHECK(again.radius == d.radius);
  }
}

TEST_CASE(
    "deepest: the landmark report records the deepest origin and its inscribed radius; "
    "on a thin wedge and a C the origin is inside and never moved",
    "[landmarks]") {
  const TriangleMesh slave = cylinder_mesh(0.05, 0.0, 0.1, 48, 8);
  for (const auto& [name, master] : shapes()) {
    INFO(name);
    LandmarkOptions o;
    o.method = LandmarkMethod::Fibonacci;
    o.centre = CentreMethod::Deepest;
    const LandmarkPairs p = compute_landmarks(master, slave, o);
    const BoundaryLandmarkReport& r = p.report.master;
    CHECK(r.origin_method == OriginMethod::Deepest);
    CHECK_FALSE(r.origin_moved);
    CHECK(inside(master, r.origin.transpose())[0]);
    CHECK((r.origin - normalisation(master, CentreMethod::Deepest).centre).norm() < 1e-12);
    CHECK(r.inscribed_radius > 0.0);
    CHECK(r.inscribed_radius == Approx(distance_to(master, r.origin)).epsilon(1e-12));
    CHECK(p.report.slave.origin_method == OriginMethod::Deepest);
    CHECK(p.report.slave.inscribed_radius == Approx(0.05).epsilon(0.02));
    CHECK(r.misses.empty());
  }
  // The median's clearance is reported too; on the C its origin moved to the grid.
  const LandmarkPairs median = compute_landmarks(c_shape(), slave, {});
  CHECK(median.report.master.origin_method == OriginMethod::InteriorGrid);
  CHECK(median.report.master.inscribed_radius ==
        Approx(distance_to(c_shape(), median.report.master.origin)).epsilon(1e-12));
  CHECK(median.report.slave.origin_method == OriginMethod::Median);
}

TEST_CASE("deepest: centre names round-trip and a bad name is an error naming it", "[landmarks]") {
  for (CentreMethod m : {CentreMethod::Median, CentreMethod::VolumeCentroid, CentreMethod::Deepest})
    CHECK(parse_centre_method(centre_method_name(m)) == m);
  CHECK(centre_method_name(CentreMethod::Deepest) == "deepest");
  CHECK_THROWS_WITH(parse_centre_method("deep"),
                    Catch::Matchers::Contains("'deep'") && Catch::Matchers::Contains("deepest"));
  const BoundaryRayCaster caster(icosphere_mesh(1.0, 1));
  DeepestPointOptions bad;
  bad.grid = 1;
  CHECK_THROWS_AS(deepest_point(caster, bad), InputError);
}

TEST_CASE(
    "star check: a convex boundary is star-shaped from every interior origin, rays through "
    "its edges and corners included",
    "[landmarks]") {
  // From the cube's centre some rays leave through an edge or a corner, where several
  // triangles report the same crossing: they must count once.
  const TriangleMesh cube = box_mesh({-1, -1, -1}, {1, 1, 1});
  Eigen::MatrixX3d D(5, 3);
  D << 1, 0, 0, 1, 1, 0, 1, 1, 1, -1, 1, -1, 0, -1, 1;
  D.rowwise().normalize();
  const StarShapedCheck c =
      check_star_shaped(BoundaryRayCaster(cube), Eigen::Vector3d::Zero(), D, 10.0);
  CHECK(c.star_shaped);
  CHECK(c.crossings == std::vector<int>(5, 1));

  const Eigen::MatrixX3d F = fibonacci_directions(1000);
  for (const auto& [name, mesh] : std::vector<std::pair<std::string, TriangleMesh>>{
           {"cut cube", cut_cube({0.1, -0.2, 0.3}, {0.3, 0.2, 0.15})},
           {"icosphere", icosphere_mesh(0.1, 3)},
           {"cylinder", shape_mesh(TestShape::Cylinder, 64)},
           {"hull of the C", convex_hull(shape_mesh(TestShape::CShape, 64).V)}}) {
    INFO(name);
    const BoundaryRayCaster caster(mesh);
    const double length = 2.0 * (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
    // Origins: interior points spread over the solid, some near its wall.
    const Eigen::Vector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
    int tried = 0;
    for (int i = 1; i < 6; ++i) {
      const Eigen::Vector3d p =
          lo + Eigen::Vector3d(i / 6.0, std::fmod(i * 0.618, 1.0), std::fmod(i * 0.414, 1.0))
                   .cwiseProduct(hi - lo);
      if (!caster.contains(p)) continue;
      ++tried;
      const StarShapedCheck s = check_star_shaped(caster, p, F, length);
      CHECK(s.star_shaped);
      CHECK(s.multiple.empty());
      CHECK(s.misses.empty());
    }
    CHECK(tried >= 2);
    for (CentreMethod m : {CentreMethod::Median, CentreMethod::Deepest}) {
      const BoundaryStarCheck b = check_star_shaped(mesh, m, 1000);
      CHECK(b.rays.star_shaped);
      CHECK(b.rays.crossings.size() == 1000);
    }
  }
}

TEST_CASE(
    "star check: a C-shaped boundary is not star-shaped from its origin, and every flagged "
    "direction really leaves and re-enters",
    "[landmarks]") {
  for (const auto& [name, mesh] : std::vector<std::pair<std::string, TriangleMesh>>{
           {"voxel C", c_shape()}, {"c-shape", shape_mesh(TestShape::CShape, 64)}}) {
    INFO(name);
    for (CentreMethod m : {CentreMethod::Median, CentreMethod::Deepest}) {
      INFO(centre_method_name(m));
      const BoundaryStarCheck b = check_star_shaped(mesh, m, 500);
      CHECK(b.rays.origin_inside);
      CHECK_FALSE(b.rays.star_shaped);
      REQUIRE_FALSE(b.rays.multiple.empty());
      // The flagged directions, checked in the frame of the check by sampling the ray.
      const TriangleMesh q{to_normalised(b.origin.normalisation, mesh.V), mesh.F};
      const Eigen::Vector3d o =
          to_normalised(b.origin.normalisation, b.origin.origin.transpose()).row(0).transpose();
      const Eigen::MatrixX3d D = fibonacci_directions(500);
      for (std::size_t k = 0; k < b.rays.multiple.size(); k += 7) {
        const int j = b.rays.multiple[k];
        INFO("direction " << j << " crossings " << b.rays.crossings[static_cast<std::size_t>(j)]);
        CHECK(b.rays.crossings[static_cast<std::size_t>(j)] >= 3);
        CHECK(sampled_exits(q, o, D.row(j).transpose(), kPaperRayLength, 1e-3) >= 2);
      }
      // And the unflagged ones leave once.
      for (int j = 0; j < 500; j += 25) {
        if (b.rays.crossings[static_cast<std::size_t>(j)] == 1) {
          CHECK(sampled_exits(q, o, D.row(j).transpose(), kPaperRayLength, 1e-3) == 1);
        }
      }
    }
  }
  CHECK_THROWS_AS(check_star_shaped(c_shape(), CentreMethod::Deepest, 4), InputError);
  CHECK_THROWS_AS(check_star_shaped(TriangleMesh{}, CentreMethod::Deepest), InputError);
}
