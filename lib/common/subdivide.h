// SPDX-License-Identifier: GPL-3.0-or-later
// Refining a triangle mesh so that a nonlinear map of it can be measured.
//
// The image of a boundary under g (the mapped master boundary) is curved where g is not
// affine; mapping only the vertices of a coarse hull and keeping its faces measures the chords,
// not the surface (a 76-vertex hull mapped this way loses a third of its volume). Splitting
// every triangle first makes the chords short.
#pragma once

#include <Eigen/Core>
#include <functional>

#include "mesh/mesh.h"

namespace workspan {

/// Midpoint subdivision (each triangle into 4, new vertices at edge midpoints), repeated
/// while the longest edge is longer than `max_edge` and the next level stays within
/// `max_faces`. Keeps closedness, manifoldness and orientation; vertices of `mesh` keep
/// their indices (new ones follow).
/// @param[in] mesh      #V by 3 vertices, #F by 3 faces
/// @param[in] max_edge  longest edge wanted (mesh units), > 0
TriangleMesh subdivide(const TriangleMesh& mesh, double max_edge, Eigen::Index max_faces = 200000);

}  // namespace workspan

namespace workspan {

/// Refine `mesh` where a map stretches or bends it: every edge whose image under `image_of` is
/// longer than `max_image_edge`, or (max_deviation > 0) whose midpoint's image lies farther
/// than `max_deviation` from the midpoint of its image (the chord), is split at its midpoint
/// (in the mesh's own space), and each triangle
/// is split into 2, 3 or 4 according to how many of its edges were split, so neighbours stay
/// conforming (no T-junctions) and orientation is kept. Repeated until no image edge is longer,
/// the next round would pass `max_faces`, or after `kMaxRefineRounds` rounds: where the map is
/// very anisotropic, the split of one edge can leave a new edge of the same image length (a
/// midpoint joined to the opposite vertex), a few per round without end, and each round costs
/// a pass over the whole mesh.
constexpr int kMaxRefineRounds = 16;
/// @param[in] image_of  #P by 3 -> #P by 3, the map applied to a batch of points
/// @param[out] image    #V by 3 images of the returned mesh's vertices
/// The bend test maps the midpoint of every edge once (an edge that passes is not looked at
/// again), so it costs about one evaluation per edge of the result.
TriangleMesh refine_by_image(
    const TriangleMesh& mesh,
    const std::function<Eigen::MatrixX3d(const Eigen::MatrixX3d&)>& image_of, double max_image_edge,
    Eigen::Index max_faces, Eigen::MatrixX3d& image, double max_deviation = 0.0);

}  // namespace workspan
