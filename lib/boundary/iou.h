// SPDX-License-Identifier: GPL-3.0-or-later
// The volume intersection over union of two workspace boundaries (closed triangle meshes), by
// CGAL's corefinement or inside tests on a grid (inside the .cpp file): how the experiments
// compare a boundary with the shape it was sampled from.
#pragma once

#include "mesh/mesh.h"

namespace workspan {

/// How volume_iou computes the intersection.
enum class IouMethod {
  Auto,      ///< corefinement when both meshes allow it, else the grid
  Corefine,  ///< exact: CGAL PMP::corefine_and_compute_intersection (throws if impossible)
  Grid,      ///< inside tests at the centres of a regular grid over the union's box
};

struct IouOptions {
  IouMethod method = IouMethod::Auto;
  int grid = 96;  ///< cells along the longest side of the box (Grid)
};

struct IouResult {
  double iou = 0.0;
  double intersection_volume = 0.0;  ///< cubic metres
  IouMethod used = IouMethod::Grid;  ///< Corefine or Grid
};

/// Volume intersection over union vol(A n B) / vol(A u B) of two closed meshes.
/// Corefinement is exact up to rounding but needs both meshes closed, outward and free of
/// self-intersections; the grid works on any closed meshes, its error is about the volume of
/// the cells the surfaces cross (a relative error of order 3 / grid for compact shapes).
IouResult volume_iou(const TriangleMesh& A, const TriangleMesh& B, const IouOptions& options);
double volume_iou(const TriangleMesh& A, const TriangleMesh& B);

}  // namespace workspan
