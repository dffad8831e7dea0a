// SPDX-License-Identifier: GPL-3.0-or-later
// The sparse fit of a Wendland spline (section II with a compactly supported kernel), for
// landmark sets far beyond what the dense fit can hold (n = 100,000 in a few GB).
//
// fit_tps(..., Kernel::Wendland) in workspan_core builds the dense (n+4) by (n+4) system;
// this assembles only the non-zeros of K from a neighbour grid, factors K + lambda I with
// CHOLMOD and solves eq. 7 through the Schur complement (see tps/sparse/wendland_system.h).
// The result is an ordinary ThinPlateSpline with kernel Wendland. To evaluate it over many
// points, use SparseSplineEvaluator (tps/sparse/sparse_evaluator.h): the spline's own
// evaluate() visits every centre for every point.
#pragma once

#include <Eigen/Core>

#include "tps/sparse/wendland_system.h"
#include "tps/spline.h"

namespace workspan {

/// Fit g(source_i) = target_i (lambda = 0) or the smoothing spline (lambda > 0) with the
/// Wendland C2 kernel of support options.support (metres), sparsely.
/// Normalises like fit_tps (centre on the sources' mean, scale by their largest distance from
/// it) and merges identical landmark pairs like fit_tps, so both fits return the same spline
/// up to rounding. options.solver is ignored; options.kernel must be Kernel::Wendland.
/// @param[in] source  #n by 3 master landmarks, metres (n >= 4, not coplanar)
/// @param[in] target  #n by 3 slave landmarks, metres
/// Throws InputError for bad landmarks or options (as check_fit_input and fit_tps do) and
/// ComputeError when the system is not positive definite (naming the row), badly conditioned
/// (suggesting lambda), or the support is so large that K or its factor would exceed
/// `limits` (suggesting a smaller support).
ThinPlateSpline fit_wendland_sparse(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target,
                                    const FitOptions& options, const SparseFitLimits& limits = {});

}  // namespace workspan
