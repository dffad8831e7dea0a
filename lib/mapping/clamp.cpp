// SPDX-License-Identifier: GPL-3.0-or-later
#include "mapping/clamp.h"

#include <cmath>

#include "common/error.h"
#include "common/format.h"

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

void require_landmarks_on(const MeshQuery& boundary, const Eigen::MatrixX3d& landmarks,
                          const std::string& what) {
  const Eigen::MatrixX3d& V = boundary.mesh().V;
  if (V.rows() == 0 || landmarks.rows() == 0) return;
  const double diagonal = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  const double tolerance = kLandmarkOnBoundary * diagonal;
  for (Eigen::Index i = 0; i < landmarks.rows(); ++i) {
    const Eigen::Vector3d p = landmarks.row(i).transpose();
    const double d = boundary.signed_distance(p);
    if (!(std::abs(d) <= tolerance)) {
      throw InputError(what + " is not the boundary the mapping was fitted to: slave landmark " +
                       std::to_string(i + 1) + " (" + format_g(p.x(), 6) + ", " +
                       format_g(p.y(), 6) + ", " + format_g(p.z(), 6) + ") lies " +
                       format_g(std::abs(d), 3) + " m " + (d > 0.0 ? "outside" : "inside") +
                       " it, where the landmarks lie on it (within " + format_g(tolerance, 3) +
                       " m)");
    }
  }
}

}  // namespace workspan
