// SPDX-License-Identifier: GPL-3.0-or-later
// Volume intersection over union of two closed meshes (boundary/iou.h).
//
// Corefinement (CGAL PMP) gives the intersection solid exactly, up to rounding of the new
// vertices, but refuses meshes that self-intersect -- which lofted slices or alpha shapes
// can. The grid fallback casts one ray along z per grid column (x, y) through both meshes,
// turns the crossings into inside intervals by parity and intersects the intervals, so z is
// exact and only x, y are discretised: its error is about the volume of the columns that
// the side walls cross.
#include "boundary/iou.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <optional>

#include "common/error.h"
#include "common/parallel.h"
#include "mesh/exact/measures.h"

namespace workspan {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
namespace PMP = CGAL::Polygon_mesh_processing;

using Triangles = std::vector<Kernel::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

std::optional<Mesh> to_surface_mesh(const TriangleMesh& mesh) {
  Mesh sm;
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    sm.add_vertex(Point(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)));
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const auto v = [&](int k) {
      return Mesh::Vertex_index(static_cast<Mesh::size_type>(mesh.F(f, k)));
    };
    if (sm.add_face(v(0), v(1), v(2)) == Mesh::null_face()) return std::nullopt;
  }
  return sm;
}

bool corefinable(const Mesh& m) {
  return CGAL::is_closed(m) && !PMP::does_self_intersect(m) && PMP::does_bound_a_volume(m);
}

std::optional<double> corefined_intersection(const TriangleMesh& A, const TriangleMesh& B) {
  std::optional<Mesh> a = to_surface_mesh(A);
  std::optional<Mesh> b = to_surface_mesh(B);
  if (!a || !b || !corefinable(*a) || !corefinable(*b)) return std::nullopt;
  Mesh out;
  try {
    if (!PMP::corefine_and_compute_intersection(*a, *b, out)) return std::nullopt;
  } catch (const std::exception&) {
    return std::nullopt;  // CGAL throws on inputs it cannot corefine; the grid still works
  }
  return out.number_of_faces() == 0 ? 0.0 : PMP::volume(out);
}

Triangles triangles_of(const TriangleMesh& m) {
  Triangles t;
  t.reserve(static_cast<std::size_t>(m.F.rows()));
  const auto p = [&](Eigen::Index f, int k) {
    const auto r = m.V.row(m.F(f, k));
    return Point(r(0), r(1), r(2));
  };
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) t.emplace_back(p(f, 0), p(f, 1), p(f, 2));
  return t;
}

/// Inside intervals [z0, z1] of the vertical line through (x, y), by parity of crossings.
std::vector<std::pair<double, double>> column_intervals(const Tree& tree, double x, double y,
                                                        double z_lo, double z_hi) {
  std::vector<double> z;
  const Kernel::Segment_3 line(Point(x, y, z_lo), Point(x, y, z_hi));
  std::vector<Tree::Intersection_and_primitive_id<Kernel::Segment_3>::Type> hits;
  tree.all_intersections(line, std::back_inserter(hits));
  for (const auto& h : hits) {
    if (const Point* p = boost::get<Point>(&h.first)) z.push_back(p->z());
  }
  std::sort(z.begin(), z.end());
  std::vector<std::pair<double, double>> intervals;
  for (std::size_t i = 0; i + 1 < z.size(); i += 2) intervals.emplace_back(z[i], z[i + 1]);
  return intervals;
}

double length(const std::vector<std::pair<double, double>>& I) {
  double s = 0.0;
  for (const auto& [a, b] : I) s += b - a;
  return s;
}

double overlap(const std::vector<std::pair<double, double>>& I,
               const std::vector<std::pair<double, double>>& J) {
  double s = 0.0;
  for (const auto& [a, b] : I) {
    for (const auto& [c, d] : J) s += std::max(0.0, std::min(b, d) - std::max(a, c));
  }
  return s;
}

IouResult grid_iou(const TriangleMesh& A, const TriangleMesh& B, int grid) {
  const Eigen::RowVector3d lo = A.V.colwise().minCoeff().cwiseMin(B.V.colwise().minCoeff());
  const Eigen::RowVector3d hi = A.V.colwise().maxCoeff().cwiseMax(B.V.colwise().maxCoeff());
  const Eigen::RowVector3d extent = hi - lo;
  const double h = std::max(extent(0), extent(1)) / std::max(grid, 1);
  if (!(h > 0.0)) throw ComputeError("volume_iou: the meshes are flat in x and y");
  const int nx = std::max(1, static_cast<int>(std::ceil(extent(0) / h)));
  const int ny = std::max(1, static_cast<int>(std::ceil(extent(1) / h)));
  const Triangles ta = triangles_of(A), tb = triangles_of(B);
  Tree tree_a(ta.begin(), ta.end()), tree_b(tb.begin(), tb.end());
  tree_a.build();
  tree_b.build();
  const double z_lo = lo(2) - 1.0 - extent(2), z_hi = hi(2) + 1.0 + extent(2);
  std::vector<double> inter(static_cast<std::size_t>(nx) * ny, 0.0), vol_a(inter), vol_b(inter);
  // Two column casts per (i, j), thousands of operations each.
  parallel_for_rows(nx, 1e4 * double(nx) * ny, [&](Eigen::Index begin, Eigen::Index end) {
    for (int i = int(begin); i < int(end); ++i) {
      for (int j = 0; j < ny; ++j) {
        // Offsets by irrational fractions of a cell keep the lines off mesh edges and vertices,
        // where a crossing would be counted twice or not at all.
        const double x = lo(0) + (i + 0.5 + 0.0131 * std::sqrt(2.0)) * h;
        const double y = lo(1) + (j + 0.5 + 0.0173 * std::sqrt(3.0)) * h;
        const auto ia = column_intervals(tree_a, x, y, z_lo, z_hi);
        const auto ib = column_intervals(tree_b, x, y, z_lo, z_hi);
        const std::size_t k = static_cast<std::size_t>(i) * ny + j;
        inter[k] = overlap(ia, ib);
        vol_a[k] = length(ia);
        vol_b[k] = length(ib);
      }
    }
  });
  double sa = 0.0, sb = 0.0, si = 0.0;
  for (std::size_t k = 0; k < inter.size(); ++k) sa += vol_a[k], sb += vol_b[k], si += inter[k];
  IouResult r;
  r.used = IouMethod::Grid;
  r.intersection_volume = si * h * h;
  const double uni = sa + sb - si;
  r.iou = uni > 0.0 ? si / uni : 0.0;
  return r;
}

}  // namespace

IouResult volume_iou(const TriangleMesh& A, const TriangleMesh& B, const IouOptions& options) {
  if (A.F.rows() == 0 || B.F.rows() == 0) {
    throw InputError("volume_iou: a mesh has no faces; give two closed meshes");
  }
  if (options.method != IouMethod::Grid) {
    if (const std::optional<double> vi = corefined_intersection(A, B)) {
      IouResult r;
      r.used = IouMethod::Corefine;
      r.intersection_volume = *vi;
      const double uni = volume(A) + volume(B) - *vi;
      r.iou = uni > 0.0 ? *vi / uni : 0.0;
      return r;
    }
    if (options.method == IouMethod::Corefine) {
      throw ComputeError(
          "volume_iou: corefinement needs two closed meshes without self-intersections; "
          "use the grid method");
    }
  }
  return grid_iou(A, B, options.grid);
}

double volume_iou(const TriangleMesh& A, const TriangleMesh& B) {
  return volume_iou(A, B, IouOptions{}).iou;
}

}  // namespace workspan
