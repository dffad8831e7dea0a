// SPDX-License-Identifier: GPL-3.0-or-later
// The measures that search a mesh: inside tests, closest points, Hausdorff distance
// (CGAL AABB tree; queries run in parallel, common/parallel.h, the tree being read-only once
// built).
#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <random>

#include "boundary/measures.h"
#include "common/error.h"
#include "common/parallel.h"

namespace workspan {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

/// `mesh` as a CGAL Surface_mesh. Throws ComputeError when a face cannot be added (an edge
/// or vertex that is not manifold), since the searches below need a proper surface.
Mesh to_surface_mesh(const TriangleMesh& mesh) {
  Mesh sm;
  sm.reserve(static_cast<Mesh::size_type>(mesh.V.rows()), 0,
             static_cast<Mesh::size_type>(mesh.F.rows()));
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    sm.add_vertex(Point(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)));
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const auto v = [&](int k) {
      return Mesh::Vertex_index(static_cast<Mesh::size_type>(mesh.F(f, k)));
    };
    if (sm.add_face(v(0), v(1), v(2)) == Mesh::null_face()) {
      throw ComputeError("mesh face " + std::to_string(f) +
                         " makes the surface non-manifold or inconsistently oriented; use a "
                         "closed manifold boundary (e.g. " +
                         param("boundary.method") + " alpha-wrap)");
    }
  }
  return sm;
}

Point to_point(const Eigen::MatrixX3d& P, Eigen::Index i) {
  return Point(P(i, 0), P(i, 1), P(i, 2));
}

/// body(i) for every i in [0, n), on the threads of common/threads.h (a tree query is
/// thousands of operations).
void parallel_rows(Eigen::Index n, const std::function<void(Eigen::Index)>& body) {
  parallel_for_rows(n, 2000.0 * double(n), [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index i = begin; i < end; ++i) body(i);
  });
}

double one_sided(const TriangleMesh& A, const Tree& treeB, int samples) {
  const Eigen::MatrixX3d S = surface_samples(A, samples);
  std::vector<double> d2(static_cast<std::size_t>(S.rows()));
  parallel_rows(S.rows(), [&](Eigen::Index i) {
    d2[static_cast<std::size_t>(i)] = treeB.squared_distance(to_point(S, i));
  });
  return d2.empty() ? 0.0 : std::sqrt(*std::max_element(d2.begin(), d2.end()));
}

}  // namespace

Eigen::MatrixX3d surface_samples(const TriangleMesh& mesh, int count) {
  const Eigen::Index nf = mesh.F.rows();
  std::vector<double> cumulative(static_cast<std::size_t>(nf));
  double total = 0.0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0));
    const Eigen::Vector3d b = mesh.V.row(mesh.F(f, 1));
    const Eigen::Vector3d c = mesh.V.row(mesh.F(f, 2));
    total += (b - a).cross(c - a).norm();
    cumulative[static_cast<std::size_t>(f)] = total;
  }
  Eigen::MatrixX3d S(mesh.V.rows() + (total > 0.0 ? count : 0), 3);
  S.topRows(mesh.V.rows()) = mesh.V;
  if (total <= 0.0) return S;
  std::mt19937_64 rng(20260101);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int s = 0; s < count; ++s) {
    const double pick = unit(rng) * total;
    const auto f = static_cast<Eigen::Index>(std::min<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(),
        cumulative.size() - 1));
    double u = unit(rng), v = unit(rng);
    if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;  // fold the square onto the triangle
    const Eigen::RowVector3d a = mesh.V.row(mesh.F(f, 0));
    S.row(mesh.V.rows() + s) =
        a + u * (mesh.V.row(mesh.F(f, 1)) - a) + v * (mesh.V.row(mesh.F(f, 2)) - a);
  }
  return S;
}

std::vector<bool> inside(const TriangleMesh& mesh, const Eigen::MatrixX3d& P) {
  const Mesh sm = to_surface_mesh(mesh);
  const CGAL::Side_of_triangle_mesh<Mesh, Kernel> side(sm);
  std::vector<char> flags(static_cast<std::size_t>(P.rows()), 0);
  parallel_rows(P.rows(), [&](Eigen::Index i) {
    flags[static_cast<std::size_t>(i)] = side(to_point(P, i)) != CGAL::ON_UNBOUNDED_SIDE;
  });
  return std::vector<bool>(flags.begin(), flags.end());
}

double fraction_inside(const TriangleMesh& mesh, const Eigen::MatrixX3d& P) {
  if (P.rows() == 0) return 0.0;
  const std::vector<bool> in = inside(mesh, P);
  return static_cast<double>(std::count(in.begin(), in.end(), true)) /
         static_cast<double>(P.rows());
}

Eigen::MatrixX3d closest_points(const TriangleMesh& mesh, const Eigen::MatrixX3d& P) {
  const Mesh sm = to_surface_mesh(mesh);
  Tree tree(faces(sm).first, faces(sm).second, sm);
  tree.accelerate_distance_queries();
  Eigen::MatrixX3d C(P.rows(), 3);
  parallel_rows(P.rows(), [&](Eigen::Index i) {
    const Point c = tree.closest_point(to_point(P, i));
    C.row(i) << c.x(), c.y(), c.z();
  });
  return C;
}

double hausdorff_distance(const TriangleMesh& A, const TriangleMesh& B, int samples_per_mesh) {
  const Mesh a = to_surface_mesh(A);
  const Mesh b = to_surface_mesh(B);
  Tree tree_a(faces(a).first, faces(a).second, a);
  Tree tree_b(faces(b).first, faces(b).second, b);
  tree_a.accelerate_distance_queries();
  tree_b.accelerate_distance_queries();
  return std::max(one_sided(A, tree_b, samples_per_mesh), one_sided(B, tree_a, samples_per_mesh));
}

}  // namespace workspan
