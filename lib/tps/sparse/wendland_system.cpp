// SPDX-License-Identifier: GPL-3.0-or-later
#include "tps/sparse/wendland_system.h"

#include <Eigen/CholmodSupport>
#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/format.h"
#include "tps/kernel.h"
#include "tps/sparse/neighbour_grid.h"

namespace workspan {
namespace {

// K + lambda I, lower triangle, in CHOLMOD's index type (SuiteSparse_long, so that CHOLMOD's
// cholmod_l_* routines take it as it is).
using SparseK = Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;

// Eigen's wrapper of CHOLMOD's Cholesky factorisation (Eigen/CholmodSupport), quiet (errors
// are read from the status, never printed), with the factor exposed for what Eigen does not
// report: the column at which a factorisation failed and the reciprocal condition estimate.
//
// CholmodDecomposition in its default mode leaves the choice between a simplicial and a
// supernodal factor to CHOLMOD (supernodal = CHOLMOD_AUTO, final_asis = 1), exactly as the
// hand-made RAII wrapper this replaces did (cholmod_l_start's defaults), so every fit keeps
// its bits. CholmodSupernodalLLT, tried first, always factors supernodally and so changes the
// last bits of the small fits, where CHOLMOD picks the simplicial factor (12 of 20 reference
// fits of 7 to 400 pairs by `workspan tps fit --kernel wendland` changed in the 16th digit);
// and it is no faster.
// Measured on the benchmark's sparse case (bench/spline: boundary_landmarks(n, 7), a support
// of ~40 neighbours), n = 20000, the three builds alternating in one run, 10 times each, on 2
// shared cores (load ~3), seconds of fit_wendland_sparse, min / median / max:
//   hand-made wrapper (b803359)    0.570 / 0.605 / 0.756 s
//   CholmodSupernodalLLT           0.549 / 0.593 / 0.845 s
//   CholmodDecomposition (this)    0.557 / 0.602 / 0.709 s
// peak RSS 94 MB and the relative residual 1.4006923079437341e-15 the same in all three:
//   for i in $(seq 1 10); do for v in ref sn auto; do
//     $v/bin/workspan_bench_spline --child-wendland 20000; done; done
// (ref, sn, auto: builds of b803359, of this file with CholmodSupernodalLLT, of this file).
// The factorisation is the same CHOLMOD call either way; the wrapper is the simpler one.
class WendlandCholesky : public Eigen::CholmodDecomposition<SparseK, Eigen::Lower> {
 public:
  WendlandCholesky() {
    cholmod().print = 0;
    cholmod().error_handler = nullptr;
    cholmod().quick_return_if_not_posdef = 1;
  }
  cholmod_factor* factor() { return m_cholmodFactor; }
};

void check_inputs(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target, double support,
                  double lambda) {
  if (source.rows() != target.rows()) {
    throw InputError("source has " + std::to_string(source.rows()) + " landmarks but target has " +
                     std::to_string(target.rows()) + ": give one target row per source row");
  }
  if (source.rows() < 4) {
    throw InputError("the affine part of the spline needs at least 4 landmarks, got " +
                     std::to_string(source.rows()));
  }
  for (const auto* m : {&source, &target}) {
    for (Eigen::Index i = 0; i < m->rows(); ++i) {
      if (!m->row(i).allFinite()) {
        throw InputError(std::string(m == &source ? "source" : "target") + " landmark row " +
                         std::to_string(i + 1) + " is not finite (NaN or Inf): fix or drop it");
      }
    }
  }
  if (!(support > 0.0) || !std::isfinite(support)) {
    throw InputError("Wendland support must be a finite radius > 0 metres, got " +
                     format_g(support) + ": pass e.g. --support 0.05");
  }
  if (!(lambda >= 0.0) || !std::isfinite(lambda)) {
    throw InputError("lambda must be finite and >= 0, got " + format_g(lambda));
  }
}

/// Throw when the sources span no volume: P (eq. 5) then has dependent columns and the
/// Schur complement P^T K^-1 P is singular.
void check_not_coplanar(const Eigen::MatrixX3d& X) {
  const Eigen::MatrixX3d C = X.rowwise() - X.colwise().mean();
  const Eigen::JacobiSVD<Eigen::MatrixX3d> svd(C);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s[2] > 1e-9 * s[0])) {
    throw InputError("the source landmarks are coplanar or collinear (singular values " +
                     format_g(s[0]) + ", " + format_g(s[1]) + ", " + format_g(s[2]) +
                     "): the affine part needs landmarks that span a volume");
  }
}

}  // namespace

WendlandSystemSolution solve_wendland_system(const Eigen::MatrixX3d& source,
                                             const Eigen::MatrixX3d& target, double support,
                                             double lambda, const SparseFitLimits& limits) {
  check_inputs(source, target, support, lambda);
  check_not_coplanar(source);
  const Eigen::Index n = source.rows();
  const double R = support;
  const NeighbourGrid grid(source, R);
  const auto& order = grid.order();

  // Estimate nnz(K) from a sample of rows before touching the full neighbourhood, so that a
  // support covering everything fails in milliseconds rather than after minutes.
  {
    const Eigen::Index samples = std::min<Eigen::Index>(n, 2000);
    double count = 0.0;
    for (Eigen::Index s = 0; s < samples; ++s) {
      const Eigen::Index i = s * n / samples;
      grid.for_each_within(source.row(i).transpose(), R, [&](Eigen::Index, double) { ++count; });
    }
    const double nnz_lower = 0.5 * (count / static_cast<double>(samples) * n + n);
    const double bytes = 16.0 * nnz_lower;  // value + row index per stored entry
    if (bytes > limits.max_bytes) {
      const double shrink = std::sqrt(limits.max_bytes / bytes);
      throw ComputeError("Wendland support " + format_g(R) + " m couples each landmark with ~" +
                         format_g(count / samples) + " others: K alone would need ~" +
                         format_g(bytes / 1e9) + " GB (limit " + format_g(limits.max_bytes / 1e9) +
                         " GB); use a support of at most ~" + format_g(R * shrink) +
                         " m or a dense kernel");
    }
  }

  // Lower triangle of K + lambda I in compressed columns, two passes (count, fill), entries
  // of each column in increasing row order. Column j holds rows i >= j with ||s_i - s_j|| < R.
  std::vector<SuiteSparse_long> col_count(static_cast<std::size_t>(n), 0);
  std::vector<Eigen::Index> first_duplicate;  // pairs (i, j), i > j, of coincident sources
  for (Eigen::Index j = 0; j < n; ++j) {
    grid.for_each_within(source.row(j).transpose(), R, [&](Eigen::Index k, double d2) {
      const Eigen::Index i = order[k];
      if (i < j) return;
      ++col_count[j];
      if (i != j && d2 == 0.0 && first_duplicate.empty()) first_duplicate = {i, j};
    });
  }
  if (!first_duplicate.empty() && lambda == 0.0) {
    const bool same_target = target.row(first_duplicate[0]) == target.row(first_duplicate[1]);
    throw ComputeError("source landmarks at rows " + std::to_string(first_duplicate[1] + 1) +
                       " and " + std::to_string(first_duplicate[0] + 1) + " coincide" +
                       (same_target ? " (same target): drop one of them"
                                    : " with different targets: drop one or pass --lambda > 0") +
                       "; with lambda = 0 the system is singular");
  }
  SuiteSparse_long nnz = 0;
  for (const auto c : col_count) nnz += c;
  SparseK A(n, n);
  try {
    A.resizeNonZeros(static_cast<Eigen::Index>(nnz));
  } catch (const std::bad_alloc&) {
    throw ComputeError("out of memory allocating the Wendland matrix K");
  }
  SuiteSparse_long* Ap = A.outerIndexPtr();
  SuiteSparse_long* Ai = A.innerIndexPtr();
  double* Ax = A.valuePtr();
  Ap[0] = 0;
  for (Eigen::Index j = 0; j < n; ++j) Ap[j + 1] = Ap[j] + col_count[j];
  std::vector<std::pair<SuiteSparse_long, double>> column;
  for (Eigen::Index j = 0; j < n; ++j) {
    column.clear();
    grid.for_each_within(source.row(j).transpose(), R, [&](Eigen::Index k, double d2) {
      const Eigen::Index i = order[k];
      if (i < j) return;
      column.emplace_back(
          i, kernel_value(Kernel::Wendland, std::sqrt(d2), R) + (i == j ? lambda : 0.0));
    });
    std::sort(column.begin(), column.end());
    SuiteSparse_long p = Ap[j];
    for (const auto& [i, v] : column) {
      Ai[p] = i;
      Ax[p++] = v;
    }
  }

  // Symbolic analysis gives nnz(L) before the numeric factor is allocated.
  WendlandCholesky chol;
  chol.analyzePattern(A);
  if (!chol.factor()) {
    throw ComputeError("CHOLMOD could not analyse the Wendland matrix (out of memory?)");
  }
  const double factor_bytes = 8.0 * 1.2 * chol.cholmod().lnz;  // values, plus supernodal padding
  if (16.0 * nnz + factor_bytes > limits.max_bytes) {
    throw ComputeError("the Cholesky factor of the Wendland matrix would need ~" +
                       format_g(factor_bytes / 1e9) + " GB (limit " +
                       format_g(limits.max_bytes / 1e9) + " GB): use a smaller --support than " +
                       format_g(R) + " m");
  }
  chol.factorize(A);
  if (chol.cholmod().status == CHOLMOD_NOT_POSDEF) {
    const auto minor = static_cast<std::size_t>(chol.factor()->minor);
    const auto* perm = static_cast<const SuiteSparse_long*>(chol.factor()->Perm);
    const std::string row =
        (perm && minor < static_cast<std::size_t>(n)) ? std::to_string(perm[minor] + 1) : "?";
    throw ComputeError("the Wendland system is not positive definite at source row " + row +
                       " (near-duplicate landmarks?): drop duplicates or pass --lambda > 0, e.g. " +
                       format_g(1e-8));
  }
  if (chol.cholmod().status < CHOLMOD_OK) {
    throw ComputeError("CHOLMOD failed to factor the Wendland matrix (status " +
                       std::to_string(chol.cholmod().status) + ", out of memory?)");
  }
  const double rcond = cholmod_l_rcond(chol.factor(), &chol.cholmod());
  // X = (K + lambda I)^-1 B for a dense #n by k block B.
  const auto solve = [&chol](const auto& B) {
    Eigen::MatrixXd X = chol.solve(B);
    if (chol.info() != Eigen::Success) {
      throw ComputeError("CHOLMOD could not solve the Wendland system (out of memory?)");
    }
    return X;
  };

  // P in centred, scaled coordinates: its columns then have comparable size and the 4 by 4
  // Schur complement stays well conditioned wherever the workspace sits.
  const Eigen::RowVector3d centre = source.colwise().mean();
  const double scale = std::max((source.rowwise() - centre).cwiseAbs().maxCoeff(), 1e-300);
  Eigen::MatrixXd P(n, 4);
  P.col(0).setOnes();
  P.rightCols(3) = (source.rowwise() - centre) / scale;

  // y = (K + lambda I) x from the stored lower triangle.
  const auto multiply = [&](const Eigen::MatrixX3d& x) {
    Eigen::MatrixX3d y = Eigen::MatrixX3d::Zero(n, 3);
    for (Eigen::Index j = 0; j < n; ++j) {
      for (SuiteSparse_long p = Ap[j]; p < Ap[j + 1]; ++p) {
        const SuiteSparse_long i = Ai[p];
        y.row(i) += Ax[p] * x.row(j);
        if (i != j) y.row(j) += Ax[p] * x.row(i);
      }
    }
    return y;
  };

  // Schur complement (eq. 7 eliminated): S = P^T K^-1 P, S b = P^T K^-1 r1 - r2,
  // K w = r1 - P b. Used twice: the solve and one step of iterative refinement.
  const Eigen::MatrixXd KiP = solve(P);
  const Eigen::Matrix4d S = P.transpose() * KiP;
  const Eigen::LDLT<Eigen::Matrix4d> schur(S);
  if (schur.info() != Eigen::Success || !(schur.vectorD().minCoeff() > 0.0)) {
    throw ComputeError(
        "the Schur complement P^T K^-1 P is singular: the source landmarks do not "
        "span a volume at this support; use more landmarks or a larger support");
  }
  const auto solve_saddle = [&](const Eigen::MatrixX3d& r1, const Eigen::Matrix<double, 4, 3>& r2,
                                Eigen::MatrixX3d& w, Eigen::Matrix<double, 4, 3>& b) {
    const Eigen::MatrixXd Kir1 = solve(r1);
    b = schur.solve(P.transpose() * Kir1 - r2);
    w = Kir1 - KiP * b;
  };
  Eigen::MatrixX3d w;
  Eigen::Matrix<double, 4, 3> b;
  solve_saddle(target, Eigen::Matrix<double, 4, 3>::Zero(), w, b);
  {
    const Eigen::MatrixX3d r1 = target - multiply(w) - P * b;
    const Eigen::Matrix<double, 4, 3> r2 = -P.transpose() * w;
    Eigen::MatrixX3d dw;
    Eigen::Matrix<double, 4, 3> db;
    solve_saddle(r1, r2, dw, db);
    w += dw;
    b += db;
  }

  WendlandSystemSolution out;
  out.weights = w;
  // Back to metres: b0' + B'^T (x - c) / s = (b0' - B'^T c / s) + (B' / s)^T x.
  out.affine.row(0) = b.row(0) - centre * b.bottomRows(3) / scale;
  out.affine.bottomRows(3) = b.bottomRows(3) / scale;
  const Eigen::MatrixX3d Kw = multiply(w) - lambda * w;
  out.residuals = Kw + P * b - target;
  out.bending_energy = (w.transpose() * Kw).trace();
  out.rcond = rcond;
  out.nonzeros = static_cast<std::size_t>(nnz);
  out.factor_nonzeros = chol.cholmod().lnz;
  return out;
}

}  // namespace workspan
