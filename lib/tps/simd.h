// SPDX-License-Identifier: GPL-3.0-or-later
// The spline's hot loops, compiled for several instruction sets in one binary (Google
// Highway) and chosen at run time: kernel-matrix assembly and the evaluation of g and of its
// Jacobian. Raw pointers and sizes only: no Eigen type crosses into the code compiled for
// other instruction sets (tps/simd.cpp).
//
// The instruction set is the best one the CPU has (AVX-512 "avx3", "avx2", "sse4", "ssse3",
// or the portable "scalar" baseline, SSE2 on x86-64). The environment variable WORKSPAN_SIMD
// forces a lower one; select_simd_target does the same from code (tests run every target).
#pragma once

#include <cstddef>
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

/// "avx3 (AVX-512; this CPU: avx3 avx2 sse4 ssse3 scalar)": for --version and bench headers.
std::string describe();

/// K (eq. 4) for centres (cx, cy, cz)[0..n): K[i + j * n] = U(||c_i - c_j||) for i >= j
/// (column-major lower triangle with the diagonal; the strictly upper part is not written).
void kernel_matrix_lower(Kernel kernel, const double* cx, const double* cy, const double* cz,
                         std::size_t n, double support, double* K);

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
