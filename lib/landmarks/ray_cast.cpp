// SPDX-License-Identifier: GPL-3.0-or-later
#include "landmarks/ray_cast.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.h"

namespace workspan {

namespace {

// Exact predicates: a ray through a shared edge is found by at least one of its triangles,
// so no ray slips through a closed boundary between two triangles.
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Segment = Kernel::Segment_3;
using TriangleIterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
using SegmentHit = Tree::Intersection_and_primitive_id<Segment>::Type;

Point to_point(const Eigen::Vector3d& p) {
  return Point(p.x(), p.y(), p.z());
}
Eigen::Vector3d to_eigen(const Point& p) {
  return {p.x(), p.y(), p.z()};
}

}  // namespace

struct BoundaryRayCaster::Impl {
  std::vector<Triangle> triangles;
  Tree tree;
  double size = 1.0;  // bounding-box diagonal, for tolerances and the inside rays
};

BoundaryRayCaster::BoundaryRayCaster(const TriangleMesh& boundary) : impl_(new Impl) {
  impl_->triangles.reserve(static_cast<std::size_t>(boundary.F.rows()));
  for (Eigen::Index f = 0; f < boundary.F.rows(); ++f) {
    const Triangle t(to_point(boundary.V.row(boundary.F(f, 0))),
                     to_point(boundary.V.row(boundary.F(f, 1))),
                     to_point(boundary.V.row(boundary.F(f, 2))));
    if (!t.is_degenerate()) impl_->triangles.push_back(t);
  }
  if (impl_->triangles.empty()) {
    throw InputError("the boundary mesh has no triangle of non-zero area");
  }
  impl_->tree.insert(impl_->triangles.begin(), impl_->triangles.end());
  impl_->tree.accelerate_distance_queries();
  impl_->size = (boundary.V.colwise().maxCoeff() - boundary.V.colwise().minCoeff()).norm();
}

BoundaryRayCaster::~BoundaryRayCaster() = default;
BoundaryRayCaster::BoundaryRayCaster(BoundaryRayCaster&&) noexcept = default;
BoundaryRayCaster& BoundaryRayCaster::operator=(BoundaryRayCaster&&) noexcept = default;

RayHit BoundaryRayCaster::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                               double length) const {
  const Segment query(to_point(origin), to_point(origin + length * u));
  std::vector<SegmentHit> hits;
  impl_->tree.all_intersections(query, std::back_inserter(hits));
  // Distances along the ray of every crossing; a segment hit (the ray runs inside a
  // triangle's plane) contributes its far end.
  std::vector<double> t;
  t.reserve(hits.size());
  for (const SegmentHit& h : hits) {
    if (const Point* p = boost::get<Point>(&h.first)) {
      t.push_back((to_eigen(*p) - origin).dot(u));
    } else if (const Segment* s = boost::get<Segment>(&h.first)) {
      t.push_back(std::max((to_eigen(s->source()) - origin).dot(u),
                           (to_eigen(s->target()) - origin).dot(u)));
    }
  }
  RayHit result;
  if (t.empty()) return result;
  std::sort(t.begin(), t.end());
  // A crossing through an edge or a vertex is reported by every triangle there: count
  // crossings closer than a tiny fraction of the boundary's size as one.
  const double merge = 1e-9 * impl_->size;
  result.crossings = 1;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (t[i] - t[i - 1] > merge) ++result.crossings;
  }
  result.hit = true;
  result.point = origin + t.back() * u;
  return result;
}

bool BoundaryRayCaster::contains(const Eigen::Vector3d& p) const {
  // Three directions with irrational-looking components: no axis, no diagonal.
  static const Eigen::Vector3d directions[3] = {
      Eigen::Vector3d(0.5773502691896258, 0.6172133998483676, 0.5345224838248488).normalized(),
      Eigen::Vector3d(-0.7071067811865476, 0.2672612419124244, 0.6546536707079771).normalized(),
      Eigen::Vector3d(0.1961161351381840, -0.9128709291752768, -0.3577708763999664).normalized()};
  const double length = 4.0 * impl_->size + 1.0;
  int votes = 0;
  for (const Eigen::Vector3d& u : directions) {
    const RayHit h = cast(p, u, length);
    if (h.crossings % 2 == 1) ++votes;
  }
  return votes >= 2;
}

double BoundaryRayCaster::squared_distance(const Eigen::Vector3d& p) const {
  return CGAL::to_double(impl_->tree.squared_distance(to_point(p)));
}

Eigen::Vector3d BoundaryRayCaster::closest_point(const Eigen::Vector3d& p) const {
  return to_eigen(impl_->tree.closest_point(to_point(p)));
}

RayCast cast_rays(const BoundaryRayCaster& caster, const Eigen::Vector3d& origin,
                  const Eigen::MatrixX3d& D, double length) {
  RayCast r;
  r.points.resize(D.rows(), 3);
  r.crossings.resize(static_cast<std::size_t>(D.rows()));
  for (Eigen::Index j = 0; j < D.rows(); ++j) {
    const RayHit h = caster.cast(origin, D.row(j).transpose(), length);
    r.points.row(j) = h.hit ? h.point.transpose() : origin.transpose();
    r.crossings[static_cast<std::size_t>(j)] = h.crossings;
    if (!h.hit) r.misses.push_back(static_cast<int>(j));
  }
  return r;
}

InteriorOrigin interior_origin(const BoundaryRayCaster& caster, const Eigen::MatrixX3d& V,
                               const Eigen::Vector3d& preferred, int grid) {
  InteriorOrigin o;
  if (caster.contains(preferred)) {
    o.point = preferred;
    return o;
  }
  o.moved = true;
  const Eigen::Vector3d lo = V.colwise().minCoeff();
  const Eigen::Vector3d hi = V.colwise().maxCoeff();
  double best = -1.0;
  for (int i = 0; i < grid; ++i) {
    for (int j = 0; j < grid; ++j) {
      for (int k = 0; k < grid; ++k) {
        // Cell centres, so no candidate sits on the bounding box (or on a box-shaped
        // boundary's faces).
        const Eigen::Vector3d f((i + 0.5) / grid, (j + 0.5) / grid, (k + 0.5) / grid);
        const Eigen::Vector3d c = lo + f.cwiseProduct(hi - lo);
        if (!caster.contains(c)) continue;
        ++o.candidates_inside;
        const double d2 = caster.squared_distance(c);
        if (d2 > best) {
          best = d2;
          o.point = c;
        }
      }
    }
  }
  if (o.candidates_inside == 0) {
    throw ComputeError(
        "no interior point found for the landmark rays: the boundary is thinner than a " +
        std::to_string(grid) + "^3 grid over its bounding box; check that it is a closed solid");
  }
  return o;
}

}  // namespace workspan
