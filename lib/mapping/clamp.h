// SPDX-License-Identifier: GPL-3.0-or-later
// Keeping mapped positions inside the slave workspace.
//
// A thin plate spline extrapolates: a master position beyond the recorded workspace (or a
// landmark set that does not cover it) can send the slave outside the object. BoundaryClamp
// answers "is this point inside the slave boundary?" and "what is the closest boundary
// point?" in the core library (Eigen only), so a controller can clamp in its 1 kHz loop:
// queries walk a bounding-volume hierarchy and allocate nothing.
//
// Inside/outside comes from the sign of the distance along the angle-weighted pseudo-normal
// of the closest feature (Baerentzen and Aanaes, 2005), exact for closed, manifold,
// outward-oriented meshes.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "mesh/mesh.h"

namespace workspan {

class BoundaryClamp {
 public:
  /// @param[in] boundary  closed, manifold, outward-oriented triangle mesh (the slave
  ///                      workspace). Throws InputError when it has no faces or an edge is
  ///                      not shared by exactly two faces. A mesh from outside should pass
  ///                      require_enclosing_boundary (mesh/check.h) first.
  explicit BoundaryClamp(const TriangleMesh& boundary);

  /// Signed distance from `p` to the boundary surface (negative inside), and the closest
  /// surface point in `closest` when it is not null. No heap allocation.
  double signed_distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest = nullptr) const;

  /// True when `p` lies inside or on the boundary.
  bool contains(const Eigen::Vector3d& p) const { return signed_distance(p) <= 0.0; }

  /// `p` itself when inside, else the closest point of the boundary surface.
  Eigen::Vector3d clamp(const Eigen::Vector3d& p) const;

  /// Clamp every row: #P by 3 in, #P by 3 out; `moved` (if not null) gets how many rows moved.
  Eigen::MatrixX3d clamp(const Eigen::MatrixX3d& P, Eigen::Index* moved = nullptr) const;

  const TriangleMesh& mesh() const { return mesh_; }

 private:
  struct Node {
    Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  // bounding box
    int first = 0, count = 0;   // leaf: faces order_[first, first+count); inner: count = 0
    int left = -1, right = -1;  // children (inner nodes)
  };
  int build(int first, int count, int depth);
  void closest_in_face(int f, const Eigen::Vector3d& p, double& best_d2,
                       Eigen::Vector3d& best_point, Eigen::Vector3d& best_normal) const;

  TriangleMesh mesh_;
  std::vector<Node> nodes_;
  std::vector<int> order_;                      // face indices, grouped by leaf
  std::vector<Eigen::Vector3d> face_normal_;    // unit
  std::vector<Eigen::Vector3d> vertex_normal_;  // angle-weighted pseudo-normals
  std::vector<Eigen::Vector3d> edge_normal_;    // per face edge (3 per face): sum of the two faces
  std::vector<Eigen::Vector3d> centroid_;
};

}  // namespace workspan
