// SPDX-License-Identifier: GPL-3.0-or-later
// Keeping mapped positions inside the slave workspace.
//
// A thin plate spline extrapolates: a master position beyond the recorded workspace (or a
// landmark set that does not cover it) can send the slave outside the object. BoundaryClamp
// answers "is this point inside the slave boundary?" and "what is the closest boundary
// point?" in the core library (Eigen only), so a controller can clamp in its 1 kHz loop:
// queries walk a bounding-volume hierarchy and allocate nothing.
//
// It is the prepared mesh query of the slave boundary (mesh/query.h: signed distance along
// the angle-weighted pseudo-normals, closest points, segment crossings) with the clamp on
// top; a MeshQuery built elsewhere is used the same way through clamp_onto().
#pragma once

#include <Eigen/Core>
#include <string>

#include "mesh/mesh.h"
#include "mesh/query.h"

namespace workspan {

/// `p` itself when `boundary` contains it, else the closest point of its surface.
Eigen::Vector3d clamp_onto(const MeshQuery& boundary, const Eigen::Vector3d& p);

/// Clamp every row: #P by 3 in, #P by 3 out; `moved` (if not null) gets how many rows moved.
Eigen::MatrixX3d clamp_onto(const MeshQuery& boundary, const Eigen::MatrixX3d& P,
                            Eigen::Index* moved = nullptr);

class BoundaryClamp : public MeshQuery {
 public:
  /// @param[in] boundary  closed, manifold, outward-oriented triangle mesh (the slave
  ///                      workspace). Throws InputError when it has no faces or an edge is
  ///                      not shared by exactly two faces. A mesh from outside should pass
  ///                      require_enclosing_boundary (mesh/check.h) first.
  explicit BoundaryClamp(const TriangleMesh& boundary);

  /// True when `p` lies inside or on the boundary.
  bool contains(const Eigen::Vector3d& p) const { return inside(p); }

  /// `p` itself when inside, else the closest point of the boundary surface.
  Eigen::Vector3d clamp(const Eigen::Vector3d& p) const { return clamp_onto(*this, p); }

  /// Clamp every row: #P by 3 in, #P by 3 out; `moved` (if not null) gets how many rows moved.
  Eigen::MatrixX3d clamp(const Eigen::MatrixX3d& P, Eigen::Index* moved = nullptr) const {
    return clamp_onto(*this, P, moved);
  }
};

/// How far, relative to the diagonal of its bounding box, a slave landmark may lie from the
/// slave boundary a mapping file carries: the landmarks were cast on that boundary, and the
/// maps `workspan map` writes have them on it within 8e-13 of the diagonal (54 maps: both
/// presets, every boundary and landmark method and model, --slave-boundary).
inline constexpr double kLandmarkOnBoundary = 1e-9;

/// Throws InputError when a row of `landmarks` (a mapping's slave landmarks, metres) lies
/// farther than kLandmarkOnBoundary times the diagonal of `boundary` from its surface: a
/// boundary that is not the one the mapping was fitted to (moved, scaled or replaced), which
/// the clamp would clamp onto. The message names `what` (the boundary), the landmark and its
/// distance.
void require_landmarks_on(const MeshQuery& boundary, const Eigen::MatrixX3d& landmarks,
                          const std::string& what);

}  // namespace workspan
