// SPDX-License-Identifier: GPL-3.0-or-later
// Regularized 3D alpha shape (CGAL Alpha_shape_3) as a closed triangle mesh.
//
// CGAL's alpha is a SQUARED radius (PCL's ConcaveHull alpha is a radius). The regularized
// shape keeps only the tetrahedra whose circumsphere radius^2 <= alpha (plus what they need),
// so its boundary is the set of REGULAR facets. At exactly find_optimal_alpha(1) the shape
// can touch itself at an edge or a vertex (non-manifold), so the default takes a safety
// factor above it and doubles alpha until the facets form one closed manifold piece.
#include <CGAL/Alpha_shape_3.h>
#include <CGAL/Alpha_shape_cell_base_3.h>
#include <CGAL/Alpha_shape_vertex_base_3.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "boundary/boundary.h"
#include "common/csv.h"
#include "common/error.h"
#include "mesh/exact/measures.h"

namespace workspan {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Alpha_shape_vertex_base_3<Kernel>;
using Fb = CGAL::Alpha_shape_cell_base_3<Kernel>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Fb>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds, CGAL::Fast_location>;
using AlphaShape = CGAL::Alpha_shape_3<Delaunay>;
using Point = Kernel::Point_3;

/// The REGULAR facets at the current alpha, each oriented away from its interior cell.
TriangleMesh boundary_facets(const AlphaShape& as) {
  std::vector<AlphaShape::Facet> facets;
  as.get_alpha_shape_facets(std::back_inserter(facets), AlphaShape::REGULAR);
  std::unordered_map<const void*, int> index_of;
  std::vector<Point> points;
  std::vector<Eigen::RowVector3i> tris;
  tris.reserve(facets.size());
  for (AlphaShape::Facet f : facets) {
    if (as.classify(f.first) != AlphaShape::INTERIOR) f = as.mirror_facet(f);
    const auto cell = f.first;
    const int i = f.second;
    Eigen::RowVector3i tri;
    for (int k = 0; k < 3; ++k) {
      const auto v = cell->vertex((i + 1 + k) & 3);
      const auto [it, fresh] = index_of.emplace(&*v, static_cast<int>(points.size()));
      if (fresh) points.push_back(v->point());
      tri(k) = it->second;
    }
    // Outward: the facet's normal points away from the cell's fourth vertex.
    const Point& opposite = cell->vertex(i)->point();
    if (CGAL::orientation(points[tri(0)], points[tri(1)], points[tri(2)], opposite) ==
        CGAL::POSITIVE) {
      std::swap(tri(1), tri(2));
    }
    tris.push_back(tri);
  }
  // CGAL hands the facets over in the order of its cells in memory, which differs from run to
  // run when the heap does (the Python module's, a second call in one process): number the
  // vertices in lexicographic order of their coordinates (distinct: they are the input's
  // distinct points) and sort the faces, each starting at its smallest vertex (orientation
  // kept), so that the same samples give the same mesh file every time.
  std::vector<int> order(points.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  const auto key = [&](int k) {
    const Point& p = points[static_cast<std::size_t>(k)];
    return std::array<double, 3>{p.x(), p.y(), p.z()};
  };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b); });
  std::vector<int> rank(points.size());
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t r = 0; r < order.size(); ++r) {
    rank[static_cast<std::size_t>(order[r])] = static_cast<int>(r);
    const Point& p = points[static_cast<std::size_t>(order[r])];
    m.V.row(static_cast<Eigen::Index>(r)) << p.x(), p.y(), p.z();
  }
  for (Eigen::RowVector3i& t : tris) {
    for (int k = 0; k < 3; ++k) t(k) = rank[static_cast<std::size_t>(t(k))];
    int first = 0;  // rotate (an even permutation: the orientation stays)
    for (int k = 1; k < 3; ++k)
      if (t(k) < t(first)) first = k;
    t = Eigen::RowVector3i(t(first), t((first + 1) % 3), t((first + 2) % 3));
  }
  std::sort(tris.begin(), tris.end(), [](const Eigen::RowVector3i& a, const Eigen::RowVector3i& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  m.F.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (std::size_t k = 0; k < tris.size(); ++k) m.F.row(static_cast<Eigen::Index>(k)) = tris[k];
  return m;
}

}  // namespace

void alpha_shape_boundary(const Eigen::MatrixX3d& P, const BoundaryOptions& options,
                          Boundary& out) {
  if (options.alpha < 0.0 || std::isnan(options.alpha)) {
    throw InputError("alpha must be a positive squared radius (m^2), got " +
                     format_double(options.alpha));
  }
  std::vector<Point> points(static_cast<std::size_t>(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i) points[i] = Point(P(i, 0), P(i, 1), P(i, 2));
  AlphaShape as(points.begin(), points.end(), 0.0, AlphaShape::REGULARIZED);
  const auto optimal = as.find_optimal_alpha(1);
  if (optimal == as.alpha_end()) {
    throw ComputeError(
        "the alpha shape has no alpha value giving one solid component "
        "(degenerate samples?); use " +
        param("boundary.method") + " alpha-wrap");
  }
  out.optimal_alpha = *optimal;
  const bool automatic = options.alpha == 0.0;
  double alpha = automatic ? options.alpha_safety * out.optimal_alpha : options.alpha;
  std::ostringstream notes;
  for (int attempt = 0;; ++attempt) {
    as.set_alpha(alpha);
    const auto components = as.number_of_solid_components(alpha);
    TriangleMesh mesh = boundary_facets(as);
    if (mesh.F.rows() == 0) {
      throw ComputeError("alpha " + format_double(alpha) +
                         " m^2 is so small that the alpha shape is empty; use " +
                         param("boundary.alpha") + " >= " + format_double(out.optimal_alpha) +
                         " (one solid component), or leave it "
                         "out for the default");
    }
    if (components > 1) {
      // CGAL's optimal alpha for one solid component can still leave several at a larger
      // alpha on sparse samples (a 20 s recording of the container at 200 Hz: 2 pieces at 8x
      // the optimum), so the default doubles alpha here too.
      if (!automatic || attempt == 8) {
        throw ComputeError(
            "alpha " + format_double(alpha) + " m^2 splits the alpha shape into " +
            std::to_string(components) + " pieces; use a larger " + param("boundary.alpha") +
            " (CGAL's smallest for one solid component: " + format_double(out.optimal_alpha) +
            " m^2) or " + param("boundary.method") + " alpha-wrap");
      }
      notes << "alpha " << format_double(alpha) << " split the shape into " << components
            << " pieces, doubled; ";
      alpha *= 2.0;
      continue;
    }
    const MeshCheck check = check_mesh(mesh);
    if (check.ok()) {
      out.mesh = std::move(mesh);
      break;
    }
    if (!automatic || attempt == 8) {
      throw ComputeError("the alpha shape at alpha " + format_double(alpha) +
                         " m^2 is not a closed manifold (" + check.message + "); use a larger " +
                         param("boundary.alpha") +
                         " (optimal for one piece: " + format_double(out.optimal_alpha) +
                         " m^2) or " + param("boundary.method") + " alpha-wrap");
    }
    notes << "alpha " << format_double(alpha) << " gave a non-manifold shape (" << check.message
          << "), doubled; ";
    alpha *= 2.0;
  }
  out.alpha = alpha;
  out.notes = notes.str();
}

}  // namespace workspan
