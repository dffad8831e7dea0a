// SPDX-License-Identifier: GPL-3.0-or-later
// The sparse saddle-point solve behind the Wendland fit (eq. 4-7 with a compactly supported
// kernel), in plain matrices, so it can be tested and timed without the spline class.
//
// With the Wendland C2 kernel phi(r) = (1 - r/R)^4 (4 r/R + 1) for r < R (0 beyond), K is
// sparse and, for distinct landmarks, symmetric positive definite (phi is positive definite
// in R^3). The system of eq. 7,
//     [ K + lambda I   P ] [w]   [t]
//     [ P^T            0 ] [b] = [0],    P = [1 x y z] (eq. 5),
// is solved through the Schur complement: one sparse Cholesky factorisation of K + lambda I
// (CHOLMOD), then the 4 by 4 system P^T K^-1 P b = P^T K^-1 t, then K w = t - P b.
#pragma once

#include <Eigen/Core>
#include <cstddef>

namespace workspan {

/// Limits that keep a too-large support from exhausting memory: the fit estimates the
/// non-zeros of K and of its Cholesky factor before it allocates them and throws a
/// ComputeError (naming the estimate and a support that would fit) when they exceed these.
struct SparseFitLimits {
  double max_bytes = 3.0e9;  ///< bytes for K plus its factor (the target is n = 1e5 in 4 GB)
};

/// What the sparse solve returns: the spline in metres,
///   g(x) = affine^T [1 x y z]^T + sum_i weights.row(i)^T phi(||x - source_i||).
struct WendlandSystemSolution {
  Eigen::MatrixX3d weights;            ///< #n by 3 kernel weights w
  Eigen::Matrix<double, 4, 3> affine;  ///< rows b0, b1, b2, b3 (metres)
  Eigen::MatrixX3d residuals;          ///< #n by 3: g(source_i) - target_i (incl. lambda)
  double rcond = 0.0;                  ///< CHOLMOD's reciprocal condition estimate of K
  double bending_energy = 0.0;         ///< sum over the 3 coordinates of w^T K w
  std::size_t nonzeros = 0;            ///< stored non-zeros of K (lower triangle)
  double factor_nonzeros = 0.0;        ///< non-zeros of the Cholesky factor
};

/// Solve the Wendland saddle-point system (eq. 7) with CHOLMOD.
/// @param[in] source   #n by 3 source (master) landmarks, metres, n >= 4, not coplanar
/// @param[in] target   #n by 3 target (slave) landmarks, metres
/// @param[in] support  Wendland support radius R (metres, > 0)
/// @param[in] lambda   smoothing added to K's diagonal (>= 0)
/// Throws InputError for bad values (shape, NaN/Inf, support, lambda, coplanar sources) and
/// ComputeError for coincident landmarks with lambda = 0 (naming the rows), a system that is
/// not positive definite (naming a row), or a support too large for `limits`.
WendlandSystemSolution solve_wendland_system(const Eigen::MatrixX3d& source,
                                             const Eigen::MatrixX3d& target, double support,
                                             double lambda, const SparseFitLimits& limits = {});

}  // namespace workspan
