// SPDX-License-Identifier: GPL-3.0-or-later
// Closed, outward-oriented meshes made of voxels, for the tests: any union of voxels and a
// C-shape whose median lies in its hollow. Boxes, icospheres, cylinders and the other
// primitives come from mesh/primitives.h, the analytic shapes from support/shapes.h.
#pragma once

#include <Eigen/Core>
#include <functional>

#include "mesh/mesh.h"

namespace workspan::test {

/// The boundary of a union of unit voxels (i, j, k) in [0, n)^3 for which filled(i, j, k),
/// scaled by `voxel` (metres) and shifted by `offset`: each face between a filled and an
/// empty voxel becomes two outward triangles. Closed and manifold as long as no two filled
/// voxels touch only along an edge or at a corner.
TriangleMesh voxel_solid(int n, const std::function<bool(int, int, int)>& filled,
                         double voxel = 1.0,
                         const Eigen::Vector3d& offset = Eigen::Vector3d::Zero());

/// A thick C in the x-z plane, extruded along y: a 6 x 6 ring of voxels, 1 voxel thick,
/// open on the +x side, 2 voxels deep. Its hollow holds the per-axis median of its vertices.
TriangleMesh c_shape(double voxel = 0.1);

}  // namespace workspan::test
