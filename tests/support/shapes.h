// SPDX-License-Identifier: GPL-3.0-or-later
// Analytic workspaces with known boundaries, for tests, experiments and benchmarks: exact
// volume, an inside predicate, a fine truth mesh (from mesh/primitives.h) and samplers. Sizes
// are those of a haptic master's workspace (a few decimetres), centred on the origin.
//
// A test fixture, not part of the library: built as workspan_test_shapes
// (tests/support/CMakeLists.txt), which the tests, the tab_boundaries experiment and the
// boundary benchmark link.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace workspan {

enum class TestShape {
  Box,             ///< 0.30 x 0.20 x 0.15 m
  Cylinder,        ///< radius 0.10 m, height 0.20 m, axis z
  Sphere,          ///< radius 0.10 m
  HollowCylinder,  ///< radii 0.06 .. 0.10 m, height 0.20 m: a convex hull overstates it
  CShape,          ///< the hollow cylinder's 0.06 .. 0.12 m ring, height 0.15 m, with a
                   ///< 90 degree gap facing +x: a flexed-elbow (C-shaped) workspace
};

std::vector<TestShape> test_shapes();
std::string shape_name(TestShape s);  ///< "box", "cylinder", "sphere", "hollow-cylinder", "c-shape"

/// Exact volume (cubic metres).
double shape_volume(TestShape s);

/// Whether each point lies inside the shape (analytic).
/// @param[in] P  #P by 3 points
std::vector<bool> shape_contains(TestShape s, const Eigen::MatrixX3d& P);

/// A closed outward-oriented mesh of the shape; curved parts use `segments` per full turn
/// (relative volume error about (2 pi / segments)^2 / 6).
TriangleMesh shape_mesh(TestShape s, int segments = 256);

/// `n` points uniformly distributed in the shape's volume (rejection sampling, fixed seed).
/// @return n by 3 samples
Eigen::MatrixX3d sample_shape(TestShape s, int n, std::uint64_t seed);

}  // namespace workspan
