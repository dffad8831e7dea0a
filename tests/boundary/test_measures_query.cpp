// SPDX-License-Identifier: GPL-3.0-or-later
// The measures on the prepared mesh query (mesh/exact/measures.h) against CGAL's own answers:
// inside against Side_of_triangle_mesh (exact predicates), closest points and Hausdorff
// distances against an AABB tree, on random points around an icosphere, a box, a C-shaped
// ring sector, an alpha wrap and a convex hull of samples, an inward copy and a
// self-intersecting mesh. The inside test is exact, so it must agree everywhere, on the
// surface too; the distances agree to rounding.
#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "boundary/boundary.h"
#include "common/error.h"
#include "mesh/exact/measures.h"
#include "mesh/primitives.h"
#include "mesh/query.h"
#include "support/shapes.h"
#include "support/support.h"

using namespace workspan;

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

Mesh surface_mesh(const TriangleMesh& m) {
  Mesh sm;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    sm.add_vertex(Point(m.V(i, 0), m.V(i, 1), m.V(i, 2)));
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const auto face = sm.add_face(Mesh::Vertex_index(Mesh::size_type(m.F(f, 0))),
                                  Mesh::Vertex_index(Mesh::size_type(m.F(f, 1))),
                                  Mesh::Vertex_index(Mesh::size_type(m.F(f, 2))));
    REQUIRE(face != Mesh::null_face());
  }
  return sm;
}

/// CGAL's answers on one mesh.
struct Reference {
  explicit Reference(const TriangleMesh& m)
      : sm(surface_mesh(m)), tree(faces(sm).first, faces(sm).second, sm), side(sm) {
    tree.accelerate_distance_queries();
  }
  bool inside(const Eigen::Vector3d& p) const {
    return side(Point(p.x(), p.y(), p.z())) != CGAL::ON_UNBOUNDED_SIDE;
  }
  double distance(const Eigen::Vector3d& p) const {
    return std::sqrt(tree.squared_distance(Point(p.x(), p.y(), p.z())));
  }
  Mesh sm;
  Tree tree;
  CGAL::Side_of_triangle_mesh<Mesh, Kernel> side;
};

/// `n` points uniform in the mesh's bounding box grown by a fifth each side, then points on
/// the surface: every vertex, the midpoint of every face's first edge and a point inside each
/// face (within rounding of the surface).
Eigen::MatrixX3d points_around(const TriangleMesh& m, int n, unsigned seed) {
  const Eigen::RowVector3d lo = m.V.colwise().minCoeff(), hi = m.V.colwise().maxCoeff();
  const Eigen::RowVector3d pad = 0.2 * (hi - lo);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Index nf = m.F.rows();
  Eigen::MatrixX3d P(n + m.V.rows() + 2 * nf, 3);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) P(i, k) = lo(k) - pad(k) + unit(rng) * (hi(k) - lo(k) + 2 * pad(k));
  P.middleRows(n, m.V.rows()) = m.V;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::RowVector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    P.row(n + m.V.rows() + 2 * f) = 0.5 * (a + b);
    P.row(n + m.V.rows() + 2 * f + 1) = 0.2 * a + 0.3 * b + 0.5 * c;
  }
  return P;
}

struct Case {
  std::string name;
  TriangleMesh mesh;
};

std::vector<Case> make_cases() {
  std::vector<Case> c;
  c.push_back({"icosphere", icosphere_mesh(0.1, 3, Eigen::Vector3d(0.01, -0.02, 0.03))});
  c.push_back(
      {"box", box_mesh(Eigen::Vector3d(-0.15, -0.1, -0.075), Eigen::Vector3d(0.15, 0.1, 0.075))});
  c.push_back({"ring sector (C-shape)", ring_sector_mesh(0.04, 0.1, 0.06, 0.3, 4.5, 48)});
  BoundaryOptions wrap;
  wrap.method = BoundaryMethod::AlphaWrap;
  c.push_back({"alpha wrap of a C-shape",
               compute_boundary(sample_shape(TestShape::CShape, 3000, 5), wrap).mesh});
  BoundaryOptions hull;
  hull.method = BoundaryMethod::Convex;
  c.push_back({"convex hull of samples",
               compute_boundary(sample_shape(TestShape::Sphere, 2000, 6), hull).mesh});
  TriangleMesh inward = c[2].mesh;
  inward.F.col(1).swap(inward.F.col(2));
  c.push_back({"ring sector, inward", inward});
  // Two overlapping boxes in one mesh: closed and manifold edge by edge, but the surface
  // crosses itself; the parity of the crossings leaves their overlap outside.
  TriangleMesh b2 = c[1].mesh;
  b2.V.rowwise() += Eigen::RowVector3d(0.1, 0.05, 0.02);
  c.push_back({"two overlapping boxes", test::joined(c[1].mesh, b2)});
  return c;
}

const std::vector<Case>& cases() {
  static const std::vector<Case> c = make_cases();  // the alpha wrap takes a while
  return c;
}

}  // namespace

TEST_CASE("measures on a MeshQuery: inside is CGAL's, on and off the surface", "[boundary]") {
  for (const Case& c : cases()) {
    INFO(c.name);
    const Reference ref(c.mesh);
    const MeshQuery query(c.mesh);
    const Eigen::MatrixX3d P = points_around(c.mesh, 4000, 11);
    const std::vector<bool> in = inside(query, P);
    REQUIRE(in.size() == std::size_t(P.rows()));
    int disagree = 0, inside_count = 0, near = 0, pseudo_normal_far = 0;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const bool truth = ref.inside(P.row(i).transpose());
      disagree += in[std::size_t(i)] != truth;
      inside_count += truth;
      const bool on_surface = ref.distance(P.row(i).transpose()) <= 1e-9;
      near += on_surface;
      pseudo_normal_far += !on_surface && query.inside(P.row(i).transpose()) != truth;
    }
    CHECK(disagree == 0);
    CHECK(inside_count > 100);       // the points test both sides
    CHECK(near >= c.mesh.V.rows());  // and the surface: every vertex at least
    // The sign along the pseudo-normals (MeshQuery::inside, the clamp's) agrees away from the
    // surface of an outward mesh that does not cross itself; the parity needs neither.
    const bool outward_simple =
        c.name != "ring sector, inward" && c.name != "two overlapping boxes";
    if (outward_simple) CHECK(pseudo_normal_far == 0);
    if (!outward_simple) CHECK(pseudo_normal_far > 0);
    // The mesh version builds the same query.
    CHECK(inside(c.mesh, P) == in);
    CHECK(fraction_inside(query, P) ==
          double(std::count(in.begin(), in.end(), true)) / double(P.rows()));
  }
}

TEST_CASE("measures on a MeshQuery: inside along a path, decided from point to point, is CGAL's",
          "[boundary]") {
  // A path in small steps through the grown box, in and out of the mesh, with the points of
  // points_around (vertices, edge midpoints, points in faces, random points) spliced in and
  // some repeated: inside() decides most from the point before (the parity along the step);
  // each must be the answer CGAL gives and the one inside() gives the point alone.
  for (const Case& c : cases()) {
    INFO(c.name);
    const Reference ref(c.mesh);
    const MeshQuery query(c.mesh);
    const Eigen::RowVector3d lo = c.mesh.V.colwise().minCoeff(), hi = c.mesh.V.colwise().maxCoeff();
    const Eigen::RowVector3d mid = 0.5 * (lo + hi), half = 0.6 * (hi - lo);
    const Eigen::MatrixX3d extra = points_around(c.mesh, 300, 12);
    const int steps = 6000;
    Eigen::MatrixX3d P(steps + 2 * extra.rows() + 1, 3);
    Eigen::Index r = 0, e = 0;
    for (int k = 0; k < steps; ++k) {
      const double t = 0.004 * k;
      P.row(r++) =
          mid + Eigen::RowVector3d(half.x() * std::sin(1.0 * t), half.y() * std::sin(1.7 * t + 0.4),
                                   half.z() * std::sin(2.3 * t + 1.1));
      if (k % 3 == 0 && e < extra.rows()) {
        P.row(r++) = extra.row(e);
        if (e % 5 == 0) P.row(r++) = extra.row(e);  // the same point twice in a row
        ++e;
      }
    }
    P.row(r++) = Eigen::RowVector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    P.conservativeResize(r, 3);
    const std::vector<bool> in = inside(query, P);
    int disagree = 0, alone = 0, inside_count = 0;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const Eigen::Vector3d p = P.row(i).transpose();
      const bool truth = p.allFinite() && ref.inside(p);
      disagree += in[std::size_t(i)] != truth;
      alone += in[std::size_t(i)] != inside(query, Eigen::MatrixX3d(P.row(i)))[0];
      inside_count += truth;
    }
    CHECK(disagree == 0);
    CHECK(alone == 0);
    CHECK(inside_count > 500);
    CHECK(inside_count < P.rows() - 500);
  }
}

TEST_CASE("measures on a MeshQuery: many points, most decided by a free cell's set, are CGAL's",
          "[boundary]") {
  // From 4096 points (and twice the faces) inside() decides a point in a cell of a grid that
  // no face meets by the side of that cell's connected set. Random points and a path through
  // the grown box (in and out, through the cells' walls) and the surface points of
  // points_around, on every case and on a box with a cavity (three sets: outside, the wall,
  // the cavity), each against CGAL and against inside() of the point alone.
  std::vector<Case> all = cases();
  const TriangleMesh outer =
      box_mesh(Eigen::Vector3d(-0.2, -0.2, -0.2), Eigen::Vector3d(0.2, 0.2, 0.2));
  TriangleMesh inner =
      box_mesh(Eigen::Vector3d(-0.1, -0.12, -0.05), Eigen::Vector3d(0.1, 0.1, 0.15));
  inner.F.col(1).swap(inner.F.col(2));  // inward: a cavity
  all.push_back({"box with a cavity", test::joined(outer, inner)});
  for (const Case& c : all) {
    INFO(c.name);
    const Reference ref(c.mesh);
    const MeshQuery query(c.mesh);
    const Eigen::MatrixX3d around = points_around(c.mesh, 12000, 21);
    const Eigen::RowVector3d lo = c.mesh.V.colwise().minCoeff(), hi = c.mesh.V.colwise().maxCoeff();
    const Eigen::RowVector3d mid = 0.5 * (lo + hi), half = 0.6 * (hi - lo);
    const int steps = 8000;
    Eigen::MatrixX3d P(around.rows() + steps, 3);
    P.topRows(around.rows()) = around;
    for (int k = 0; k < steps; ++k) {
      const double t = 0.003 * k;
      P.row(around.rows() + k) =
          mid + Eigen::RowVector3d(half.x() * std::sin(1.3 * t), half.y() * std::sin(0.7 * t + 0.4),
                                   half.z() * std::sin(1.9 * t + 1.1));
    }
    REQUIRE(P.rows() >= 4096);
    REQUIRE(P.rows() >= 2 * c.mesh.F.rows());
    const std::vector<bool> in = inside(query, P);
    int disagree = 0, alone = 0, inside_count = 0;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const bool truth = ref.inside(P.row(i).transpose());
      disagree += in[std::size_t(i)] != truth;
      if (i % 7 == 0) alone += in[std::size_t(i)] != inside(query, Eigen::MatrixX3d(P.row(i)))[0];
      inside_count += truth;
    }
    CHECK(disagree == 0);
    CHECK(alone == 0);
    CHECK(inside_count > 1000);
    CHECK(inside_count < P.rows() - 1000);
  }
}

TEST_CASE("measures on a MeshQuery: the samples of a hull are counted as CGAL counts them",
          "[boundary]") {
  // Samples at a recording's resolution (0.03 mm, as `workspan simulate` writes them): many lie
  // exactly in the flat sides of their hull, others a rounding off them, so the segments of
  // the double-precision test leave them undecided and exact predicates decide.
  Eigen::MatrixX3d S = sample_shape(TestShape::Box, 3000, 9);
  const Eigen::Array3d half =
      0.5 * (S.colwise().maxCoeff() - S.colwise().minCoeff()).transpose().array();
  for (Eigen::Index i = 0; i < S.rows(); i += 3) {  // a third pressed against the nearest wall
    Eigen::Index axis = 0;
    (S.row(i).transpose().array().abs() / half).maxCoeff(&axis);
    S(i, axis) = S(i, axis) < 0 ? -half(axis) : half(axis);
  }
  S = (S / 3e-5).array().round().matrix() * 3e-5;
  BoundaryOptions hull;
  hull.method = BoundaryMethod::Convex;
  const TriangleMesh m = compute_boundary(S, hull).mesh;
  const Reference ref(m);
  int cgal = 0, on_sides = 0;
  for (Eigen::Index i = 0; i < S.rows(); ++i) {
    cgal += ref.inside(S.row(i).transpose());
    on_sides += ref.distance(S.row(i).transpose()) == 0.0;
  }
  CHECK(on_sides > m.V.rows());  // more than the vertices lie on the surface
  CHECK(fraction_inside(MeshQuery(m), S) == double(cgal) / double(S.rows()));
  CHECK(fraction_inside(m, S) == double(cgal) / double(S.rows()));
}

TEST_CASE("measures on a MeshQuery: closest points and distances are CGAL's to rounding",
          "[boundary]") {
  for (const Case& c : cases()) {
    INFO(c.name);
    const Reference ref(c.mesh);
    const MeshQuery query(c.mesh);
    const double scale = c.mesh.V.cwiseAbs().maxCoeff();
    const Eigen::MatrixX3d P = points_around(c.mesh, 3000, 12).topRows(3000);
    const Eigen::MatrixX3d C = closest_points(query, P);
    double worst_distance = 0.0, worst_on_surface = 0.0;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const Eigen::Vector3d p = P.row(i).transpose(), q = C.row(i).transpose();
      worst_distance = std::max(worst_distance, std::abs((q - p).norm() - ref.distance(p)));
      worst_on_surface = std::max(worst_on_surface, ref.distance(q));
    }
    // Ties between features give another closest point at the same distance; the point is on
    // the surface either way.
    CHECK(worst_distance <= 1e-14 * scale);
    CHECK(worst_on_surface <= 1e-14 * scale);
    CHECK(closest_points(c.mesh, P) == C);
  }
}

TEST_CASE("measures on a MeshQuery: Hausdorff distance is CGAL's on the same samples",
          "[boundary]") {
  const std::vector<Case>& all = cases();
  for (std::size_t a = 0; a + 1 < all.size(); ++a) {
    const Case& A = all[a];
    const Case& B = all[a + 1];
    INFO(A.name << " / " << B.name);
    const Reference ref_a(A.mesh), ref_b(B.mesh);
    // CGAL's distances from the same surface samples, the largest each way.
    double h = 0.0;
    const Eigen::MatrixX3d SA = surface_samples(A.mesh, 500), SB = surface_samples(B.mesh, 500);
    for (Eigen::Index i = 0; i < SA.rows(); ++i)
      h = std::max(h, ref_b.distance(SA.row(i).transpose()));
    for (Eigen::Index i = 0; i < SB.rows(); ++i)
      h = std::max(h, ref_a.distance(SB.row(i).transpose()));
    const MeshQuery qa(A.mesh), qb(B.mesh);
    const double mine = hausdorff_distance(qa, qb, 500);
    CHECK(mine == Approx(h).epsilon(1e-12));
    CHECK(hausdorff_distance(A.mesh, B.mesh, 500) == mine);
  }
}

TEST_CASE("measures on a MeshQuery: an open query cannot test inside", "[boundary]") {
  const TriangleMesh box = box_mesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  const MeshQuery open(box, MeshQueryOptions{false, "the box"});
  const Eigen::MatrixX3d P = Eigen::RowVector3d(0.5, 0.5, 0.5);
  CHECK_THROWS_AS(inside(open, P), InputError);
  // Closest points and distances need no closed mesh: one face is enough.
  TriangleMesh face;
  face.V = box.V;
  face.F = box.F.topRows(1);
  const Eigen::MatrixX3d C = closest_points(face, P);
  CHECK(C.row(0).z() == 0.0);  // the first side of box_mesh is z = lo
}
