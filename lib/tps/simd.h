// SPDX-License-Identifier: GPL-3.0-or-later
// The spline's hot loops, compiled for several instruction sets in one binary (Google
// Highway's headers) and chosen at run time (tps/dispatch.h): kernel-matrix assembly, the
// dense fit's narrow symmetric products and projection, and the evaluation of g and of its
// Jacobian. Raw pointers and sizes only: no Eigen type crosses into the code compiled for
// other instruction sets (tps/simd.cpp).
//
// The instruction set is the best one the CPU has (AVX-512 "avx3", "avx2", "sse4", "ssse3",
// or the portable "scalar" baseline, SSE2 on x86-64). The environment variable WORKSPAN_SIMD
// forces a lower one; select_target does the same from code (tests run every target).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "tps/kernel.h"

namespace workspan::simd {

/// The targets this build has code for and the CPU runs, best first: names as for
/// WORKSPAN_SIMD ("avx3", "avx2", "sse4", "ssse3", "scalar").
std::vector<std::string> available_targets();

/// The target the hot loops use now (one of available_targets()).
std::string current_target();

/// Use `name` ("auto" or "" for the best one the CPU has, else one of the names above and
/// any lower one the CPU has). Throws InputError naming the value, what the CPU offers and
/// the fix when the name is unknown or the CPU lacks it. Not thread-safe against running
/// evaluations: call it before evaluating.
void select_target(const std::string& name);

/// Apply WORKSPAN_SIMD from the environment (once per process; later calls do nothing and
/// select_target still works). Throws InputError as select_target does, naming the variable.
void select_target_from_environment();

/// For tests: behave as on a CPU that runs only the targets in `mask` (Highway's HWY_AVX3,
/// HWY_AVX2, HWY_SSE4, HWY_SSSE3 bits; the baseline always), and use the best of them; 0
/// returns to this CPU's targets.
void set_cpu_targets_for_test(std::int64_t mask);

/// "avx3 (AVX-512; this CPU: avx3 avx2 sse4 ssse3 scalar)": for --version and bench headers.
std::string describe();

/// K (eq. 4) for centres (cx, cy, cz)[0..n): K[i + j * n] = U(||c_i - c_j||) for i >= j
/// (column-major lower triangle with the diagonal; the strictly upper part is not written),
/// the columns j in [begin, end) only (each entry the same bits whatever the range).
void kernel_matrix_lower(Kernel kernel, const double* cx, const double* cy, const double* cz,
                         std::size_t n, double support, std::size_t begin, std::size_t end,
                         double* K);
/// All n columns.
inline void kernel_matrix_lower(Kernel kernel, const double* cx, const double* cy, const double* cz,
                                std::size_t n, double support, double* K) {
  kernel_matrix_lower(kernel, cx, cy, cz, n, support, 0, n, K);
}

/// Y += A X over the columns [begin, end) of A's lower triangle, for a symmetric A (m by m,
/// column-major, leading dimension lda; only the lower triangle with the diagonal is read)
/// and X, Y (m by k, column-major, leading dimension m, 1 <= k <= 4). For each column j in
/// the range: Y_j += A_jj X_j + sum_{i > j} A_ij X_i and Y_i += A_ij X_j for i > j, so that
/// the sums over a partition of [0, m) into ranges, each into its own Y, add up to A X.
/// Reads A once (the narrow products of the dense fit are bound by memory).
void symmetric_lower_product(const double* A, std::size_t lda, std::size_t m, const double* X,
                             std::size_t k, std::size_t begin, std::size_t end, double* Y);

/// The null-space projection of the dense fit, in place, over the columns [begin, end) of the
/// lower triangle of K (n by n, column-major): M = K - V X^T - X V^T (V and X n by 4,
/// column-major), and on rows and columns from 4 on A = sign M + lambda I. colsum (n - 4
/// entries, A's indices) gains the absolute values of A's entries of these columns, each
/// entry to its column and, off the diagonal, to its row: over every column, the column sums
/// of |A|, whose largest is ||A||_1.
void project_lower(double* K, std::size_t n, const double* V, const double* X, double sign,
                   double lambda, std::size_t begin, std::size_t end, double* colsum);

/// The evaluation layout of a fitted spline: normalised centres and weights as separate
/// coordinate arrays of `count` entries, a multiple of kCentreBlock (padding centres have
/// zero weight), the normalisation x^ = (x - centre) * inv_scale and the affine part.
constexpr std::size_t kCentreBlock = 8;
struct Centres {
  const double* x;
  const double* y;
  const double* z;
  const double* wx;
  const double* wy;
  const double* wz;
  std::size_t count;
  Kernel kernel;
  double support;        ///< in normalised units
  double centre[3];      ///< normalisation offset
  double inv_scale;      ///< 1 / normalisation scale
  const double* affine;  ///< 4 by 3 column-major: b0; b1..b3 (output k in column k)
};

/// g at m points: point i is (x[0][i], x[1][i], x[2][i]) and g_k goes to out[k][i]. No heap
/// allocation.
void evaluate(const Centres& c, const double* const x[3], std::size_t m, double* const out[3]);

/// dg/dx at m points: entry 3 r + col of point i (d g_r / d x_col) goes to out[3 r + col][i].
/// No heap allocation.
void jacobian(const Centres& c, const double* const x[3], std::size_t m, double* const out[9]);

}  // namespace workspan::simd
