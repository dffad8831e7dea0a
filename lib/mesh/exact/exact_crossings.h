// SPDX-License-Identifier: GPL-3.0-or-later
// The crossings of a segment with a triangle mesh by CGAL's exact predicates: what the
// landmark rays (landmarks/ray_cast.h) ask when the prepared query (mesh/query.h) cannot
// certify a segment (it runs through an edge, a vertex or a face's plane). Exact predicates
// find a segment through a shared edge in at least one of the edge's triangles, so no ray
// slips through a closed boundary between two triangles. CGAL's AABB tree over the triangles
// of non-zero area is built on the first query (inside the .cpp file); most rays never need it.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "mesh/mesh.h"

namespace workspan {

class ExactCrossings {
 public:
  /// Keeps the faces of `mesh` of non-zero area (CGAL's exact collinearity test). Throws
  /// InputError when there is none.
  explicit ExactCrossings(const TriangleMesh& mesh);
  ~ExactCrossings();
  ExactCrossings(ExactCrossings&&) noexcept;
  ExactCrossings& operator=(ExactCrossings&&) noexcept;

  /// The rows of the mesh's faces of non-zero area, in order.
  const std::vector<Eigen::Index>& faces() const;

  /// Appends to `t` the distance along `u` (unit) from `origin` of every crossing of the
  /// segment origin + s u, s in [0, length], with a face: a crossing point at its distance, a
  /// stretch of the segment lying in a face's plane at its far end. Unsorted; a crossing
  /// through an edge or a vertex is reported by every face there. Thread-safe.
  void crossing_distances(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, double length,
                          std::vector<double>& t) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace workspan
