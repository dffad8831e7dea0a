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

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "boundary/boundary.h"
#include "common/csv.h"
#include "common/error.h"
#include "mesh/exact/measures.h"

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
  // Each position once, in the order of its first sample: the wrap's oracle sorts the points
  // into a k-d tree of buckets of 10, and more than 10 samples at one position can never be
  // split apart, so its build recurses until the stack overflows (a 45 s healthy-arm recording
  // holds such runs: `workspan simulate --scenario healthy --seed 7 --truth T.ply` crashed).
  // Repeated positions do not change the wrap: it depends on the set of points only.
  std::vector<Point> points;
  points.reserve(static_cast<std::size_t>(P.rows()));
  {
    std::vector<Eigen::Index> order(static_cast<std::size_t>(P.rows()));
    std::iota(order.begin(), order.end(), Eigen::Index(0));
    const auto less = [&](Eigen::Index a, Eigen::Index b) {
      for (int c = 0; c < 3; ++c)
        if (P(a, c) != P(b, c)) return P(a, c) < P(b, c);
      return a < b;
    };
    std::sort(order.begin(), order.end(), less);
    std::vector<char> keep(static_cast<std::size_t>(P.rows()), 0);
    for (std::size_t k = 0; k < order.size(); ++k)
      keep[std::size_t(order[k])] = k == 0 || P.row(order[k]) != P.row(order[k - 1]);
    for (Eigen::Index i = 0; i < P.rows(); ++i)
      if (keep[std::size_t(i)]) points.emplace_back(P(i, 0), P(i, 1), P(i, 2));
  }
  Mesh wrap;
  CGAL::alpha_wrap_3(points, alpha, offset, wrap);
  if (wrap.number_of_faces() == 0) {
    throw ComputeError(std::string("alpha wrap produced an empty surface; use a larger ") +
                       param("boundary.wrap_alpha"));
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
