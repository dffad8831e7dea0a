// SPDX-License-Identifier: GPL-3.0-or-later
// Sets of ray directions from a boundary's origin: the paper's spherical grid (eq. 10-11)
// and a quasi-uniform Fibonacci sphere, with the statistics that tell them apart.
#pragma once

#include <Eigen/Core>

namespace workspan {

/// The constants of eq. 11. The paper says only that c differs for theta and phi; these
/// defaults are ours, chosen small and unrelated to pi / d so that no two rays coincide
/// exactly (c_theta = 0 makes 58 of the 100 rays of d = 10 repeat a direction).
struct PaperRayOptions {
  int d = 10;            ///< rays per angle; d * d rays in all (the paper uses d = 10)
  double c_theta = 0.1;  ///< constant added to theta (radians, |c_theta| < 2 pi)
  double c_phi = 0.2;    ///< constant added to phi (radians, |c_phi| < 2 pi)
};

/// The radius of eq. 10: a ray of this length from a point of the normalised boundary's
/// bounding box leaves the box (whose sides are 1 after normalisation).
inline constexpr double kPaperRayLength = 1.7320508075688772;  // sqrt(3)

/// Directions of eq. 10-11 exactly as printed: for k, l = 1..d,
///   theta_k = 2 pi k / d + c_theta,  phi_l = 2 pi l / d + c_phi,
///   u = [sin(theta) cos(phi), sin(theta) sin(phi), cos(theta)].
/// theta runs over a full turn, so (theta, phi) and (2 pi - theta, phi + pi) name the same
/// direction: the set repeats directions (see ray_set_statistics). Throws InputError when
/// d < 2 or d > kMaxRayGridD, or c_theta or c_phi is not within one turn (|c| < 2 pi: c and
/// c + 2 pi give the same rays, and a far larger c drowns 2 pi k / d in rounding).
/// @return d*d by 3 unit directions, row (k - 1) * d + (l - 1)
Eigen::MatrixX3d paper_ray_directions(const PaperRayOptions& options = {});

/// Most rays a landmark set casts (the direction count, d*d for the paper's grid): the pairing
/// and its checks grow faster than linearly in the count (timings: bench/README.md).
inline constexpr int kMaxRays = 20000;
/// Largest d of the paper's ray grid (d*d <= kMaxRays).
inline constexpr int kMaxRayGridD = 141;

/// N quasi-uniform unit directions on a Fibonacci sphere: z_i = 1 - (2 i + 1) / N,
/// phi_i = i * pi (3 - sqrt 5). Throws InputError when N < 5 or N > kMaxRays.
/// @return N by 3 unit directions
Eigen::MatrixX3d fibonacci_directions(int count);

/// How well a set of directions covers the sphere.
struct RaySetStatistics {
  int rays = 0;
  double min_separation = 0.0;  ///< smallest angle between two directions (radians)
  int repeats = 0;              ///< rays within `tolerance` of an earlier ray of the set
  double tolerance = 0.0;       ///< the angular tolerance of `repeats` (radians)
};

/// Default angular tolerance under which two rays count as the same direction (radians):
/// 1e-6 rad is far below any spacing a ray set means to have and far above rounding.
inline constexpr double kRepeatTolerance = 1e-6;

/// Smallest pairwise angle and the number of repeated directions. Ray j is a repeat when
/// some ray i < j lies within `tolerance` of it, so a direction cast k times counts k - 1.
/// @param[in] D  #D by 3 unit directions
RaySetStatistics ray_set_statistics(const Eigen::MatrixX3d& D, double tolerance = kRepeatTolerance);

/// Angle between two unit vectors, accurate for tiny angles (atan2 of |a x b| and a . b).
double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace workspan
