// SPDX-License-Identifier: GPL-3.0-or-later
// The smoothed hull radius's sums (mapping/hull_radius.h) for every instruction set Highway
// targets, chosen at run time as the spline's loops are (tps/simd.h: WORKSPAN_SIMD, the same
// choice). Raw pointers only, so no Eigen type crosses between code compiled for different
// instruction sets.
#pragma once

#include <cstddef>

namespace workspan::simd {

/// Over facets k in [0, n) with d_k = a_k . u: M = max_k d_k, and with
/// w_k = exp(beta (d_k - M)) for k < live and 0 beyond (padding), over the vectors of facets
/// (one per SIMD width, in order) that come within window / beta of the largest d before them
/// or in them (a superset of the facets within window / beta of M: the rest add under
/// e^-window each):
///   sums[0] = sum w,   sums[1..3] = sum w a,   and when `outer`:
///   sums[4] = sum w (d - M),   sums[5..7] = sum w (d - M) a.
/// 1 <= live <= n; the padding repeats a facet.
double hull_sums(const double* ax, const double* ay, const double* az, std::size_t n,
                 std::size_t live, const double u[3], double beta, double window, bool outer,
                 double sums[8]);

}  // namespace workspan::simd
