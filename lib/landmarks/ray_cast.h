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
// The AABB tree (CGAL, exact predicates) lives in the .cpp file.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "common/mesh.h"

namespace workspan {

/// Where one ray left the boundary.
struct RayHit {
  bool hit = false;                                 ///< false: the ray crossed nothing
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< outermost crossing
  int crossings = 0;  ///< distinct crossings along the ray (1 for a convex boundary)
};

/// An AABB tree over a boundary's triangles, for many ray, inside and distance queries.
/// Degenerate (zero-area) triangles are skipped.
class BoundaryRayCaster {
 public:
  /// Throws InputError when the mesh has no non-degenerate triangle.
  /// @param[in] boundary  closed triangle mesh (the caster keeps its own copy)
  explicit BoundaryRayCaster(const TriangleMesh& boundary);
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
  struct Impl;
  std::unique_ptr<Impl> impl_;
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
/// eq. 10) is used when it lies inside the boundary. Otherwise -- the median of a C-shaped
/// workspace lies in its hollow -- the origin moves to the interior point farthest from the
/// boundary among a grid of `grid` ^ 3 candidates over the bounding box (a discrete pole of
/// inaccessibility: the most central point, from which rays see most of the boundary).
/// Throws ComputeError when no candidate is inside (a boundary thinner than the grid).
/// @param[in] V  #V by 3 boundary vertices (for the bounding box)
InteriorOrigin interior_origin(const BoundaryRayCaster& caster, const Eigen::MatrixX3d& V,
                               const Eigen::Vector3d& preferred, int grid = 24);

}  // namespace workspan
