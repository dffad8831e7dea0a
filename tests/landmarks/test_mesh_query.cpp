// SPDX-License-Identifier: GPL-3.0-or-later
// The prepared mesh query (mesh/query.h) against CGAL: its decided segment crossings are
// CGAL's, point for point and bit for bit; its point queries against exact geometry. Here
// (landmarks/) because the landmark rays are what rely on the agreement with CGAL.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <random>

#include "common/error.h"
#include "mapping/clamp.h"
#include "mesh/primitives.h"
#include "mesh/query.h"

using namespace workspan;

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Segment = Kernel::Segment_3;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
using SegmentHit = Tree::Intersection_and_primitive_id<Segment>::Type;

Point to_point(const Eigen::Vector3d& p) {
  return Point(p.x(), p.y(), p.z());
}

struct Counts {
  int decided = 0, undecided = 0, hits = 0;
};

// Every decided query of MeshQuery against CGAL's all_intersections: the same crossing points,
// compared as exact doubles (sorted, since the orders of the two traversals differ).
Counts compare_with_cgal(const TriangleMesh& mesh, const std::vector<Eigen::Vector3d>& from,
                         const std::vector<Eigen::Vector3d>& to) {
  std::vector<Triangle> triangles;
  std::vector<int> face_of;  // row in mesh.F of each triangle
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Triangle t(to_point(mesh.V.row(mesh.F(f, 0))), to_point(mesh.V.row(mesh.F(f, 1))),
                     to_point(mesh.V.row(mesh.F(f, 2))));
    if (!t.is_degenerate()) {
      triangles.push_back(t);
      face_of.push_back(int(f));
    }
  }
  Tree tree(triangles.begin(), triangles.end());
  const MeshQuery query(mesh, MeshQueryOptions{false, "the mesh"});
  Counts c;
  std::vector<MeshHit> hits;
  std::vector<int> faces;
  for (std::size_t i = 0; i < from.size(); ++i) {
    // Every face the segment touches (exactly, decided or not) is among segment_faces.
    query.segment_faces(from[i], to[i], faces);
    std::sort(faces.begin(), faces.end());
    std::vector<Tree::Primitive_id> touched;
    tree.all_intersected_primitives(Segment(to_point(from[i]), to_point(to[i])),
                                    std::back_inserter(touched));
    for (const Tree::Primitive_id& id : touched) {
      const int f = face_of[std::size_t(id - triangles.begin())];
      CHECK(std::binary_search(faces.begin(), faces.end(), f));
    }
    if (!query.segment_hits(from[i], to[i], hits)) {
      ++c.undecided;
      continue;
    }
    ++c.decided;
    std::vector<SegmentHit> exact;
    tree.all_intersections(Segment(to_point(from[i]), to_point(to[i])), std::back_inserter(exact));
    std::vector<std::array<double, 3>> a, b;
    for (const MeshHit& h : hits) a.push_back({h.point.x(), h.point.y(), h.point.z()});
    for (const SegmentHit& h : exact) {
      const Point* p = boost::get<Point>(&h.first);
      REQUIRE(p != nullptr);  // a segment in a face's plane is never decided
      b.push_back({p->x(), p->y(), p->z()});
    }
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    CHECK(a == b);
    c.hits += static_cast<int>(a.size());
    bool found = false;
    MeshHit first;
    REQUIRE(query.first_hit(from[i], to[i], first, found));
    CHECK(found == !hits.empty());
    if (found) CHECK(first.point == hits.front().point);
  }
  return c;
}

}  // namespace

TEST_CASE("mesh query: decided segment crossings are CGAL's, bit for bit", "[mesh][query]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  std::vector<Eigen::Vector3d> from, to;
  for (int i = 0; i < 3000; ++i) {
    from.emplace_back(u(rng), u(rng), u(rng));
    to.emplace_back(u(rng), u(rng), u(rng));
  }
  SECTION("random segments through an icosphere") {
    const Counts c = compare_with_cgal(icosphere_mesh(1.0, 3), from, to);
    CHECK(c.decided == 3000);
    CHECK(c.hits > 1000);
  }
  SECTION("axis-aligned lines through a box's edges and vertices are left undecided") {
    const TriangleMesh box =
        box_mesh(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1), BoxDiagonal::OtherDiagonal);
    std::vector<Eigen::Vector3d> a = from, b = to;
    for (int i = -2; i <= 2; ++i) {
      for (int j = -2; j <= 2; ++j) {
        a.emplace_back(0.5 * i, 0.5 * j, -3.0);
        b.emplace_back(0.5 * i, 0.5 * j, 3.0);
      }
    }
    const Counts c = compare_with_cgal(box, a, b);
    CHECK(c.undecided >= 9);  // lines through the box's edges and its faces' diagonals
    CHECK(c.decided + c.undecided == static_cast<int>(a.size()));
  }
  SECTION("rays from inside a sphere leave it once") {
    const MeshQuery sphere(icosphere_mesh(1.0, 2));
    std::vector<MeshHit> hits;
    for (std::size_t i = 0; i < 200; ++i) {
      const Eigen::Vector3d d = to[i].normalized();
      REQUIRE(sphere.ray_hits(0.1 * from[i], d, 5.0, hits));
      REQUIRE(hits.size() == 1);
      CHECK(hits[0].point.norm() == Approx(1.0).margin(0.02));
      CHECK(hits[0].t > 0.0);
      CHECK(hits[0].t < 1.0);
    }
  }
}

TEST_CASE("mesh query: point queries are the clamp's", "[mesh][query]") {
  const TriangleMesh sphere = icosphere_mesh(0.5, 3);
  const MeshQuery query(sphere, MeshQueryOptions{true, "the sphere"});
  const MeshQuery open_query(sphere, MeshQueryOptions{false, "the sphere"});
  const BoundaryClamp clamp(sphere);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    Eigen::Vector3d q1, q2;
    const double d = query.signed_distance(p, &q1);
    CHECK(d == clamp.signed_distance(p, &q2));
    CHECK(q1 == q2);
    CHECK(query.inside(p) == clamp.contains(p));
    CHECK(query.inside(p) == (p.norm() < 0.5 - 0.01 || (p.norm() <= 0.5 && d <= 0.0)));
    CHECK(query.squared_distance(p) == Approx(d * d).margin(1e-15));
    CHECK(open_query.squared_distance(p) == query.squared_distance(p));
    CHECK(open_query.closest_point(p) == q1);
  }
  CHECK_THROWS_WITH(MeshQuery(TriangleMesh{}, MeshQueryOptions{true, "the thing"}),
                    "the thing is empty; give a closed triangle mesh");
  TriangleMesh open = sphere;
  open.F.conservativeResize(open.F.rows() - 1, 3);
  CHECK_THROWS_AS(MeshQuery(open), InputError);
  CHECK_NOTHROW(MeshQuery(open, MeshQueryOptions{false, "the open mesh"}));
}

TEST_CASE("mesh query: points far beyond the mesh are outside, their closest point on the wall",
          "[mesh][query][hardening]") {
  // A 10 cm box; points 1e11 to 1e160 m away along each axis. The region tests of the closest
  // point cancel about 1e8 edge lengths out (a point 1e11 m away came out inside and was not
  // clamped), and at 1e160 the squares of its distance overflow.
  const TriangleMesh box =
      box_mesh(Eigen::Vector3d(-0.05, -0.05, -0.05), Eigen::Vector3d(0.05, 0.05, 0.05));
  const BoundaryClamp clamp(box);
  for (const double far : {1e11, 1e15, 1e100, 1e160}) {
    for (int axis = 0; axis < 3; ++axis) {
      for (const double sign : {1.0, -1.0}) {
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        p(axis) = sign * far;
        INFO("far " << far << " axis " << axis << " sign " << sign);
        CHECK_FALSE(clamp.contains(p));
        CHECK(clamp.signed_distance(p) == Approx(far - 0.05));  // finite at 1e160 too
        const Eigen::Vector3d q = clamp.clamp(p);
        CHECK(q(axis) == Approx(sign * 0.05));  // on the wall facing the point
        CHECK(q.cwiseAbs().maxCoeff() <= 0.05 + 1e-15);
      }
    }
  }
}
