// SPDX-License-Identifier: GPL-3.0-or-later
// Measures on workspace boundaries (closed triangle meshes): area, inside tests, closest
// points, Hausdorff distance. The volume and the closed/manifold/orientation check (volume,
// check_mesh, require_closed) are in mesh/check.h, included here; the volume IoU of two
// boundaries in boundary/iou.h.
//
// mesh/exact/ is the part of the mesh module that falls back to CGAL's exact predicates where
// the prepared query (mesh/query.h, Eigen only) cannot certify an answer: these measures, and
// the exact segment crossings of the landmark rays (exact_crossings.h). Its headers are Eigen
// and the standard library only; it is built into workspan_geometry, with the hulls.
//
// area is a plain loop over the faces. inside, closest_points and hausdorff_distance search
// the prepared mesh query (mesh/query.h): each takes a MeshQuery built once, so that a caller
// that measures one mesh several times (the pipeline: the boundary's measures, the map's check)
// builds one hierarchy for all of it; the versions that take a mesh build a query for the call.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mesh/check.h"
#include "mesh/mesh.h"
#include "mesh/query.h"

namespace workspan {

/// Total surface area (square metres).
double area(const TriangleMesh& mesh);

/// Inside test for each point: the parity of the crossings of a segment from the point out of
/// the mesh's bounding box (MeshQuery::segment_hits, decided with certified predicates), so
/// exact, and the same answer as CGAL's Side_of_triangle_mesh for any closed mesh, whatever its
/// orientation. Points on the boundary count as inside; a point no segment decides (on the
/// surface or within rounding of it) is decided by the same parity with CGAL's exact
/// predicates, face by face (over the faces whose boxes in the query's hierarchy its segment
/// meets). Non-finite points are outside. A point whose segment from the point before it (off the
/// surface) is no longer than its own way out is decided along that segment: the side there,
/// changed at each crossing (the same parity, so the same answer; along a recording, a much shorter
/// walk).
/// @param[in] query  prepared on a closed mesh (MeshQueryOptions::closed, the default); an
///                   open one is refused (InputError)
/// @param[in] P      #P by 3 query points
/// @return #P flags, true = inside or on the boundary
std::vector<bool> inside(const MeshQuery& query, const Eigen::MatrixX3d& P);

/// The same on a mesh, through a query built for the call. `mesh` must be closed (the
/// MeshQuery constructor throws InputError otherwise; callers that take user meshes assert
/// it with require_closed first).
std::vector<bool> inside(const TriangleMesh& mesh, const Eigen::MatrixX3d& P);

/// Fraction of the rows of P that inside() accepts (0 for an empty P).
double fraction_inside(const MeshQuery& query, const Eigen::MatrixX3d& P);
double fraction_inside(const TriangleMesh& mesh, const Eigen::MatrixX3d& P);

/// Closest point on the surface for each query (MeshQuery::closest_point; any mesh, open
/// ones too).
/// @param[in] P  #P by 3 query points
/// @return #P by 3 closest surface points
Eigen::MatrixX3d closest_points(const MeshQuery& query, const Eigen::MatrixX3d& P);
Eigen::MatrixX3d closest_points(const TriangleMesh& mesh, const Eigen::MatrixX3d& P);

/// The surface sample hausdorff_distance measures from: every vertex of `mesh`, then `count`
/// points drawn uniformly by area (fixed seed, so the same mesh gives the same points).
/// @return #V + count by 3 points (#V when the mesh has no area)
Eigen::MatrixX3d surface_samples(const TriangleMesh& mesh, int count);

/// Symmetric Hausdorff distance max(h(A,B), h(B,A)), h(A,B) = max over a in A of the
/// distance from a to the surface B. Each one-sided term is evaluated exactly (the closest
/// point, MeshQuery::squared_distance) at a sample of A's surface: all vertices of A plus
/// `samples_per_mesh` points drawn uniformly by area (fixed seed, so the result is
/// reproducible). The estimate is a lower bound of the true distance; its error is at most the
/// largest distance from a point of A to its nearest sample (about sqrt(area(A) / samples) for
/// well-shaped meshes). Any meshes (open ones too).
double hausdorff_distance(const MeshQuery& A, const MeshQuery& B, int samples_per_mesh = 20000);
double hausdorff_distance(const TriangleMesh& A, const TriangleMesh& B,
                          int samples_per_mesh = 20000);

}  // namespace workspan
