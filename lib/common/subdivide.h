// SPDX-License-Identifier: GPL-3.0-or-later
// Refining a triangle mesh so that a nonlinear map of it can be measured.
//
// The image of a boundary under g (the mapped master boundary) is curved where g is not
// affine; mapping only the vertices of a coarse hull and keeping its faces measures the chords,
// not the surface (a 76-vertex hull mapped this way loses a third of its volume). Splitting
// every triangle first makes the chords short.
#pragma once

#include <Eigen/Core>

#include "common/mesh.h"

namespace workspan {

/// Midpoint subdivision (each triangle into 4, new vertices at edge midpoints), repeated
/// while the longest edge is longer than `max_edge` and the next level stays within
/// `max_faces`. Keeps closedness, manifoldness and orientation; vertices of `mesh` keep
/// their indices (new ones follow).
/// @param[in] mesh      #V by 3 vertices, #F by 3 faces
/// @param[in] max_edge  longest edge wanted (mesh units), > 0
TriangleMesh subdivide(const TriangleMesh& mesh, double max_edge, Eigen::Index max_faces = 200000);

}  // namespace workspan
