// SPDX-License-Identifier: GPL-3.0-or-later
// The dense fit's Cholesky factorisations (tps/system.cpp), blocked on workspan's own threads
// with OpenBLAS on one thread inside each call.
//
// Right-looking, in blocks of kCholeskyBlock columns: the diagonal block by LAPACK's potrf, the
// panel beside it by trsm and the trailing triangle by syrk and gemm, the panel and the
// trailing update cut into one part per thread (the trailing one into parts of equal work).
// At the fit's sizes OpenBLAS's own potrf leaves its second thread partly idle, and its one-
// thread path is slower than these blocks on one thread; the whole dense fit was 5-7 % faster
// with them at n = 1,000 and 2,000 (bench/README.md has the runs). The parts are fixed by the
// thread count, and each BLAS call runs on one thread, so a given thread count gives the same
// bits every run. A matrix of fewer than two blocks goes to LAPACK's potrf whole, as
// OpenBLAS's thread count stands.
#pragma once

namespace workspan {

/// Columns per block.
inline constexpr int kCholeskyBlock = 192;

/// A = U^T U: the upper triangle of the m by m float matrix A (column-major, leading dimension
/// lda >= m) replaced by U, on `threads` threads (1 to the hardware's; fewer when the system
/// refuses one). The strictly lower triangle is not read or written. Returns LAPACK's info: 0,
/// or k > 0 when the leading minor of order k is not positive definite (A is then partly
/// overwritten, as by spotrf).
int blocked_cholesky_upper(float* A, int m, int lda, int threads);

/// A = L L^T: the lower triangle of the m by m double matrix A replaced by L, as above (the
/// strictly upper triangle is not read or written).
int blocked_cholesky_lower(double* A, int m, int lda, int threads);

}  // namespace workspan
