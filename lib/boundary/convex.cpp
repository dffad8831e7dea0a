// SPDX-License-Identifier: GPL-3.0-or-later
// The 3D convex hull C of the samples (eq. 9), by Qhull (default) or CGAL's convex_hull_3.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstdio>
#include <memory>
#include <unordered_map>
#include <vector>

#include "boundary/boundary.h"
#include "common/error.h"
#include "mesh/exact/measures.h"

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace workspan {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

TriangleMesh hull_cgal(const Eigen::MatrixX3d& P) {
  // CGAL 5.5's convex_hull_3 corrupts memory on repeated points (a double erase in its
  // quickhull, CGAL issue #6543): it gets each distinct point once.
  std::vector<Point> points(static_cast<std::size_t>(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i) points[i] = Point(P(i, 0), P(i, 1), P(i, 2));
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 4) {
    throw InputError("the samples hold only " + std::to_string(points.size()) +
                     " distinct points; a convex hull needs at least 4 spanning 3D");
  }
  // Into a Surface_mesh, whose indices are valid once its garbage is collected (the
  // polygon-soup output of convex_hull_3 gives faces indexing past its vertex list).
  Mesh hull;
  CGAL::convex_hull_3(points.begin(), points.end(), hull);
  hull.collect_garbage();
  if (hull.number_of_faces() < 4 || !CGAL::is_closed(hull)) {
    throw InputError(
        "the samples are coplanar, so they have no 3D convex hull; give samples "
        "spanning 3D");
  }
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(hull.number_of_vertices()), 3);
  for (const Mesh::Vertex_index v : hull.vertices()) {
    const Point& p = hull.point(v);
    m.V.row(static_cast<Eigen::Index>(v.idx())) << p.x(), p.y(), p.z();
  }
  std::vector<std::array<int, 3>> faces;
  for (const Mesh::Face_index f : hull.faces()) {
    std::vector<int> around;
    for (const Mesh::Vertex_index v : vertices_around_face(hull.halfedge(f), hull))
      around.push_back(static_cast<int>(v.idx()));
    for (std::size_t k = 1; k + 1 < around.size(); ++k)  // convex faces: a fan is exact
      faces.push_back({around[0], around[k], around[k + 1]});
  }
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) m.F(static_cast<Eigen::Index>(f), k) = faces[f][k];
  }
  return m;
}

/// Qhull's state, freed however we leave.
struct QhullRun {
  qhT qh;
  FILE* err = nullptr;
  QhullRun() {
    err = std::fopen("/dev/null", "w");  // Qhull prints its reports; we raise our own errors
    qh_zero(&qh, err);
  }
  ~QhullRun() {
    qh_freeqhull(&qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(&qh, &curlong, &totlong);
    if (err != nullptr) std::fclose(err);
  }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;
};

TriangleMesh hull_qhull(const Eigen::MatrixX3d& P) {
  // Qhull wants row-major coordinates; Eigen's MatrixX3d is column-major.
  std::vector<coordT> coords(static_cast<std::size_t>(3 * P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    for (int c = 0; c < 3; ++c) coords[static_cast<std::size_t>(3 * i + c)] = P(i, c);
  }
  QhullRun run;
  qhT* qh = &run.qh;
  char command[] = "qhull Qt";  // Qt: triangulated facets
  const int status = qh_new_qhull(qh, 3, static_cast<int>(P.rows()), coords.data(), False, command,
                                  nullptr, run.err);
  if (status != 0) {
    throw InputError("Qhull could not build the convex hull (error " + std::to_string(status) +
                     "): the samples are probably coplanar or nearly so; give samples "
                     "spanning 3D");
  }
  std::unordered_map<int, int> index_of;
  std::vector<int> point_ids;
  std::vector<std::array<int, 3>> faces;
  facetT* facet;
  FORALLfacets {
    if (facet->degenerate || facet->redundant) continue;  // merged away by Qt's triangulation
    std::array<int, 3> tri{};
    int k = 0;
    vertexT *vertex, **vertexp;
    FOREACHvertex_(facet->vertices) {
      if (k == 3) break;
      const int id = qh_pointid(qh, vertex->point);
      const auto [it, fresh] = index_of.emplace(id, static_cast<int>(point_ids.size()));
      if (fresh) point_ids.push_back(id);
      tri[k++] = it->second;
    }
    if (k != 3) continue;
    // Orient by Qhull's outward facet normal rather than by its vertex-order convention.
    const Eigen::Vector3d a = P.row(point_ids[tri[0]]), b = P.row(point_ids[tri[1]]),
                          c = P.row(point_ids[tri[2]]);
    const Eigen::Vector3d n(facet->normal[0], facet->normal[1], facet->normal[2]);
    if ((b - a).cross(c - a).dot(n) < 0.0) std::swap(tri[1], tri[2]);
    faces.push_back(tri);
  }
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(point_ids.size()), 3);
  for (std::size_t i = 0; i < point_ids.size(); ++i) {
    m.V.row(static_cast<Eigen::Index>(i)) = P.row(point_ids[i]);
  }
  m.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) m.F(static_cast<Eigen::Index>(f), k) = faces[f][k];
  }
  return m;
}

}  // namespace

TriangleMesh convex_hull(const Eigen::MatrixX3d& P, HullEngine engine) {
  if (P.rows() < 4) {
    throw InputError("a convex hull needs at least 4 samples, got " + std::to_string(P.rows()));
  }
  TriangleMesh m = engine == HullEngine::Qhull ? hull_qhull(P) : hull_cgal(P);
  if (volume(m) < 0.0) m.F.col(1).swap(m.F.col(2));
  return m;
}

}  // namespace workspan
