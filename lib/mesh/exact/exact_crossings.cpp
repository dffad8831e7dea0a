// SPDX-License-Identifier: GPL-3.0-or-later
#include "mesh/exact/exact_crossings.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <mutex>

#include "common/error.h"

namespace workspan {
namespace {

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

struct ExactCrossings::Impl {
  std::vector<Triangle> triangles;
  std::vector<Eigen::Index> faces;
  mutable Tree tree;
  mutable std::once_flag built;
  const Tree& prepared() const {
    std::call_once(built, [this] { tree.insert(triangles.begin(), triangles.end()); });
    return tree;
  }
};

ExactCrossings::ExactCrossings(const TriangleMesh& mesh) : impl_(new Impl) {
  impl_->triangles.reserve(static_cast<std::size_t>(mesh.F.rows()));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Triangle t(to_point(mesh.V.row(mesh.F(f, 0))), to_point(mesh.V.row(mesh.F(f, 1))),
                     to_point(mesh.V.row(mesh.F(f, 2))));
    if (t.is_degenerate()) continue;
    impl_->triangles.push_back(t);
    impl_->faces.push_back(f);
  }
  if (impl_->triangles.empty()) {
    throw InputError("the boundary mesh has no triangle of non-zero area");
  }
}

ExactCrossings::~ExactCrossings() = default;
ExactCrossings::ExactCrossings(ExactCrossings&&) noexcept = default;
ExactCrossings& ExactCrossings::operator=(ExactCrossings&&) noexcept = default;

const std::vector<Eigen::Index>& ExactCrossings::faces() const {
  return impl_->faces;
}

void ExactCrossings::crossing_distances(const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                                        double length, std::vector<double>& t) const {
  const Eigen::Vector3d end = origin + length * u;
  const Segment segment(to_point(origin), to_point(end));
  std::vector<SegmentHit> hits;
  impl_->prepared().all_intersections(segment, std::back_inserter(hits));
  t.reserve(t.size() + hits.size());
  for (const SegmentHit& h : hits) {
    if (const Point* p = boost::get<Point>(&h.first)) {
      t.push_back((to_eigen(*p) - origin).dot(u));
    } else if (const Segment* s = boost::get<Segment>(&h.first)) {
      t.push_back(std::max((to_eigen(s->source()) - origin).dot(u),
                           (to_eigen(s->target()) - origin).dot(u)));
    }
  }
}

}  // namespace workspan
