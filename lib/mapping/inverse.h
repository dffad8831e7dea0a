// SPDX-License-Identifier: GPL-3.0-or-later
// The inverse of the mapping: which master position x does g send to a slave position y?
//
// A controller asks this for haptic guidance (where on the master device is the handle the
// robot should be at?), and the experiments ask it to pull a contour on the object back to
// the path the patient would have to move. A thin plate spline has no closed-form inverse,
// so g(x) = y is solved by damped Newton on the analytic Jacobian (ThinPlateSpline::jacobian):
//
//   x <- x + t dx,   J(x) dx = -(g(x) - y),   t = 1, 1/2, 1/4, ... until |g - y| decreases
//
// with the step capped in length, and a Levenberg-Marquardt step (J^T J + mu I) dx = -J^T r
// where J is (nearly) singular or the Newton step finds no decrease. Where g folds
// (det dg/dx <= 0 somewhere, docs/mapping.md) a slave point can have several
// master preimages or none: the solver then either finds the preimage on the branch it
// started on or stops at a local minimum of |g(x) - y| and says so (Stalled), in a bounded
// number of evaluations. One call allocates nothing on the heap (fixed-size Eigen types and
// the allocation-free evaluation of ThinPlateSpline), so it can run in a 1 kHz loop.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "mapping/mapping.h"
#include "tps/spline.h"

namespace workspan {

struct InverseOptions {
  /// Converged when |g(x) - y| <= tolerance (metres, the slave's units).
  double tolerance = 1e-12;
  /// Newton iterations at most (each: one Jacobian and a few evaluations of g).
  int max_iterations = 50;
  /// Longest step, as a fraction of the spline's normalisation scale (the largest distance of
  /// a master landmark from their mean, SplineParts::scale, so 1 is the radius of the
  /// landmarks' cloud): beyond the landmarks a spline grows like its kernel (r^2 ln r for the
  /// paper's), and an uncapped Newton step from a poor start can jump far out where the model
  /// means nothing.
  double max_step_fraction = 1.0;
};

enum class InverseStatus {
  Converged,      ///< |g(x) - y| <= tolerance
  Stalled,        ///< no step lowers |g(x) - y|: a local minimum of the residual, typically
                  ///< on a fold of g (det dg/dx = 0) with y on the far side, or y outside the
                  ///< image of g
  MaxIterations,  ///< still decreasing when max_iterations ran out
};

/// "converged", "stalled" or "max-iterations".
const char* inverse_status_name(InverseStatus status);

struct InverseResult {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  ///< the solution, or the best iterate (metres)
  bool converged = false;                       ///< status == Converged
  InverseStatus status = InverseStatus::Stalled;
  int iterations = 0;     ///< Newton iterations taken
  double residual = 0.0;  ///< |g(x) - y| at x (metres)
  /// det dg/dx at x. <= 0: x lies where g folds, so y may have other preimages and a small
  /// slave movement near y may need a large master one.
  double determinant = 0.0;
};

/// Solve g(x) = y from the start x0.
/// @param[in] y   slave position (metres)
/// @param[in] x0  master start (metres): the previous solution along a path, or
///                inverse_start(g, y)
/// Throws InputError when y or x0 is not finite or an option is out of range (tolerance not
/// > 0, max_iterations < 1, max_step_fraction not > 0). Allocates nothing. Costs at most
/// max_iterations x (1 Jacobian + 93 evaluations of g) + 1 Jacobian: three directions tried
/// per iteration (Newton, then two damped ones), each halved at most 30 times; a well-started
/// point converges in 1-5 iterations of 1 Jacobian and 1-2 evaluations each.
InverseResult invert(const ThinPlateSpline& g, const Eigen::Vector3d& y, const Eigen::Vector3d& x0,
                     const InverseOptions& options = {});
/// The same for any model (Mapping::master_scale() sets the step cap).
InverseResult invert(const Mapping& g, const Eigen::Vector3d& y, const Eigen::Vector3d& x0,
                     const InverseOptions& options = {});

/// A start for invert: the master landmark r_i whose slave landmark t_i = g(r_i) is nearest y
/// (g's own preimage of a point near y); when the spline keeps no landmarks, the preimage of y
/// under the affine part of g (or the normalisation centre if that part is singular).
/// Allocates nothing.
Eigen::Vector3d inverse_start(const ThinPlateSpline& g, const Eigen::Vector3d& y);
/// The same for any model; for the radial model its exact inverse (RadialMap::inverse), so
/// invert only polishes it.
Eigen::Vector3d inverse_start(const Mapping& g, const Eigen::Vector3d& y);

/// The inverse along a path.
struct InversePath {
  Eigen::MatrixX3d X;                 ///< #Y by 3 master positions (the best iterate where
                                      ///< a point did not converge)
  std::vector<InverseResult> points;  ///< #Y, one per row of Y
  Eigen::Index converged = 0;         ///< points that converged
  double max_residual = 0.0;          ///< largest |g(x) - y| over all points (metres)
  int max_iterations = 0;             ///< most Newton iterations of one point
  Eigen::Index folded = 0;            ///< converged points with det dg/dx <= 0 at x
};

/// Invert every row of Y in order, each from the solution of the previous row (the first from
/// x0), so that a densely sampled path stays on one branch of g and each point needs a few
/// iterations. A row that does not converge is reported and the next row starts again from
/// the last converged solution (x0 if there is none), not from the failed iterate.
/// @param[in] Y   #Y by 3 slave positions along a path (metres)
/// @param[in] x0  master start for the first row (metres)
/// Throws InputError naming the row when a row of Y is not finite, or for bad options.
InversePath invert_path(const ThinPlateSpline& g, const Eigen::MatrixX3d& Y,
                        const Eigen::Vector3d& x0, const InverseOptions& options = {});
InversePath invert_path(const Mapping& g, const Eigen::MatrixX3d& Y, const Eigen::Vector3d& x0,
                        const InverseOptions& options = {});

}  // namespace workspan
