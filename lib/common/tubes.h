// SPDX-License-Identifier: GPL-3.0-or-later
// Line sets as thin closed tubes: a PLY `edge` element is drawn as bare points by MeshLab and
// by VTK's PLY reader (ParaView), so every line set the experiments write also goes out as
// triangles, which every mesh viewer draws.
#pragma once

#include <Eigen/Core>

#include "mesh/mesh.h"

namespace workspan {

/// Each segment of a line set as a closed, outward-oriented prism of `sides` sides around it
/// (`sides` >= 3), capped at both ends; segments shorter than 1e-12 of the radius are left
/// out.
/// @param[in] V  #V by 3 vertex positions
/// @param[in] E  #E by 2 indices into V, one segment a row
/// @param[in] radius  the tubes' radius (V's units), > 0
/// @return 2 sides vertices and 4 (sides - 1) triangles per segment
TriangleMesh line_tubes(const Eigen::MatrixX3d& V, const Eigen::MatrixX2i& E, double radius,
                        int sides = 6);

/// A radius that keeps the tubes thin but visible: 0.15 % of the bounding-box diagonal of the
/// vertices used by the segments (1e-3 when they span nothing).
double tube_radius(const Eigen::MatrixX3d& V, const Eigen::MatrixX2i& E);

}  // namespace workspan
