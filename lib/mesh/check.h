// SPDX-License-Identifier: GPL-3.0-or-later
// Whether a triangle mesh is a valid boundary: closed, manifold, consistently and outward
// oriented. One pass over the edges (edge_faces) serves the check here and the pseudo-normals
// of the prepared mesh query (mesh/query.h).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace workspan {

/// Signed volume enclosed by `mesh` (divergence theorem: sum over faces of det(a,b,c)/6).
/// Positive for a closed outward-oriented mesh, in cubic metres.
double volume(const TriangleMesh& mesh);

/// The face sides of one undirected edge. A face side is 3 f + k: edge k of face f, from
/// F(f, k) to F(f, (k + 1) % 3).
struct EdgeFaces {
  int count = 0;    ///< how many face sides the edge has (2 in a closed manifold mesh)
  int first = -1;   ///< the first face side that names the edge
  int second = -1;  ///< the second one, or -1 when count < 2
};

/// Every undirected edge of the faces once, in the order the faces first name them (face by
/// face, edge k = 0, 1, 2), so that the edge an error names does not depend on a hash order.
/// @param[in] F  #F by 3 vertex indices, all >= 0
/// @return one entry an edge (about 3 #F / 2 for a closed mesh)
std::vector<EdgeFaces> edge_faces(const Eigen::MatrixX3i& F);

/// What check_mesh found.
struct MeshCheck {
  bool closed = false;    ///< every edge has exactly two faces
  bool manifold = false;  ///< closed edges, and the faces around each vertex form one fan
  bool oriented = false;  ///< neighbouring faces traverse their shared edge in opposite order
  bool outward = false;   ///< oriented and the signed volume is positive
  int components = 0;     ///< connected components (by shared edges): its shells
  /// With several shells: no two cross or touch, and each faces the way its place asks
  /// (outward outside the others' solid, inward, a cavity, inside it); nested outward shells
  /// are refused. Checked only on closed, manifold, outward meshes.
  bool shells_bound_a_solid = true;
  int degenerate_faces = 0;  ///< faces with a repeated vertex index
  int zero_area_faces = 0;   ///< faces of exactly zero area (allowed: flat slivers of hulls)
  /// The shells by the way they face, counted when they bound a solid (closed, manifold,
  /// outward, shells_bound_a_solid; else 0): the outward ones, each a separate solid (1 for a
  /// single solid), and the inward ones, the cavities inside them.
  int solids = 0;
  int cavities = 0;
  double cavity_volume = 0.0;  ///< the cavities' volume over the solids' (0 without cavities)
  /// The diagonal of the vertices' bounding box, metres (0 when a vertex is not finite).
  double extent = 0.0;
  /// The enclosed volume over extent^3 when outward (else 0): near 0 for a flat or collapsed
  /// solid, which require_single_solid refuses.
  double relative_volume = 0.0;
  std::string message;  ///< "ok", or the first problem found, in words
  bool ok() const {
    return closed && manifold && oriented && outward && shells_bound_a_solid &&
           degenerate_faces == 0;
  }
};

/// Check that `mesh` is a valid boundary: closed, manifold, consistently and outward
/// oriented, with no degenerate face.
MeshCheck check_mesh(const TriangleMesh& mesh);

/// Throw InputError naming `what` (e.g. "master boundary 'm.ply'") unless check_mesh(mesh)
/// is ok and the mesh spans kMinBoundaryExtent to kMaxBoundaryExtent; the message says what is
/// wrong and suggests an alpha wrap (boundary.method), or metres.
/// @return the check, for a caller that asks more of the mesh (its solids and cavities)
MeshCheck require_closed(const TriangleMesh& mesh, const std::string& what);

/// The largest MeshCheck::cavity_volume a workspace ignores: a mapping that misses cavities
/// that small misses at most 0.1 % of the solid, below what the map's check resolves (its
/// reach). An alpha wrap can leave such a void (the mug demonstration of
/// scripts/reference-outputs.sh: an inward tetrahedron of 2.3 mm^3, 0.006 % of the wrap).
inline constexpr double kNegligibleCavity = 1e-3;

/// Throw InputError naming `what` unless `mesh` is a valid boundary (require_closed) of a
/// single solid without cavities (but negligible ones, kNegligibleCavity): a workspace. A
/// mapping takes one workspace onto another, so a boundary becomes one for the landmarks and
/// the map (landmarks/landmarks.h, pipeline/pipeline.h) through this check; the commands that
/// only describe a mesh (check_mesh, `workspan boundary`) keep taking disjoint solids and
/// cavities. Several solids gave maps with 58-70 % of the master samples inside, or a
/// Hausdorff distance of 884 mm to a far speck; a cavity cannot be the image of a ball-like
/// workspace without folds or misses.
void require_single_solid(const TriangleMesh& mesh, const std::string& what);

/// The same on `check`, the verdict check_mesh gave of the mesh, for a caller that has it (a
/// mesh is checked once a command: check_mesh of a mesh of a million triangles takes 0.15-0.25 s).
/// `fix`, when not empty, is the advice for several solids or a cavity instead of the one for a
/// mesh given from a file (keep one solid's shell, delete a cavity's): a boundary computed from
/// samples is fixed by its method (pipeline/pipeline.cpp), not by editing its shells.
void require_single_solid(const MeshCheck& check, const std::string& what,
                          const std::string& fix = "");

/// Throw InputError unless `boundary` encloses a volume with outward faces: a flat or
/// collapsed mesh (zero volume, to 1e-9 of its bounding box's diagonal cubed), an inside-out
/// one (negative volume) and one that check_mesh refuses (one face turned, an open edge) are
/// refused. Call it
/// before clamping onto a mesh from outside (a file); BoundaryClamp (mapping/clamp.h) itself
/// also serves as a distance structure for meshes that may be inverted (a folded mapping's
/// image). An empty mesh, non-finite vertices or face indices out of range pass here: the
/// BoundaryClamp constructor names those.
/// @param[in] check  check_mesh(boundary), for a caller that has it (null: checked here)
void require_enclosing_boundary(const TriangleMesh& boundary, const MeshCheck* check = nullptr);

/// The sizes (bounding-box diagonal, metres) a boundary may have, whether computed from
/// demonstrations (boundary/boundary.cpp) or given (require_enclosing_boundary): beyond them
/// volumes and areas over- or underflow a double.
inline constexpr double kMinBoundaryExtent = 1e-6, kMaxBoundaryExtent = 1e6;

}  // namespace workspan
