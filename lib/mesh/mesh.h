// SPDX-License-Identifier: GPL-3.0-or-later
// The triangle mesh every stage exchanges: plain Eigen matrices.
//
// lib/mesh/ holds the mesh type, its validity check (mesh/check.h), the prepared queries on a
// mesh (mesh/query.h) and the primitive shapes (mesh/primitives.h), in the core library: its
// headers use Eigen and std only, and nothing in it uses CGAL (that stays inside the .cpp
// files of boundary/ and landmarks/).
#pragma once

#include <Eigen/Core>

namespace workspan {

/// A triangle mesh. Boundaries are closed, manifold and outward-oriented (counter-clockwise
/// seen from outside); other meshes (rays, read files) need not be.
struct TriangleMesh {
  Eigen::MatrixX3d V;  ///< #V by 3 vertex positions (metres)
  Eigen::MatrixX3i F;  ///< #F by 3 vertex indices into V, one triangle a row
};

}  // namespace workspan
