// SPDX-License-Identifier: GPL-3.0-or-later
// The radial function of a convex boundary, smoothed at its edges (for the radial model,
// mapping/radial.h).
//
// Seen from an interior origin, a convex polytope with facet planes n_f . q = d_f (d_f > 0)
// is left by the ray t u at t = rho(u) with
//
//   1 / rho(u) = max_f a_f . u,   a_f = n_f / d_f
//
// exact, but with a kink wherever the maximising facet changes (the edges). The smooth
// version replaces the max by a log-sum-exp of sharpness beta:
//
//   h(u) = (1 / beta) log sum_f exp(beta a_f . u)  >=  max_f a_f . u
//
// so rho~ = 1 / h <= rho: the smoothed surface lies inside the polytope, on it within rounding
// away from the edges, and at most log(k) / beta below it in h where k facets meet. The other
// side, SmoothSide::Outer, takes the Boltzmann average of the same weights instead,
//
//   h(u) = sum_f w_f a_f . u / sum_f w_f,   w_f = exp(beta a_f . u)   <=  max_f a_f . u,
//
// so that the smoothed surface lies outside the polytope (on it away from the edges). Both are
// smooth (C-infinity), so a radial map built from them has a continuous Jacobian everywhere;
// the radial model rounds the master hull outward and the slave hull inward, so that the
// master boundary lands inside the slave boundary.
// Facets far below the max (beta (M - a_f . u) > W, the window: with the default W = 40 each
// one's share is below 5e-18) are skipped: a cube map of cells over the sphere of directions
// (direction_cells.h) keeps, per cell, the facets that can come within that window anywhere in the
// cell, nearest first, and an evaluation takes the exponential only of the blocks of four that
// reach the window, so it allocates nothing and visits a few dozen facets. With W = 40 the skipped
// terms change h by less than a double's rounding; a smaller W visits fewer facets and makes h
// piecewise smooth, with steps of about (facets skipped) e^-W / beta where a cell's list ends (W =
// 25: about 1e-11 of h). Either way h keeps to its side of the polytope: a log-sum-exp over a
// subset holding the largest term is still >= the max, and any weighted average is <= it.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "mapping/direction_cells.h"
#include "mesh/mesh.h"

namespace workspan {

/// Which side of the polytope the smoothed surface keeps to.
enum class SmoothSide {
  Inner,  ///< log-sum-exp: rho~ <= rho
  Outer,  ///< Boltzmann average: rho~ >= rho
};

class SmoothHullRadius {
 public:
  SmoothHullRadius() = default;
  /// @param[in] planes     #F by 3 rows a_f = n_f / d_f (the polytope's facets in the frame
  ///                       whose origin is the ray origin); see hull_planes()
  /// @param[in] sharpness  beta > 0, in the units of 1 / rho
  /// @param[in] window     W in [10, 50]: facets with beta (M - a_f . u) > W are skipped
  /// @param[in] cells_per_edge  the cube map's resolution, 4, 8 or 16: a wide window (low
  ///                       sharpness) puts most facets of a cell's list in every cell
  ///                       around it, so fewer, larger cells cost the evaluation little and
  ///                       the tables far less memory
  SmoothHullRadius(Eigen::MatrixX3d planes, double sharpness, SmoothSide side = SmoothSide::Inner,
                   double window = 40.0, int cells_per_edge = DirectionCells::kCells);

  /// h(u) = 1 / rho~(u) for a unit direction u, and its gradient dh/du (ambient, in `grad`
  /// when not null). Allocates nothing.
  double inverse_radius(const Eigen::Vector3d& u, Eigen::Vector3d* grad = nullptr) const;
  /// Start fetching what inverse_radius(u) reads (a hint, CellLists::prefetch).
  void prefetch(const Eigen::Vector3d& u) const {
    cells_.prefetch(DirectionCells::cell_of(u, cells_per_edge_));
  }

  const Eigen::MatrixX3d& planes() const { return planes_; }
  double sharpness() const { return beta_; }
  bool empty() const { return planes_.rows() == 0; }

 private:
  Eigen::MatrixX3d planes_;
  double beta_ = 0.0;
  double window_ = 40.0;
  int cells_per_edge_ = DirectionCells::kCells;
  SmoothSide side_ = SmoothSide::Inner;
  // Per cube-map cell, the facets that can come within the window anywhere in the cell,
  // nearest first (at the cell's centre).
  CellLists cells_;
};

/// The plane of each face of a triangle mesh, row f of the result a_f = n_f / d_f and d_f in
/// `offsets` (n_f the unit normal by the face's winding, d_f = n_f . q on the face), both NaN for
/// a degenerate face (area below rounding), in the frame of `Q`, the mesh's vertices as
/// q = (x - origin) ./ scale. Checks nothing: hull_planes checks and merges them, and a mapping
/// file's reader compares them with the planes the file stores.
Eigen::MatrixX3d face_planes(const Eigen::MatrixX3d& Q, const Eigen::MatrixX3i& F,
                             Eigen::VectorXd& offsets);

/// The facet planes a_f = n_f / d_f of a closed convex boundary in a frame
/// q = (x - origin) ./ scale, one per distinct plane (coplanar triangles merged).
/// @param[in] boundary  closed, manifold, outward-oriented convex triangle mesh (metres)
/// Throws InputError when the origin is not inside every plane, an edge does not have two
/// faces, or the boundary is not convex: the far vertex of a face lies outside its neighbour's
/// plane by more than 1e3 `tolerance` of the frame's unit, the faces seen from the origin do not
/// cover the directions exactly once (solid angle 4 pi), or, where #planes x #vertices is at most
/// 2e8, any vertex lies outside any plane by that much. Above 2e8 pairs (a fine mesh of
/// millions of faces) the edge test's tolerance can add up over many faces to a slight
/// concavity that is accepted.
Eigen::MatrixX3d hull_planes(const TriangleMesh& boundary, const Eigen::Vector3d& origin,
                             const Eigen::Vector3d& scale, double tolerance = 1e-9);

}  // namespace workspan
