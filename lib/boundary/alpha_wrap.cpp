// SPDX-License-Identifier: GPL-3.0-or-later
// CGAL 3D alpha wrapping (CGAL 5.5) of the sample points.
//
// The wrap is watertight, manifold and encloses every sample (it stays at distance `offset`
// outside them); it carves concavities wider than about alpha (a radius here, not squared)
// but, wrapping from outside, never makes inner voids. Its cost grows steeply as alpha and
// offset shrink, and an alpha below the sample spacing lets the wrap slip between samples.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/alpha_wrap_3.h>

#include <cmath>
#include <vector>

#include "boundary/boundary.h"
#include "boundary/measures.h"
#include "common/csv.h"
#include "common/error.h"

namespace workspan {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

double positive_or(double absolute, double fraction, double diagonal, const char* what) {
  if (std::isnan(absolute) || absolute < 0.0 || std::isnan(fraction) || fraction <= 0.0) {
    throw InputError(std::string("alpha-wrap ") + what + " must be positive, got " +
                     format_double(absolute > 0.0 || std::isnan(absolute) ? absolute : fraction));
  }
  return absolute > 0.0 ? absolute : fraction * diagonal;
}

}  // namespace

void alpha_wrap_boundary(const Eigen::MatrixX3d& P, const BoundaryOptions& options, Boundary& out) {
  const double diagonal = bounding_box_diagonal(P);
  if (!(diagonal > 0.0) || !std::isfinite(diagonal)) {
    throw InputError("the samples span no volume (bounding-box diagonal " +
                     format_double(diagonal) + " m); alpha-wrap needs samples spread in 3D");
  }
  const double alpha =
      positive_or(options.wrap_alpha, options.wrap_alpha_fraction, diagonal, "alpha");
  const double offset =
      positive_or(options.wrap_offset, options.wrap_offset_fraction, diagonal, "offset");
  // Each wrap cell is about alpha across; below diagonal / 2000 the Delaunay refinement needs
  // billions of cells: refuse before running out of memory.
  if (alpha < diagonal / 2000.0 || offset < diagonal / 1e6) {
    throw InputError("alpha-wrap alpha " + format_double(alpha) + " m / offset " +
                     format_double(offset) + " m is too small for a " + format_double(diagonal) +
                     " m workspace (the wrap would not finish); use alpha >= " +
                     format_double(diagonal / 2000.0) +
                     " m and offset >= " + format_double(diagonal / 1e6) + " m");
  }
  // Above these the wrap is the samples' hull blown up to a size where CGAL's refinement
  // never ends (offset 1e20) or divides by zero (an infinite offset).
  if (!(alpha <= 10.0 * diagonal) || !(offset <= diagonal)) {
    throw InputError("alpha-wrap alpha " + format_double(alpha) + " m / offset " +
                     format_double(offset) + " m is too large for a " + format_double(diagonal) +
                     " m workspace; use alpha <= " + format_double(10.0 * diagonal) +
                     " m (10 diagonals) and offset <= " + format_double(diagonal) +
                     " m (1 diagonal)");
  }
  std::vector<Point> points(static_cast<std::size_t>(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i) points[i] = Point(P(i, 0), P(i, 1), P(i, 2));
  Mesh wrap;
  CGAL::alpha_wrap_3(points, alpha, offset, wrap);
  if (wrap.number_of_faces() == 0) {
    throw ComputeError("alpha wrap produced an empty surface; use a larger --alpha");
  }
  wrap.collect_garbage();
  TriangleMesh& m = out.mesh;
  m.V.resize(static_cast<Eigen::Index>(wrap.number_of_vertices()), 3);
  for (const Mesh::Vertex_index v : wrap.vertices()) {
    const Point& p = wrap.point(v);
    m.V.row(static_cast<Eigen::Index>(v.idx())) << p.x(), p.y(), p.z();
  }
  m.F.resize(static_cast<Eigen::Index>(wrap.number_of_faces()), 3);
  Eigen::Index row = 0;
  for (const Mesh::Face_index f : wrap.faces()) {
    int k = 0;
    for (const Mesh::Vertex_index v : vertices_around_face(wrap.halfedge(f), wrap)) {
      if (k < 3) m.F(row, k) = static_cast<int>(v.idx());
      ++k;
    }
    if (k != 3) throw ComputeError("alpha wrap returned a face that is not a triangle");
    ++row;
  }
  if (volume(m) < 0.0) m.F.col(1).swap(m.F.col(2));
  out.alpha = alpha;
  out.offset = offset;
}

}  // namespace workspan
