// SPDX-License-Identifier: GPL-3.0-or-later
#include "mapping/clamp.h"

namespace workspan {

BoundaryClamp::BoundaryClamp(const TriangleMesh& boundary)
    : MeshQuery(boundary, MeshQueryOptions{true, "the slave boundary mesh"}) {}

Eigen::Vector3d clamp_onto(const MeshQuery& boundary, const Eigen::Vector3d& p) {
  Eigen::Vector3d q;
  return boundary.signed_distance(p, &q) > 0.0 ? q : p;
}

Eigen::MatrixX3d clamp_onto(const MeshQuery& boundary, const Eigen::MatrixX3d& P,
                            Eigen::Index* moved) {
  Eigen::MatrixX3d out(P.rows(), 3);
  Eigen::Index count = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    Eigen::Vector3d q;
    const Eigen::Vector3d p = P.row(i);
    if (boundary.signed_distance(p, &q) > 0.0) {
      out.row(i) = q;
      ++count;
    } else {
      out.row(i) = p;
    }
  }
  if (moved != nullptr) *moved = count;
  return out;
}

}  // namespace workspan
