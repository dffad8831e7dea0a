// SPDX-License-Identifier: GPL-3.0-or-later
// The dense system L [w; b] = Q of eq. 4-7, factored once per set of sources (tps/system.h),
// and the checks and normalisation of the landmarks that fit_tps and the sparse fit share.
#include "tps/system.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "common/error.h"
#include "common/format.h"
#include "common/memory.h"
#include "common/parallel.h"
#include "common/threads.h"
#include "tps/cholesky.h"
#include "tps/inverse_norm.h"
#include "tps/lapack.h"
#include "tps/simd.h"
#include "tps/spread.h"

namespace workspan {
namespace {

// A system whose condition estimate exceeds this loses more than ~3 of the 16 digits of a
// double in w and b beyond what the landmarks warrant: refuse it rather than return a map
// that may be wrong by centimetres.
constexpr double kMaxCondition = 1e13;

// Landmarks closer than this (normalised units, i.e. relative to the landmark spread) count
// as the same point.
constexpr double kDuplicateTolerance = 1e-12;

// The advice of every numerical failure of the dense fit.
std::string fix_advice() {
  return "; remove nearly coincident landmarks or smooth with " + param("spline.lambda") +
         " > 0 (e.g. 1e-6)";
}

// Copy the lower triangle of K into the upper one, in tiles.
void mirror_lower(Eigen::MatrixXd& K) {
  const Eigen::Index n = K.rows();
  constexpr Eigen::Index kTile = 32;
  for (Eigen::Index j0 = 0; j0 < n; j0 += kTile)
    for (Eigen::Index i0 = j0; i0 < n; i0 += kTile)
      for (Eigen::Index j = j0; j < std::min(n, j0 + kTile); ++j)
        for (Eigen::Index i = std::max(i0, j + 1); i < std::min(n, i0 + kTile); ++i)
          K(j, i) = K(i, j);
}

int lapack_int(Eigen::Index v) {
  if (v > Eigen::Index(std::numeric_limits<int>::max()))
    throw InputError("too many landmarks (" + std::to_string(v) +
                     ") for the dense fit; use the wendland kernel (sparse fit)");
  return int(v);
}

// 1-based row list for messages.
std::string rows_text(Eigen::Index a, Eigen::Index b) {
  return std::to_string(a + 1) + " and " + std::to_string(b + 1);
}

// --- The checks of check_fit_input, one question each, so that TpsSystem can ask the ones
// about the sources alone.

void check_counts(Eigen::Index sources, Eigen::Index targets) {
  if (sources != targets) {
    throw InputError("source and target landmarks differ in number (" + std::to_string(sources) +
                     " and " + std::to_string(targets) +
                     "); row i of the source must pair with row i of the target");
  }
}

// Why `rows` landmark pairs are too few, or "".
std::string too_few_problem(Eigen::Index rows) {
  if (rows >= 4) return {};
  return "only " + std::to_string(rows) +
         " landmark pairs; the affine part of the spline needs at least 4 that are not coplanar";
}

// Coordinates beyond this (metres, or whatever unit the landmarks share) are refused: the
// kernel's r^2 ln r^2 and the sums over landmarks overflow a double from about 1e150 (a target
// at 1e300 gave a spline whose residual was inf, written with exit 0; sources at 1e300 were
// "coplanar").
constexpr double kMaxLandmarkCoordinate = 1e100;

// The first row of M that is not finite, or past kMaxLandmarkCoordinate, as a message ("" when
// none is).
std::string not_finite_problem(const Eigen::MatrixX3d& M, const char* which) {
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    if (!M.row(i).allFinite()) {
      return std::string(which) + " landmark " + std::to_string(i + 1) +
             " is not finite (NaN or Inf); fix or remove it";
    }
    if (!(M.row(i).cwiseAbs().maxCoeff() <= kMaxLandmarkCoordinate)) {
      return std::string(which) + " landmark " + std::to_string(i + 1) + " has a coordinate of " +
             format_g(M.row(i).cwiseAbs().maxCoeff()) + ", beyond " +
             format_g(kMaxLandmarkCoordinate) +
             ", where the spline's sums overflow; give the coordinates in metres";
    }
  }
  return {};
}

// --- normalise_landmarks in two halves: what the sources alone decide, and the targets.

struct NormalisedSources {
  Eigen::MatrixX3d C;  // #c by 3 kept sources, (source - centre) / scale
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double scale = 1.0;
  bool merged = false;             // some sources were merged (lambda = 0): see `kept`
  std::vector<Eigen::Index> kept;  // when merged: the source row of each row of C
  // At lambda = 0: the coincident sources (a, b), in the order normalise_landmarks compares
  // them; each pair must have one target.
  std::vector<std::pair<Eigen::Index, Eigen::Index>> equal;
  std::string problem;  // why the sources determine no spline ("" when they do)
};

// Centre and scale the sources and find coincident ones. A problem is reported in
// `problem`; `equal` is filled unless the sources are one point or coplanar, so that a target
// conflict can be reported before a shortage of distinct pairs, as normalise_landmarks does.
NormalisedSources normalise_sources(const Eigen::MatrixX3d& source, double lambda) {
  NormalisedSources ns;
  ns.centre = source.colwise().mean().transpose();
  const Eigen::MatrixX3d centred = source.rowwise() - ns.centre.transpose();
  ns.scale = centred.rowwise().norm().maxCoeff();
  if (!(ns.scale > 0.0)) {
    ns.problem =
        "all source landmarks are the same point; the spline needs at least 4 "
        "landmarks that are not coplanar";
    return ns;
  }
  Eigen::MatrixX3d C = centred / ns.scale;

  // Coplanar (or collinear) sources leave the affine part b1..b3 undetermined.
  {
    const Eigen::Vector3d sv = singular_values(C);
    if (sv(2) <= 1e-9 * sv(0)) {
      ns.problem =
          "the source landmarks are coplanar (or collinear), so the affine part of "
          "the spline is undetermined; use landmarks that span 3D";
      return ns;
    }
  }

  // Duplicate sources: at lambda = 0 the same point cannot map to two targets, and two equal
  // pairs make K singular, so equal pairs are merged. At lambda > 0 duplicates are legitimate
  // (repeated noisy measurements) and K + lambda I stays regular.
  {
    std::vector<Eigen::Index> order(std::size_t(C.rows()));
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    std::sort(order.begin(), order.end(), [&C](Eigen::Index a, Eigen::Index b) {
      for (int d = 0; d < 3; ++d)
        if (C(a, d) != C(b, d)) return C(a, d) < C(b, d);
      return a < b;
    });
    std::vector<char> keep(order.size(), 1);
    for (std::size_t k = 1; k < order.size(); ++k) {
      const Eigen::Index a = order[k - 1], b = order[k];
      if ((C.row(a) - C.row(b)).cwiseAbs().maxCoeff() > kDuplicateTolerance) continue;
      if (lambda > 0.0) continue;
      ns.equal.emplace_back(a, b);
      keep[std::size_t(std::max(a, b))] = 0;  // keep the first of a run of equal pairs
      ns.merged = true;
    }
    if (ns.merged) {
      Eigen::Index m = 0;
      for (Eigen::Index i = 0; i < C.rows(); ++i) {
        if (!keep[std::size_t(i)]) continue;
        C.row(m) = C.row(i);
        ns.kept.push_back(i);
        ++m;
      }
      C.conservativeResize(m, 3);
    }
  }
  if (C.rows() < 4) {
    ns.problem = "only " + std::to_string(C.rows()) +
                 " distinct landmark pairs; the affine part needs at least 4";
  }
  ns.C = std::move(C);
  return ns;
}

// The first pair of coincident sources with different targets, as a message ("" if none).
std::string target_conflict(const NormalisedSources& ns, const Eigen::MatrixX3d& target) {
  if (ns.equal.empty()) return {};
  const double tscale = 1.0 + target.cwiseAbs().maxCoeff();
  for (const auto& [a, b] : ns.equal) {
    if ((target.row(a) - target.row(b)).cwiseAbs().maxCoeff() > kDuplicateTolerance * tscale) {
      return "source landmarks " + rows_text(std::min(a, b), std::max(a, b)) +
             " are the same point but have different targets; remove one of the pairs, or "
             "smooth with " +
             param("spline.lambda") + " > 0";
    }
  }
  return {};
}

// The targets of the kept pairs.
Eigen::MatrixX3d kept_targets(const NormalisedSources& ns, const Eigen::MatrixX3d& target) {
  if (!ns.merged) return target;
  Eigen::MatrixX3d T(static_cast<Eigen::Index>(ns.kept.size()), 3);
  for (std::size_t r = 0; r < ns.kept.size(); ++r)
    T.row(static_cast<Eigen::Index>(r)) = target.row(ns.kept[r]);
  return T;
}

// --- The two dense solvers: each factors L for the sources once, then solves for targets.

std::string badly_conditioned(double condition) {
  return "the spline system is badly conditioned (condition estimate " + format_g(condition) + ")" +
         fix_advice();
}

// What a factorisation found: the 1-norm condition estimate, or why it failed.
struct Factorisation {
  Eigen::ComputationInfo info = Eigen::Success;
  double condition = std::numeric_limits<double>::quiet_NaN();
  std::string message;  // when info != Success
};

// The normalised solution of one target: kernel weights, affine part, sum_k w_k^T K w_k.
struct DenseSolution {
  Eigen::MatrixX3d W;
  Eigen::Matrix<double, 4, 3> B;
  double bending_n = 0.0;
  int refinement_steps = 0;  // SplineParts::refinement_steps
};

// Whether the null-space factorisation of n landmarks tries the float factor (spline.h).
bool tries_float(Kernel kernel, Eigen::Index n, Precision precision) {
  return precision == Precision::Auto && n >= kMixedPrecisionLandmarks &&
         (kernel != Kernel::Paper || n <= kMixedPrecisionPaperLandmarks) && n > 4;
}

// OpenBLAS's threads for the fit and the solves of n landmarks: one for the null-space path
// where the float factor is tried or kept or the Cholesky is blocked (its factorisation runs on
// workspan's own threads, tps/cholesky.h, and the solves are bound by memory),
// blas_thread_count() elsewhere (the LU reference, the small systems, which keep the bits they
// had). OpenBLAS's pool, once woken by a call on two threads, polls (sched_yield) for about
// 0.1 s beside workspan's threads: 4 of 10 fresh processes fitting 1,000 landmarks 20 times took
// 7.0-7.5 ms a fit instead of 5.9-6.3 (best of 20; with OPENBLAS_THREAD_TIMEOUT=20, which the
// command line sets, 10 of 10 fast).
int blas_threads(Solver solver, Eigen::Index n, bool mixed) {
  const bool own = solver == Solver::NullSpace && (mixed || n - 4 >= 2 * kCholeskyBlock);
  return own ? 1 : blas_thread_count();
}

// Solver::NullSpace. P = Q [R1; 0]. With w = Q2 g the side conditions P^T w = 0 hold for
// every g, and eq. 6 splits into (Q2^T (K + s lambda I) Q2) g = Q2^T t and
// R1 b = Q1^T (t - K w).
//
// A = s M22 + lambda I is factored in double (tps/cholesky.h, in place of A), or, under
// Precision::Auto for a large and well enough conditioned A, in float: A is then kept in
// double for the residuals of the refinement, and its float Cholesky factor U (A = U^T U)
// lies in the strictly upper part of M, which nothing else uses, so the mixed path needs no
// memory beyond the double one (fresh memory is slow to provision: a copy of a 4,000 by 4,000
// float matrix took longer here than its factorisation).
struct NullSpaceFactor {
  Eigen::MatrixXd M;      // n by n, lower triangle: Q^T K Q, with M22 replaced by A, or by
                          // A's Cholesky factor (double); strictly upper: U (float)
  Eigen::MatrixXd V;      // n by 4 Householder vectors of Q = I - V Tf V^T
  Eigen::Matrix4d Tf;     // the compact WY factor
  Eigen::Matrix4d R1;     // upper triangular
  Eigen::MatrixXd M21;    // (n - 4) by 4 block of Q^T K Q
  bool mixed = false;     // U is the factor, A is kept
  double anorm = 0.0;     // ||A||_1 (mixed)
  double r1_ratio = 1.0;  // max / min |diag R1|, a bound on the condition of the affine block
  // Mixed: A's double Cholesky factor, made by a later solve whose refinement did not converge
  // and kept for the solves after it (or that it could not be made). (Where the first solve's
  // does not, or the float factor's condition estimate is too large, State::settle replaces
  // the float factor by the double one in place.)
  mutable std::mutex fallback_mutex;
  mutable std::shared_ptr<const Eigen::MatrixXd> fallback;
  mutable bool fallback_failed = false;

  bool has_fallback() const {
    const std::lock_guard<std::mutex> lock(fallback_mutex);
    return fallback || fallback_failed;
  }
};

// Where the float factor U (m by m, upper triangle) lies in M (n by n): its column j in the
// strictly upper part of M's column j + 1 (float rows 0..j, i.e. double rows 0..j/2 < j + 1),
// leading dimension 2n floats.
float* float_factor(Eigen::MatrixXd& M) {
  return reinterpret_cast<float*>(M.data() + M.rows());
}
const float* float_factor(const Eigen::MatrixXd& M) {
  return reinterpret_cast<const float*>(M.data() + M.rows());
}

// U(j, i) = float(A(i, j)) for i >= j and j in [begin, end): those columns of the lower
// triangle of A (m by m, leading dimension lda) into the upper triangle of U (leading dimension
// ldu floats), row by row of A (the columns just written are in cache). The floats are
// written byte-wise (memcpy): the storage is M's doubles, which are never read there.
void float_upper_from_lower(const double* A, Eigen::Index lda, Eigen::Index m, Eigen::Index begin,
                            Eigen::Index end, float* U, Eigen::Index ldu) {
  for (Eigen::Index i = begin; i < m; ++i)
    for (Eigen::Index j = begin; j <= std::min(i, end - 1); ++j) {
      const float v = static_cast<float>(A[i + j * lda]);
      std::memcpy(U + j + i * ldu, &v, sizeof v);
    }
}

// Below this many multiply-adds a narrow product or the projection runs on one thread: the
// threads' start costs more, and the small fits (the maps' hundred landmarks) then give the
// same bits whatever the thread count.
constexpr double kParallelWork = 2e6;

// The boundaries b_0 = 0 < ... < b_parts = m of column ranges [b_t, b_t+1) of an m by m lower
// triangle holding about equal parts of its entries (column j holds m - j).
std::vector<Eigen::Index> triangle_split(Eigen::Index m, int parts) {
  std::vector<Eigen::Index> b(std::size_t(parts) + 1, m);
  b[0] = 0;
  for (int t = 1; t < parts; ++t) {
    const double f = std::sqrt(1.0 - double(t) / double(parts));
    b[std::size_t(t)] = std::clamp<Eigen::Index>(Eigen::Index(std::llround(double(m) * (1.0 - f))),
                                                 b[std::size_t(t) - 1], m);
  }
  return b;
}

// How many column ranges a pass over an m by m triangle of `work` multiply-adds is cut into
// (each its own thread, common/parallel.h).
int triangle_parts(Eigen::Index m, double work) {
  if (work < kParallelWork) return 1;
  return int(
      std::clamp<Eigen::Index>(Eigen::Index(thread_count()), 1, std::max<Eigen::Index>(m, 1)));
}

// The boundaries 0 = b_0 <= ... <= b_parts = n of column ranges of about equal cost for the
// assembly of an n by n kernel matrix's lower triangle, column j costing its n - j entries
// and the first touch of its memory, reckoned as n entries more: in a fresh process the
// kernel's zeroing of the matrix's pages, on the thread that touches them first, can take
// longer than the entries (16 % of the samples of a whole `tps fit` of 2,000 pairs here, in
// perf record, where the assembly was on one thread).
std::vector<Eigen::Index> assembly_split(Eigen::Index n, int parts) {
  std::vector<Eigen::Index> b(std::size_t(parts) + 1, n);
  b[0] = 0;
  const double total = 1.5 * double(n) * double(n);  // sum of 2n - j over the columns
  double done = 0.0;
  int next = 1;
  for (Eigen::Index j = 0; j < n && next < parts; ++j) {
    done += double(2 * n - j);
    while (next < parts && done >= total * double(next) / double(parts))
      b[std::size_t(next++)] = j + 1;
  }
  return b;
}

// K (eq. 4) for normalised centres C (#n by 3): K_ij = U(||c_i - c_j||), diagonal U(0), in
// the lower triangle (from the run-time dispatched loops, tps/simd.h), on one thread per
// column range (assembly_split; the entries are the same bits on any); the strictly upper
// part is left unset (the null-space solve reads only the lower one).
Eigen::MatrixXd kernel_matrix_lower(Kernel kernel, const Eigen::MatrixX3d& C, double support) {
  const Eigen::Index n = C.rows();
  Eigen::MatrixXd K(n, n);
  advise_huge_pages(K.data(), std::size_t(K.size()) * sizeof(double));
  const int parts = triangle_parts(n, 8.0 * double(n) * double(n));
  const std::vector<Eigen::Index> b = assembly_split(n, parts);
  parallel_for_rows(parts, parts > 1 ? 1e9 : 0.0, [&](Eigen::Index t0, Eigen::Index t1) {
    for (Eigen::Index t = t0; t < t1; ++t)
      simd::kernel_matrix_lower(kernel, C.col(0).data(), C.col(1).data(), C.col(2).data(),
                                std::size_t(n), support, std::size_t(b[std::size_t(t)]),
                                std::size_t(b[std::size_t(t) + 1]), K.data());
  });
  return K;
}

// Y = A X for a symmetric A (m by m, lower triangle, leading dimension lda) and X (m by k,
// k <= 4), reading A once (simd::symmetric_lower_product) on one thread per column range.
// The ranges' sums are added in their order: the same bits for a given thread count.
void symmetric_product(const double* A, Eigen::Index lda, Eigen::Index m, const Eigen::MatrixXd& X,
                       Eigen::MatrixXd& Y) {
  const Eigen::Index k = X.cols();
  const int parts = triangle_parts(m, 0.5 * double(m) * double(m) * double(k));
  const std::vector<Eigen::Index> b = triangle_split(m, parts);
  std::vector<Eigen::MatrixXd> partial(std::size_t(parts), Eigen::MatrixXd::Zero(m, k));
  parallel_for_rows(parts, parts > 1 ? 1e9 : 0.0, [&](Eigen::Index t0, Eigen::Index t1) {
    for (Eigen::Index t = t0; t < t1; ++t)
      simd::symmetric_lower_product(A, std::size_t(lda), std::size_t(m), X.data(), std::size_t(k),
                                    std::size_t(b[std::size_t(t)]),
                                    std::size_t(b[std::size_t(t) + 1]),
                                    partial[std::size_t(t)].data());
  });
  Y = std::move(partial[0]);
  for (std::size_t t = 1; t < partial.size(); ++t) Y += partial[t];
}

// The projection of factor_null_space in one pass over K's lower triangle (n by n), on one
// thread per column range: K becomes M = Q^T K Q with M22 replaced by A = sign M22 + lambda I
// (simd::project_lower), and with U non-null A's lower triangle also goes in float into U's
// upper one (leading dimension ldu floats), each block of columns while it is in cache.
// Returns ||A||_1.
double project_and_convert(Eigen::MatrixXd& K, const Eigen::MatrixXd& V, const Eigen::MatrixXd& X,
                           double sign, double lambda, float* U, Eigen::Index ldu) {
  const Eigen::Index n = K.rows(), m = n - 4;
  const int parts = triangle_parts(n, 4.0 * double(n) * double(n));
  const std::vector<Eigen::Index> b = triangle_split(n, parts);
  std::vector<Eigen::VectorXd> colsum(std::size_t(parts),
                                      Eigen::VectorXd::Zero(std::max<Eigen::Index>(m, 0)));
  constexpr Eigen::Index kBlock = 16;  // columns converted while in cache (16 x 2,000 x 8 bytes)
  parallel_for_rows(parts, parts > 1 ? 1e9 : 0.0, [&](Eigen::Index t0, Eigen::Index t1) {
    for (Eigen::Index t = t0; t < t1; ++t) {
      const Eigen::Index cb = b[std::size_t(t)], ce = b[std::size_t(t) + 1];
      for (Eigen::Index c0 = cb; c0 < ce; c0 += kBlock) {
        const Eigen::Index c1 = std::min(ce, c0 + kBlock);
        simd::project_lower(K.data(), std::size_t(n), V.data(), X.data(), sign, lambda,
                            std::size_t(c0), std::size_t(c1), colsum[std::size_t(t)].data());
        if (U && c1 > 4) {
          const Eigen::Index a0 = std::max<Eigen::Index>(c0, 4) - 4, a1 = c1 - 4;
          float_upper_from_lower(K.data() + 4 * n + 4, n, m, a0, a1, U, ldu);
        }
      }
    }
  });
  if (m <= 0) return 0.0;
  Eigen::VectorXd sum = colsum[0];
  for (std::size_t t = 1; t < colsum.size(); ++t) sum += colsum[t];
  return sum.maxCoeff();
}

// A (m by m, lower triangle, leading dimension lda, ||A||_1 = anorm) replaced in place by its
// double Cholesky factor (blocked_cholesky_lower); returns its condition estimate (dpocon), +inf
// when A is not positive definite in double.
double cholesky_lower(double* A, Eigen::Index m, Eigen::Index lda, double anorm) {
  const int mm = lapack_int(m), ld = lapack_int(lda);
  int info = blocked_cholesky_lower(A, mm, ld, blas_thread_count());
  if (info != 0) return std::numeric_limits<double>::infinity();
  double rcond = 0.0;
  std::vector<double> work(std::size_t(3 * m));
  std::vector<int> iwork(static_cast<std::size_t>(m));
  lapack().dpocon("L", &mm, A, &ld, &anorm, &rcond, work.data(), iwork.data(), &info, 1);
  return 1.0 / rcond;
}

std::string singular_message() {
  return "the spline system is singular (its projected kernel matrix is not positive definite)" +
         fix_advice();
}

// The float factorisation of A (lower triangle of M from (4, 4), leading dimension n), whose
// float copy project_and_convert left in float_factor(M), in place there. Returns whether it
// factored; A is left as it was either way. Its condition estimate is made later, by the
// first solve (InverseNormEstimate), or by State::resolve.
bool factor_float(Eigen::MatrixXd& M) {
  const Eigen::Index n = M.rows(), m = n - 4;
  return blocked_cholesky_upper(float_factor(M), lapack_int(m), lapack_int(2 * n),
                                blas_thread_count()) == 0;
}

// One step of the mixed solves: X <- U^-1 U^-T X for X m by 4 (float), on one OpenBLAS
// thread. Always 4 columns: OpenBLAS's triangular solve takes no longer for 4 than for 3 (its
// kernels work on 4 columns; one thread beats two at these sizes: 0.21 against 0.30 ms at
// m = 996, 0.89 against 1.24 ms at m = 1,996, a scratch timing), and each column's result is
// the same bits whatever the others hold.
void float_solve(const NullSpaceFactor& f, Eigen::MatrixXf& X) {
  const Eigen::Index n = f.M.rows(), m = n - 4;
  const int mm = lapack_int(m), ldu = lapack_int(2 * n), four = 4;
  int info = 0;
  lapack().spotrs("U", &mm, &four, float_factor(f.M), &ldu, X.data(), &mm, &info, 1);
}

// Solves for `estimate` alone, until it is done.
void finish_estimate(const NullSpaceFactor& f, InverseNormEstimate& estimate) {
  const Eigen::Index m = f.M.rows() - 4;
  Eigen::MatrixXf X = Eigen::MatrixXf::Zero(m, 4);
  const OneBlasThread one;
  while (!estimate.done()) {
    X.col(3) = estimate.vector().cast<float>();
    float_solve(f, X);
    estimate.take(X.col(3).cast<double>());
  }
}

// Whether a float factor of condition estimate kappa serves (kMixedPrecisionLimit).
bool mixed_condition_ok(double kappa) {
  return std::ldexp(kappa, -std::numeric_limits<float>::digits) < kMixedPrecisionLimit;
}

// Most refinement steps of one solve before it falls back to a double factorisation (dsposv
// allows 30): about what the fallback costs, in steps. A step reads U twice and A once (bound
// by memory, ~m^2 work), the double factorisation is ~m^3: on the benchmark's machine it took
// about 17 steps' time at m = 2,000 (a scratch timing: dpotrf 35 ms, a step 2.0 ms), so m / 120
// steps, at least 10.
int refinement_budget(Eigen::Index m) {
  return int(std::clamp<Eigen::Index>(m / 120, 10, 30));
}

// A g = b by the float factor and refinement in double: g += U^-1 U^-T r, r = b - A g, until
// every column has max |r| <= sqrt(m) eps ||A||_1 max |g| (dsposv's test). Returns the steps
// taken, 0 when that did not happen within refinement_budget(m) steps, or when the rate of the
// steps so far says it would not, or when `estimate` (not null: its vectors are solved as a
// fourth column of each step) already bounds the float factor's condition above
// kMixedPrecisionLimit (g is then not the solution).
int refine(const NullSpaceFactor& f, const Eigen::MatrixXd& b, Eigen::MatrixXd& g,
           InverseNormEstimate* estimate) {
  const Eigen::Index n = f.M.rows(), m = n - 4;
  const double* A = f.M.data() + 4 * n + 4;
  const double tol = std::sqrt(double(m)) * std::numeric_limits<double>::epsilon() * f.anorm;
  Eigen::MatrixXd r = b, Ag;
  Eigen::MatrixXf step = Eigen::MatrixXf::Zero(m, 4);  // r, and the estimate's vector
  g.setZero(m, 3);
  double last = std::numeric_limits<double>::infinity(), first = last;
  const int budget = refinement_budget(m);
  const OneBlasThread one;
  for (int k = 1; k <= budget; ++k) {
    step.leftCols<3>() = r.cast<float>();
    const bool estimating = estimate && !estimate->done();
    if (estimating)
      step.col(3) = estimate->vector().cast<float>();
    else
      step.col(3).setZero();
    float_solve(f, step);
    if (estimating) {
      estimate->take(step.col(3).cast<double>());
      // The float factor's condition is already too large for it to serve (State::settle).
      if (!mixed_condition_ok(f.anorm * estimate->lower_bound())) return 0;
    }
    g += step.leftCols<3>().cast<double>();
    symmetric_product(A, n, m, g, Ag);
    r = b - Ag;
    bool done = true;
    double worst = 0.0;  // the largest of the columns' max |r| / (tol max |g|)
    for (int c = 0; c < 3; ++c) {
      const double rn = r.col(c).cwiseAbs().maxCoeff(), gn = g.col(c).cwiseAbs().maxCoeff();
      done = done && rn <= tol * gn;
      worst = std::max(worst, rn / (tol * gn));
    }
    if (done) return k;
    // Stop when a step no longer shrinks the residual (or it is not finite), or when at the
    // mean rate of the steps so far the test would pass only after the budget: the float factor
    // is too far from A for the refinement to pay, and the sooner the fallback starts the less
    // is lost. (The rate of single steps wanders, 0.2 to 0.55 in one solve of 4,000 landmarks.)
    if (!(worst < last)) break;
    if (k == 1) first = worst;
    if (k >= 3) {
      const double rate = std::pow(worst / first, 1.0 / double(k - 1));
      if (!(rate < 1.0) || k + std::ceil(std::log(worst) / -std::log(rate)) > budget) break;
    }
    last = worst;
  }
  return 0;
}

Factorisation factor_null_space(Eigen::MatrixXd K, const Eigen::MatrixXd& P, Kernel kernel,
                                double sign, double lambda_n, Precision precision,
                                NullSpaceFactor& f) {
  const Eigen::Index n = K.rows();
  Factorisation out;
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(P);
  // Q = H0 H1 H2 H3 = I - V Tf V^T (H_k = I - tau_k v_k v_k^T; the compact WY form, Tf upper
  // triangular as LAPACK's dlarft builds it).
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(n, 4);
  for (int k = 0; k < 4; ++k) {
    V(k, k) = 1.0;
    V.col(k).tail(n - k - 1) = qr.matrixQR().col(k).tail(n - k - 1);
  }
  Eigen::Matrix4d Tf = Eigen::Matrix4d::Zero();
  for (int k = 0; k < 4; ++k) {
    const double tau = qr.hCoeffs()(k);
    Tf(k, k) = tau;
    if (k > 0) {
      const Eigen::VectorXd vtv = V.leftCols(k).transpose() * V.col(k);
      const Eigen::MatrixXd Tk = Tf.topLeftCorner(k, k);  // upper triangular
      Tf.col(k).head(k) = -tau * (Tk * vtv);
    }
  }
  // M = Q^T K Q in place in K's lower triangle, as one symmetric rank-8 update:
  // with Y = K V, Z = Y Tf and S = Tf^T (V^T Y) Tf, Q^T K Q = K - V X^T - X V^T for
  // X = Z - V S / 2 (symmetric_product and project_and_convert read and write only the lower
  // triangle).
  Eigen::MatrixXd Y;
  symmetric_product(K.data(), n, n, V, Y);
  const Eigen::MatrixXd Z = Y * Tf;
  Eigen::Matrix4d S = Tf.transpose() * (V.transpose() * Y) * Tf;
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::MatrixXd X = Z - 0.5 * V * S;
  // M = Q^T K Q = K - V X^T - X V^T in K's lower triangle, with A = s M22 + lambda I in place
  // of M22 (factorised in place below), and A in float too when the float factor is tried.
  const Eigen::Index m = n - 4;
  const bool try_float = tries_float(kernel, n, precision);
  const double anorm =
      project_and_convert(K, V, X, sign, lambda_n, try_float ? float_factor(K) : nullptr, 2 * n);
  Eigen::MatrixXd& M = K;  // lower triangle: Q^T K Q with A for M22
  f.R1 = qr.matrixQR().topRows<4>().triangularView<Eigen::Upper>();
  double condition = 0.0;
  if (m > 0) {
    // M21 (lower triangle) first: the factorisation below overwrites M22 in place.
    f.M21 = M.bottomLeftCorner(m, 4);
    if (try_float) {
      f.mixed = factor_float(M);
      f.anorm = anorm;
    }
    if (!f.mixed) {
      condition = cholesky_lower(M.data() + 4 * n + 4, m, n, anorm);  // M(4, 4) on
      if (std::isinf(condition)) {
        out.info = Eigen::NumericalIssue;
        out.message = singular_message();
        return out;
      }
    }
  }
  const Eigen::Vector4d d = f.R1.diagonal().cwiseAbs();
  f.r1_ratio = d.maxCoeff() / d.minCoeff();
  // Mixed: the estimate is made later (State::settle), NaN here.
  out.condition =
      f.mixed ? std::numeric_limits<double>::quiet_NaN() : std::max(condition, f.r1_ratio);
  f.M = std::move(K);
  f.V = std::move(V);
  f.Tf = Tf;
  return out;
}

// The mixed factor's fallback: A's double Cholesky factor (m by m, lower), made once; null
// when A is not positive definite in double or its condition estimate is above kMaxCondition.
std::shared_ptr<const Eigen::MatrixXd> double_factor(const NullSpaceFactor& f) {
  const std::lock_guard<std::mutex> lock(f.fallback_mutex);
  if (f.fallback || f.fallback_failed) return f.fallback;
  const Eigen::Index m = f.M.rows() - 4;
  auto L = std::make_shared<Eigen::MatrixXd>(f.M.bottomRightCorner(m, m));  // A, lower
  if (!(cholesky_lower(L->data(), m, m, f.anorm) <= kMaxCondition)) {
    f.fallback_failed = true;
    return nullptr;
  }
  f.fallback = std::move(L);
  return f.fallback;
}

// A mixed factor turned into a double one in place, for when its float factor does not serve:
// A's Cholesky factor over A's lower triangle in M (dpotrf; the float factor is dropped) and its
// condition estimate (dpocon; +inf when A is not positive definite in double).
double factor_double_in_place(NullSpaceFactor& f) {
  const Eigen::Index n = f.M.rows();
  f.mixed = false;
  return cholesky_lower(f.M.data() + 4 * n + 4, n - 4, n, f.anorm);
}

// `estimate`, when not null, rides along the refinement's solves (InverseNormEstimate).
DenseSolution solve_null_space(const NullSpaceFactor& f, const Eigen::MatrixX3d& T, double sign,
                               double lambda_n, InverseNormEstimate* estimate) {
  const Eigen::Index n = f.V.rows();
  const int N = lapack_int(n);
  const Eigen::MatrixXd& V = f.V;
  const Eigen::Matrix4d& Tf = f.Tf;
  const Eigen::MatrixX3d Qt = T - V * (Tf.transpose() * (V.transpose() * T));  // Q^T t
  const Eigen::Index m = n - 4;
  DenseSolution out;
  Eigen::MatrixXd g(m, 3);
  double energy_n = 0.0;  // sum_k w_k^T K w_k = sum_k g_k^T M22 g_k, normalised units
  if (m > 0) {
    const int mm = lapack_int(m), three = 3;
    int info = 0;
    // Once a refinement has failed, the double factor it made solves every later target.
    const bool refine_first = f.mixed && !f.has_fallback();
    if (refine_first) out.refinement_steps = refine(f, Qt.bottomRows(m), g, estimate);
    if (f.mixed && out.refinement_steps == 0 && estimate) {
      // The first solve, whose caller turns the factor into a double one (State::settle).
      g.setConstant(std::numeric_limits<double>::quiet_NaN());
    } else if (f.mixed && out.refinement_steps == 0) {
      // The refinement did not converge for this target: solve by A's double factor.
      const std::shared_ptr<const Eigen::MatrixXd> L = double_factor(f);
      g = Qt.bottomRows(m);
      if (L) lapack().dpotrs("L", &mm, &three, L->data(), &mm, g.data(), &mm, &info, 1);
      if (!L || info != 0) g.setConstant(std::numeric_limits<double>::quiet_NaN());
    } else if (!f.mixed) {
      const double* L = f.M.data() + 4 * n + 4;  // the Cholesky factor, leading dimension n
      g = Qt.bottomRows(m);
      lapack().dpotrs("L", &mm, &three, L, &N, g.data(), &mm, &info, 1);
    }
    g *= sign;
    // (M22 + s lambda I) g = Q2^T t, so g^T M22 g = g^T Q2^T t - s lambda g^T g.
    energy_n = (g.cwiseProduct(Qt.bottomRows(m))).sum() - sign * lambda_n * g.squaredNorm();
    Eigen::Matrix<double, 4, 3> rhs = Qt.topRows<4>() - f.M21.transpose() * g;
    out.B = f.R1.triangularView<Eigen::Upper>().solve(rhs);
  } else {
    out.B = f.R1.triangularView<Eigen::Upper>().solve(Qt.topRows<4>());
  }
  // w = Q [0; g] = [0; g] - V Tf V^T [0; g]
  Eigen::MatrixX3d& W = out.W;
  W.resize(n, 3);
  W.setZero();
  W.bottomRows(m) = g;
  W -= V * (Tf * (V.transpose() * W));
  out.bending_n = energy_n;
  return out;
}

// Solver::LU: the paper's literal L^-1 Q (eq. 7), by LAPACK's partial-pivoting LU (dgetrf).
struct LuFactor {
  Eigen::MatrixXd K;  // n by n kernel matrix, both triangles (for the bending energy)
  Eigen::MatrixXd L;  // (n + 4) by (n + 4), its LU factors in place
  std::vector<int> ipiv;
};

Factorisation factor_lu(Eigen::MatrixXd K, const Eigen::MatrixXd& P, double sign, double lambda_n,
                        LuFactor& f) {
  const Eigen::Index n = K.rows();
  (void)lapack_int(n);
  Factorisation out;
  mirror_lower(K);
  const Eigen::Index nl = n + 4;
  Eigen::MatrixXd L(nl, nl);
  advise_huge_pages(L.data(), std::size_t(L.size()) * sizeof(double));
  L.setZero();
  L.topLeftCorner(n, n) = K;
  L.topLeftCorner(n, n).diagonal().array() += sign * lambda_n;
  L.topRightCorner(n, 4) = P;
  L.bottomLeftCorner(4, n) = P.transpose();
  const int NL = lapack_int(nl);
  std::vector<double> work(std::size_t(4 * nl));
  std::vector<int> ipiv(static_cast<std::size_t>(nl)), iwork(static_cast<std::size_t>(nl));
  int info = 0;
  const double anorm = lapack().dlange("1", &NL, &NL, L.data(), &NL, work.data(), 1);
  lapack().dgetrf(&NL, &NL, L.data(), &NL, ipiv.data(), &info);
  double rcond = 0.0;  // an exactly singular L (a zero pivot, info > 0) is refused
  if (info == 0)
    lapack().dgecon("1", &NL, L.data(), &NL, &anorm, &rcond, work.data(), iwork.data(), &info, 1);
  out.condition = 1.0 / rcond;
  f.K = std::move(K);
  f.L = std::move(L);
  f.ipiv = std::move(ipiv);
  return out;
}

DenseSolution solve_lu(const LuFactor& f, const Eigen::MatrixX3d& T) {
  const Eigen::Index n = f.K.rows();
  const Eigen::Index nl = n + 4;
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(nl, 3);
  x.topRows(n) = T;
  const int NL = lapack_int(nl), three = 3;
  int info = 0;
  lapack().dgetrs("N", &NL, &three, f.L.data(), &NL, f.ipiv.data(), x.data(), &NL, &info, 1);
  DenseSolution out;
  out.W = x.topRows(n);
  out.B = x.bottomRows<4>();
  out.bending_n = (out.W.transpose() * f.K * out.W).trace();
  return out;
}

}  // namespace

void check_fit_options(const FitOptions& options) {
  if (!std::isfinite(options.lambda) || options.lambda < 0.0) {
    throw InputError(param("spline.lambda") + " " + format_g(options.lambda) +
                     " is not a finite number >= 0; give e.g. " + param("spline.lambda") +
                     " 1e-6, or 0 to interpolate");
  }
  if (options.kernel == Kernel::Wendland &&
      (!std::isfinite(options.support) || options.support <= 0.0)) {
    throw InputError("the wendland kernel needs " + param("spline.support") +
                     " > 0 (a radius in metres); got " + format_g(options.support));
  }
}

struct TpsSystem::State {
  FitOptions options;
  Eigen::MatrixX3d source;
  NormalisedSources sources;
  Eigen::MatrixX3d centres;  // the kept sources, metres
  // info, message and condition are settled by the constructor, or for a mixed factor by its
  // first solve or resolve() (the condition estimate rides along the first refinement).
  mutable Eigen::ComputationInfo info = Eigen::Success;
  mutable std::string message;
  mutable double condition = std::numeric_limits<double>::quiet_NaN();
  mutable bool pending = false;  // a mixed factor whose condition is not estimated yet
  mutable std::mutex pending_mutex;
  double sign = 1.0;
  double lambda_n = 0.0;  // lambda in normalised units
  double unit = 1.0;      // bending energy: normalised to original units
  // Mutable: settle() may turn a mixed factor into a double one in place (under pending_mutex,
  // before any other solve of it runs).
  mutable NullSpaceFactor null_space;
  LuFactor lu;

  void fail(Eigen::ComputationInfo why, std::string text) const {
    info = why;
    message = std::move(text);
  }

  // A mixed factor's condition from its finished estimate kappa = ||A||_1 ||(U^T U)^-1||_1
  // (pending_mutex held). The float factor serves when kappa * 2^-24 < kMixedPrecisionLimit
  // and, for the first solve, its refinement converged (`refined`): the condition estimate is
  // then kappa (or the affine block's bound, if larger). Otherwise A's double factor replaces
  // it in place, and its estimate is the system's where kappa was too large (after a
  // refinement that stopped, the float one's stays, as Precision::Auto says).
  void settle(const InverseNormEstimate& estimate, bool refined) const {
    pending = false;
    const double kappa = null_space.anorm * estimate.value();
    const bool float_ok = mixed_condition_ok(kappa);
    if (float_ok && refined) {
      condition = std::max(kappa, null_space.r1_ratio);
      return;
    }
    const double in_double = factor_double_in_place(null_space);
    condition = std::max(float_ok ? kappa : in_double, null_space.r1_ratio);
    if (std::isinf(in_double)) {
      fail(Eigen::NumericalIssue, singular_message());
    } else if (!(in_double <= kMaxCondition)) {
      condition = std::max(in_double, null_space.r1_ratio);
      fail(Eigen::NumericalIssue, badly_conditioned(condition));
    }
  }

  // info (and the message) as it stands, read under pending_mutex: a first solve on another
  // thread may be settling it.
  Eigen::ComputationInfo status(std::string* why = nullptr) const {
    const std::lock_guard<std::mutex> lock(pending_mutex);
    if (why) *why = message;
    return info;
  }

  // Settle a pending condition by the estimate's own solves.
  void resolve() const {
    const std::lock_guard<std::mutex> lock(pending_mutex);
    if (!pending) return;
    InverseNormEstimate estimate(null_space.M.rows() - 4);
    finish_estimate(null_space, estimate);
    settle(estimate, true);
  }

  DenseSolution solve(const Eigen::MatrixX3d& target) const {
    const Eigen::MatrixX3d T = kept_targets(sources, target);
    lapack().set_num_threads(blas_threads(options.solver, null_space.M.rows(), null_space.mixed));
    if (options.solver == Solver::LU) return solve_lu(lu, T);
    std::unique_lock<std::mutex> lock(pending_mutex);
    if (!pending) {
      lock.unlock();
      return solve_null_space(null_space, T, sign, lambda_n, nullptr);
    }
    // The first solve of a mixed factor: the condition estimate rides along its refinement.
    InverseNormEstimate estimate(null_space.M.rows() - 4);
    DenseSolution x = solve_null_space(null_space, T, sign, lambda_n, &estimate);
    finish_estimate(null_space, estimate);
    settle(estimate, x.refinement_steps > 0);
    // Solve again where the factor is now A's double one.
    if (!null_space.mixed && info == Eigen::Success)
      x = solve_null_space(null_space, T, sign, lambda_n, nullptr);
    return x;
  }

  SplineParts parts(const Eigen::MatrixX3d& target, DenseSolution&& x) const {
    SplineParts p;
    p.kernel = options.kernel;
    p.support = options.support;
    p.lambda = options.lambda;
    p.source = source;
    p.target = target;
    p.centre = sources.centre;
    p.scale = sources.scale;
    p.centres = centres;
    p.weights = std::move(x.W);
    p.affine = x.B;
    p.condition = condition;
    p.refinement_steps = x.refinement_steps;
    // Bending energy, sign * sum_k w_k^T K w_k, converted to the original units.
    p.bending_energy = sign * x.bending_n * unit;
    return p;
  }
};

TpsSystem::TpsSystem(const Eigen::MatrixX3d& source, const FitOptions& options)
    : state_(std::make_unique<State>()) {
  check_fit_options(options);
  if (source.rows() > kMaxDenseLandmarks) {
    const double gb = 8.0 * double(source.rows() + 4) * double(source.rows() + 4) / 1e9;
    throw InputError("too many landmarks (" + std::to_string(source.rows()) +
                     ") for the dense fit: its system would take " + format_g(gb) +
                     " GB and its factorisation minutes (limit " +
                     std::to_string(kMaxDenseLandmarks) + "); use fewer landmark pairs, or " +
                     param("spline.kernel") + " wendland (the sparse fit)");
  }
  simd::select_target_from_environment();
  State& st = *state_;
  st.options = options;
  st.source = source;
  const Kernel kernel = options.kernel;
  st.sign = kernel_sign(kernel);
  if (std::string p = too_few_problem(source.rows()); !p.empty()) {
    st.fail(Eigen::InvalidInput, std::move(p));
    return;
  }
  if (std::string p = not_finite_problem(source, "source"); !p.empty()) {
    st.fail(Eigen::InvalidInput, std::move(p));
    return;
  }

  // Centre on the sources' mean and scale by their largest distance from it, so that the
  // normalised landmarks lie in the unit ball: the affine block R and the kernel values are
  // then of order 1, which keeps L far better conditioned than in raw metres.
  //
  // This changes nothing in the interpolant. U(a r) = a U(r) for Biharmonic; Wendland scales
  // its support with the coordinates; and for Paper U(a r) = a^2 (U(r) + r^2 ln a^2), where the
  // extra term's matrix a^2 ln a^2 [||r_i - r_j||^2] applied to any w with R^T w = 0 (the side
  // conditions of eq. 6) gives a constant vector (||r_i||^2 sum w - 2 r_i . sum w r_j + ...),
  // which the constant b0 absorbs. So the r^2 ln r^2 interpolant is scale-invariant, and the
  // weights found here are the original ones times a^2 (Paper), a (Biharmonic) or 1.
  st.sources = normalise_sources(source, options.lambda);
  if (!st.sources.problem.empty()) {
    st.fail(Eigen::InvalidInput, st.sources.problem);
    return;
  }
  const Eigen::MatrixX3d& C = st.sources.C;
  const Eigen::Index n = C.rows();
  st.centres = (C * st.sources.scale).rowwise() + st.sources.centre.transpose();

  const double s = st.sources.scale;
  const double support_n = options.support / s;
  // lambda in normalised units (see the scaling argument above).
  st.lambda_n = kernel == Kernel::Paper        ? options.lambda / (s * s)
                : kernel == Kernel::Biharmonic ? options.lambda / s
                                               : options.lambda;
  st.unit = kernel == Kernel::Paper ? 1.0 / (s * s) : kernel == Kernel::Biharmonic ? 1.0 / s : 1.0;

  Eigen::MatrixXd K;
  {
    const LapackPreload preload;                    // OpenBLAS opens meanwhile (tps/lapack.h)
    K = kernel_matrix_lower(kernel, C, support_n);  // eq. 4, lower triangle
  }
  Eigen::MatrixXd P(n, 4);  // R of eq. 5
  P.col(0).setOnes();
  P.rightCols<3>() = C;
  lapack().set_num_threads(
      blas_threads(options.solver, n, tries_float(kernel, n, options.precision)));
  const Factorisation f = options.solver == Solver::NullSpace
                              ? factor_null_space(std::move(K), P, kernel, st.sign, st.lambda_n,
                                                  options.precision, st.null_space)
                              : factor_lu(std::move(K), P, st.sign, st.lambda_n, st.lu);
  st.condition = f.condition;
  st.pending =
      f.info == Eigen::Success && options.solver == Solver::NullSpace && st.null_space.mixed;
  if (f.info != Eigen::Success) {
    st.fail(f.info, f.message);
  } else if (!st.pending && (!std::isfinite(f.condition) || f.condition > kMaxCondition)) {
    st.fail(Eigen::NumericalIssue, badly_conditioned(f.condition));
  }
}

TpsSystem::~TpsSystem() = default;
TpsSystem::TpsSystem(TpsSystem&&) noexcept = default;
TpsSystem& TpsSystem::operator=(TpsSystem&&) noexcept = default;

Eigen::ComputationInfo TpsSystem::info() const {
  state_->resolve();
  return state_->info;
}
std::string TpsSystem::message() const {
  state_->resolve();
  return plain_message(state_->message);
}
double TpsSystem::condition_estimate() const {
  state_->resolve();
  return state_->condition;
}
Eigen::Index TpsSystem::rows() const {
  return state_->source.rows();
}
const FitOptions& TpsSystem::options() const {
  return state_->options;
}

ThinPlateSpline TpsSystem::solve(const Eigen::MatrixX3d& target) const {
  const State& st = *state_;
  check_counts(st.source.rows(), target.rows());
  if (std::string p = not_finite_problem(target, "target"); !p.empty()) throw InputError(p);
  if (std::string p = target_conflict(st.sources, target); !p.empty()) throw InputError(p);
  std::string why;
  const Eigen::ComputationInfo before = st.status(&why);
  if (before == Eigen::InvalidInput) throw InputError(why);
  if (before != Eigen::Success) throw ComputeError(why);
  DenseSolution x = st.solve(target);
  if (st.info != Eigen::Success) throw ComputeError(st.message);  // settled by this solve
  if (!x.W.allFinite() || !x.B.allFinite()) throw ComputeError(badly_conditioned(st.condition));
  return ThinPlateSpline(st.parts(target, std::move(x)));
}

double TpsSystem::bending_energy(const Eigen::MatrixX3d& target) const {
  const State& st = *state_;
  constexpr double kNone = std::numeric_limits<double>::infinity();
  check_counts(st.source.rows(), target.rows());
  if (st.status() != Eigen::Success || !target.allFinite()) return kNone;
  if (!target_conflict(st.sources, target).empty()) return kNone;
  DenseSolution x = st.solve(target);
  if (st.info != Eigen::Success || !x.W.allFinite() || !x.B.allFinite()) return kNone;
  const double e = st.sign * x.bending_n * st.unit;
  if (std::isfinite(e)) return e;
  // An energy that overflowed: ThinPlateSpline::bending_energy() sums w^T K w over the
  // centres instead, and solve(target).bending_energy() is what this returns.
  return ThinPlateSpline(st.parts(target, std::move(x))).bending_energy();
}

void check_fit_input(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target,
                     const FitOptions& options) {
  check_counts(source.rows(), target.rows());
  if (std::string p = too_few_problem(source.rows()); !p.empty()) throw InputError(p);
  if (std::string p = not_finite_problem(source, "source"); !p.empty()) throw InputError(p);
  if (std::string p = not_finite_problem(target, "target"); !p.empty()) throw InputError(p);
  check_fit_options(options);
}

NormalisedLandmarks normalise_landmarks(const Eigen::MatrixX3d& source,
                                        const Eigen::MatrixX3d& target, double lambda) {
  NormalisedSources ns = normalise_sources(source, lambda);
  if (std::string p = target_conflict(ns, target); !p.empty()) throw InputError(p);
  if (!ns.problem.empty()) throw InputError(ns.problem);
  NormalisedLandmarks nl;
  nl.T = kept_targets(ns, target);
  nl.C = std::move(ns.C);
  nl.centre = ns.centre;
  nl.scale = ns.scale;
  return nl;
}

}  // namespace workspan
