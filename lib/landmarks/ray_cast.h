// SPDX-License-Identifier: GPL-3.0-or-later
// Casting landmark rays against a closed boundary mesh (paper section III-B, eq. 10).
//
// The paper assumes that a line from the boundary's median crosses the (convex) hull once.
// A non-convex boundary (an alpha shape, a C-shaped patient workspace) breaks both
// assumptions, so the caster states its policies:
//  - several crossings: the landmark is the OUTERMOST crossing along the ray (the last
//    point where the ray leaves the solid), which for a convex boundary is the only one;
//    the number of crossings is reported per ray;
//  - origin outside the boundary: see interior_origin();
//  - a ray that crosses nothing is a miss; it is reported, never dropped silently.
// Crossings closer together along a ray than 1e-9 of the boundary's bounding-box diagonal
// count as one: a ray through an edge or a vertex is reported by every triangle there, and
// a ray that only touches the boundary (enters and leaves at one point) counts once, not
// twice. A ray lying in a triangle's plane contributes the far end of the overlap.
// Crossings are found on the boundary's prepared mesh query (mesh/query.h), which decides in
// double precision whatever it can certify and agrees with CGAL's exact predicates and
// constructions there to the bit; a ray it leaves undecided (through an edge, a vertex, in a
// face's plane) goes to CGAL's exact predicates (mesh/exact/exact_crossings.h). Distances and
// closest points are the mesh query's.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "mesh/mesh.h"
#include "mesh/query.h"

namespace workspan {

/// Where one ray left the boundary.
struct RayHit {
  bool hit = false;                                 ///< false: the ray crossed nothing
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< outermost crossing
  int crossings = 0;  ///< distinct crossings along the ray (1 for a convex boundary)
};

class BoundaryRayCaster;

/// How hard deepest_point() looks.
struct DeepestPointOptions {
  int grid = 10;  ///< coarse candidates: grid^3 cell centres over the bounding box (>= 2)
  int seeds = 8;  ///< at most this many seeds (coarse local maxima) refined (>= 1)
  /// Refinement stops when no step gains more than tolerance * 1e-3 * extent in distance
  /// (extent: the largest side of the bounding box); the point is then within about
  /// tolerance * extent of the local maximum (exact to rounding on a convex boundary).
  double tolerance = 1e-9;
  int max_iterations = 100;  ///< refinement steps per seed
};

/// The centre of the largest ball inscribed in a closed boundary.
struct DeepestPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< inside the boundary
  double radius = 0.0;  ///< distance from `point` to the boundary surface (mesh units)
  int seeds = 0;        ///< seeds refined
  int iterations = 0;   ///< refinement steps, all seeds together
};

/// A boundary prepared for many ray, inside and distance queries: its MeshQuery for the rays
/// and the distances, and ExactCrossings for the rays the query leaves undecided.
/// Degenerate (zero-area) triangles are skipped.
class BoundaryRayCaster {
 public:
  /// Throws InputError when the mesh has no non-degenerate triangle.
  /// @param[in] boundary  closed triangle mesh (the caster keeps its own copy)
  explicit BoundaryRayCaster(const TriangleMesh& boundary);
  /// The caster of the boundary whose query `world` is prepared already (the pipeline's), in
  /// the frame q = (p - centre) ./ scale: on that query's hierarchy (MeshQuery::in_frame), and
  /// as the constructor above on the boundary's vertices mapped to the frame.
  BoundaryRayCaster(const MeshQuery& world, const Eigen::Vector3d& centre,
                    const Eigen::Vector3d& scale);
  ~BoundaryRayCaster();
  BoundaryRayCaster(BoundaryRayCaster&&) noexcept;
  BoundaryRayCaster& operator=(BoundaryRayCaster&&) noexcept;

  /// The outermost crossing of the segment origin + t u, t in [0, length].
  RayHit cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, double length) const;

  /// True when p is inside the closed boundary: the parity of the crossings of a ray from p,
  /// by majority over three rays in unrelated directions (a ray through an edge or a vertex
  /// may be counted wrongly; three rays rarely all are).
  bool contains(const Eigen::Vector3d& p) const;

  /// Squared distance from p to the boundary surface.
  double squared_distance(const Eigen::Vector3d& p) const;

  /// The point of the boundary surface closest to p.
  Eigen::Vector3d closest_point(const Eigen::Vector3d& p) const;

 private:
  explicit BoundaryRayCaster(MeshQuery query);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  friend DeepestPoint deepest_point(const BoundaryRayCaster& caster,
                                    const DeepestPointOptions& options);
};

/// Result of casting a set of rays from one origin.
struct RayCast {
  Eigen::MatrixX3d points;     ///< #D by 3 outermost crossings (the origin for a miss)
  std::vector<int> crossings;  ///< #D crossings per ray (0 for a miss)
  std::vector<int> misses;     ///< indices of rays that crossed nothing
};

/// Cast every ray origin + t D.row(j), t in [0, length].
/// @param[in] D  #D by 3 unit directions
RayCast cast_rays(const BoundaryRayCaster& caster, const Eigen::Vector3d& origin,
                  const Eigen::MatrixX3d& D, double length);

/// How the origin of the rays was found.
struct InteriorOrigin {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  bool moved = false;         ///< false: `preferred` was inside and is used as it is
  int candidates_inside = 0;  ///< grid candidates found inside (when moved)
};

/// The origin for the rays of a boundary. `preferred` (the normalised median, the origin of
/// eq. 10) is used when it lies inside the boundary, farther than 1e-9 of the bounding box's
/// diagonal from its surface. Otherwise -- the median of a C-shaped
/// workspace lies in its hollow -- the origin moves to the interior point farthest from the
/// boundary among a grid of `grid` ^ 3 candidates over the bounding box (a discrete pole of
/// inaccessibility: the most central point, from which rays see most of the boundary).
/// Throws ComputeError when no candidate is inside (a boundary thinner than the grid).
/// @param[in] V  #V by 3 boundary vertices (for the bounding box)
InteriorOrigin interior_origin(const BoundaryRayCaster& caster, const Eigen::MatrixX3d& V,
                               const Eigen::Vector3d& preferred, int grid = 24);

/// The deepest point of a closed boundary: the interior point farthest from its surface,
/// i.e. the centre of the largest inscribed ball (a pole of inaccessibility), in the
/// caster's coordinates. Deterministic.
///
/// 1. Coarse: lines along x, y and z through the centres of a grid^3 grid over the
///    bounding box. Their crossings tell which cell centres are inside (two of three
///    lines agree) and each one's clearance along its lines, an upper bound of its depth
///    that is concave inside a convex boundary like the depth itself. Inside cells at
///    least as clear as their 26 neighbours are the seeds, clearest first: one or a few
///    per basin of the distance function.
/// 2. Refine each seed (checked inside with contains()) by linear programming: the
///    distance to triangle t is convex, so d_t(p + s) >= d_t(p) + g_t . s (g_t the unit
///    vector from t's closest point to p), and the signed distance to t's plane is a
///    lower bound of d_t too. The step s, |s_i| <= a trust radius, that maximises the
///    smallest of these linear lower bounds is a small linear programme (simplex method
///    with constraint generation); the new point is at least as deep as the model says
///    and still inside. The planes make the model exact on a convex boundary (a hull:
///    its Chebyshev centre in two or three steps), the tangents (exact to first order)
///    decide where the planes are not tight; each step takes whichever model goes
///    deeper, and the refinement stops when neither gains. Inside a convex boundary the
///    distance is concave, so the local maximum is the global one.
/// 3. Non-convex boundaries: a seed from which an earlier maximum is reached along a
///    straight path that never gets shallower than the seed is skipped (same basin; every
///    seed of a convex boundary); of the others up to options.seeds are refined and the
///    deepest result is returned.
/// When the deepest ball is not unique (a long slab), the point is one of its centres.
/// Throws InputError for bad options, ComputeError when no cell centre is inside (a
/// boundary thinner than the grid). Timings are kept in bench/README.md only.
DeepestPoint deepest_point(const BoundaryRayCaster& caster,
                           const DeepestPointOptions& options = {});

/// Distance from p to the surface of `mesh`, by a loop over its faces: for one point this
/// is cheaper than building a tree.
double surface_distance(const TriangleMesh& mesh, const Eigen::Vector3d& p);

/// Rays from one origin that cross a boundary more than once.
struct StarShapedCheck {
  bool star_shaped = false;    ///< origin inside, every ray crosses exactly once
  bool origin_inside = false;  ///< caster.contains(origin)
  std::vector<int> multiple;   ///< directions whose ray crosses more than once
  std::vector<int> misses;     ///< directions whose ray crosses nothing (segment too short,
                               ///< or the origin outside)
  std::vector<int> crossings;  ///< #D crossings per ray
};

/// Whether a boundary is star-shaped from `origin`, tested along the rays origin + t D.row(j),
/// t in [0, length] (length: long enough to leave the boundary's bounding box). A boundary
/// is star-shaped from an inside origin when no ray crosses it more than once. Crossings
/// are merged as in cast() (closer than 1e-9 of the bounding-box diagonal), so a ray
/// through an edge or a vertex, or one that grazes the boundary, counts once: a convex
/// boundary is never flagged from an inside origin; a non-star boundary is flagged when
/// one of the directions crosses one of its hidden parts (use enough directions, e.g.
/// fibonacci_directions(1000)).
/// @param[in] D  #D by 3 unit directions
StarShapedCheck check_star_shaped(const BoundaryRayCaster& caster, const Eigen::Vector3d& origin,
                                  const Eigen::MatrixX3d& D, double length);

}  // namespace workspan
