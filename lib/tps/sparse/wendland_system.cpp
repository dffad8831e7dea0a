// SPDX-License-Identifier: GPL-3.0-or-later
#include "tps/sparse/wendland_system.h"

#include <Eigen/Cholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/format.h"
#include "common/plugin.h"
#include "tps/kernel.h"
#include "tps/sparse/cholmod_plugin/cholmod_solver.h"
#include "tps/sparse/neighbour_grid.h"
#include "tps/spread.h"

namespace workspan {
namespace {

// The sparse Cholesky factorisation of K + lambda I: CHOLMOD through Eigen's wrapper
// (Eigen/CholmodSupport), in a plugin loaded on first use (tps/sparse/cholmod_plugin/), so that
// the program binds CHOLMOD and what it brings only when a Wendland system is solved.
//
// The wrapper is CholmodDecomposition in its default mode: it leaves the choice between a
// simplicial and a supernodal factor to CHOLMOD (supernodal = CHOLMOD_AUTO, final_asis = 1),
// exactly as the hand-made RAII wrapper it replaced did (cholmod_l_start's defaults), so every
// fit keeps its bits. CholmodSupernodalLLT, tried first, always factors supernodally and so
// changes the last bits of the small fits, where CHOLMOD picks the simplicial factor (12 of 20
// reference fits of 7 to 400 pairs by `workspan tps fit --kernel wendland` changed in the 16th
// digit); and it is no faster.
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
const WorkspanCholmodApi& cholmod_api() {
  static const WorkspanCholmodApi* api = []() -> const WorkspanCholmodApi* {
    std::string errors;
    if (void* f = find_plugin_symbol(WORKSPAN_CHOLMOD_PLUGIN_NAME, WORKSPAN_CHOLMOD_PLUGIN_PATH,
                                     "workspan_cholmod_api",
                                     reinterpret_cast<const void*>(&cholmod_api), errors))
      return reinterpret_cast<WorkspanCholmodApiFn>(f)();
    throw ComputeError("cannot solve the Wendland system: the plugin " WORKSPAN_CHOLMOD_PLUGIN_NAME
                       " did not load (" +
                       errors + "); rebuild workspan or use a dense kernel");
  }();
  return *api;
}

/// One matrix and its factor in the plugin, freed with the object.
class SparseCholesky {
 public:
  SparseCholesky(std::int64_t n, std::int64_t nonzeros)
      : api_(cholmod_api()), h_(api_.create(n, nonzeros)), n_(n) {
    if (!h_) throw ComputeError("out of memory allocating the Wendland matrix K");
  }
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;
  ~SparseCholesky() { api_.destroy(h_); }
  std::int64_t* colptr() { return api_.colptr(h_); }
  std::int64_t* rowind() { return api_.rowind(h_); }
  double* values() { return api_.values(h_); }
  int analyse(double* factor_nonzeros) { return api_.analyse(h_, factor_nonzeros); }
  int factorize(std::int64_t* failed_row, int* status) {
    return api_.factorize(h_, failed_row, status);
  }
  double rcond() { return api_.rcond(h_); }
  /// X = (K + lambda I)^-1 B for a dense #n by k block B.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B) {
    Eigen::MatrixXd X(B.rows(), B.cols());
    if (B.rows() != n_ || api_.solve(h_, B.cols(), B.data(), X.data()) != 0)
      throw ComputeError("CHOLMOD could not solve the Wendland system (out of memory?)");
    return X;
  }

 private:
  const WorkspanCholmodApi& api_;
  WorkspanCholmod* h_;
  std::int64_t n_;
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
                     format_g(support) + ": pass e.g. " + param("spline.support") + " 0.05");
  }
  if (!(lambda >= 0.0) || !std::isfinite(lambda)) {
    throw InputError("lambda must be finite and >= 0, got " + format_g(lambda));
  }
  // The neighbour grid has cells of the support's size: one far below the landmarks' spread
  // would need more cells than any index holds (and couples no two landmarks anyway).
  const double extent = (source.colwise().maxCoeff() - source.colwise().minCoeff()).maxCoeff();
  if (support < 1e-6 * extent) {
    throw InputError(
        "the Wendland support is below a millionth of the landmarks' extent, so no "
        "two landmarks would interact; give " +
        param("spline.support") + " about a tenth of their extent");
  }
}

/// Throw when the sources span no volume: P (eq. 5) then has dependent columns and the
/// Schur complement P^T K^-1 P is singular.
void check_not_coplanar(const Eigen::MatrixX3d& X) {
  const Eigen::MatrixX3d C = X.rowwise() - X.colwise().mean();
  const Eigen::Vector3d s = singular_values(C);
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
  std::vector<std::int64_t> col_count(static_cast<std::size_t>(n), 0);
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
                                    : " with different targets: drop one or pass " +
                                          param("spline.lambda") + " > 0") +
                       "; with lambda = 0 the system is singular");
  }
  std::int64_t nnz = 0;
  for (const auto c : col_count) nnz += c;
  SparseCholesky chol(n, nnz);
  std::int64_t* Ap = chol.colptr();
  std::int64_t* Ai = chol.rowind();
  double* Ax = chol.values();
  Ap[0] = 0;
  for (Eigen::Index j = 0; j < n; ++j) Ap[j + 1] = Ap[j] + col_count[j];
  std::vector<std::pair<std::int64_t, double>> column;
  for (Eigen::Index j = 0; j < n; ++j) {
    column.clear();
    grid.for_each_within(source.row(j).transpose(), R, [&](Eigen::Index k, double d2) {
      const Eigen::Index i = order[k];
      if (i < j) return;
      column.emplace_back(
          i, kernel_value(Kernel::Wendland, std::sqrt(d2), R) + (i == j ? lambda : 0.0));
    });
    std::sort(column.begin(), column.end());
    std::int64_t p = Ap[j];
    for (const auto& [i, v] : column) {
      Ai[p] = i;
      Ax[p++] = v;
    }
  }

  // Symbolic analysis gives nnz(L) before the numeric factor is allocated.
  double factor_nonzeros = 0.0;
  if (chol.analyse(&factor_nonzeros) != 0) {
    throw ComputeError("CHOLMOD could not analyse the Wendland matrix (out of memory?)");
  }
  const double factor_bytes = 8.0 * 1.2 * factor_nonzeros;  // values, plus supernodal padding
  if (16.0 * nnz + factor_bytes > limits.max_bytes) {
    throw ComputeError("the Cholesky factor of the Wendland matrix would need ~" +
                       format_g(factor_bytes / 1e9) + " GB (limit " +
                       format_g(limits.max_bytes / 1e9) + " GB): use a smaller " +
                       param("spline.support") + " than " + format_g(R) + " m");
  }
  std::int64_t failed_row = -1;
  int status = 0;
  const int factored = chol.factorize(&failed_row, &status);
  if (factored == 1) {
    const std::string row = failed_row >= 0 ? std::to_string(failed_row + 1) : "?";
    throw ComputeError("the Wendland system is not positive definite at source row " + row +
                       " (near-duplicate landmarks?): drop duplicates or pass " +
                       param("spline.lambda") + " > 0, e.g. " + format_g(1e-8));
  }
  if (factored != 0) {
    throw ComputeError("CHOLMOD failed to factor the Wendland matrix (status " +
                       std::to_string(status) + ", out of memory?)");
  }
  const double rcond = chol.rcond();
  const auto solve = [&chol](const Eigen::MatrixXd& B) { return chol.solve(B); };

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
      for (std::int64_t p = Ap[j]; p < Ap[j + 1]; ++p) {
        const std::int64_t i = Ai[p];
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
  out.factor_nonzeros = factor_nonzeros;
  return out;
}

}  // namespace workspan
