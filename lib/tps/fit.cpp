// SPDX-License-Identifier: GPL-3.0-or-later
// The dense fit of the spline: the system L [w; b] = Q of eq. 4-7.
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/format.h"
#include "common/threads.h"
#include "tps/simd.h"
#include "tps/spline.h"

namespace workspan {
namespace {

// A system whose condition estimate exceeds this loses more than ~3 of the 16 digits of a
// double in w and b beyond what the landmarks warrant: refuse it rather than return a map
// that may be wrong by centimetres.
constexpr double kMaxCondition = 1e13;

// Landmarks closer than this (normalised units, i.e. relative to the landmark spread) count
// as the same point.
constexpr double kDuplicateTolerance = 1e-12;

// K (eq. 4) for normalised centres C (#n by 3): K_ij = U(||c_i - c_j||), diagonal U(0), in
// the lower triangle (from the run-time dispatched loops, tps/simd.h); the strictly upper
// part is left unset (the null-space solve reads only the lower one).
Eigen::MatrixXd kernel_matrix_lower(Kernel kernel, const Eigen::MatrixX3d& C, double support) {
  const Eigen::Index n = C.rows();
  Eigen::MatrixXd K(n, n);
  simd::kernel_matrix_lower(kernel, C.col(0).data(), C.col(1).data(), C.col(2).data(),
                            std::size_t(n), support, K.data());
  return K;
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

// LAPACK and BLAS through OpenBLAS (the Fortran interface, 32-bit integers; the trailing
// size_t arguments are the hidden lengths of the character arguments).
extern "C" {
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info, std::size_t);
void dpotrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             double* b, const int* ldb, int* info, std::size_t);
void dpocon_(const char* uplo, const int* n, const double* a, const int* lda, const double* anorm,
             double* rcond, double* work, int* iwork, int* info, std::size_t);
double dlansy_(const char* norm, const char* uplo, const int* n, const double* a, const int* lda,
               double* work, std::size_t, std::size_t);
void dgetrf_(const int* m, const int* n, double* a, const int* lda, int* ipiv, int* info);
void dgetrs_(const char* trans, const int* n, const int* nrhs, const double* a, const int* lda,
             const int* ipiv, double* b, const int* ldb, int* info, std::size_t);
void dgecon_(const char* norm, const int* n, const double* a, const int* lda, const double* anorm,
             double* rcond, double* work, int* iwork, int* info, std::size_t);
double dlange_(const char* norm, const int* m, const int* n, const double* a, const int* lda,
               double* work, std::size_t);
void dsymm_(const char* side, const char* uplo, const int* m, const int* n, const double* alpha,
            const double* a, const int* lda, const double* b, const int* ldb, const double* beta,
            double* c, const int* ldc, std::size_t, std::size_t);
void dsyr2k_(const char* uplo, const char* trans, const int* n, const int* k, const double* alpha,
             const double* a, const int* lda, const double* b, const int* ldb, const double* beta,
             double* c, const int* ldc, std::size_t, std::size_t);
void openblas_set_num_threads(int n);
char* openblas_get_config();
char* openblas_get_corename();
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

}  // namespace

void check_fit_input(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target,
                     const FitOptions& options) {
  if (source.rows() != target.rows()) {
    throw InputError("source and target landmarks differ in number (" +
                     std::to_string(source.rows()) + " and " + std::to_string(target.rows()) +
                     "); row i of the source must pair with row i of the target");
  }
  if (source.rows() < 4) {
    throw InputError("only " + std::to_string(source.rows()) +
                     " landmark pairs; the affine part of the spline needs at least 4 that are "
                     "not coplanar");
  }
  for (const auto* M : {&source, &target}) {
    for (Eigen::Index i = 0; i < M->rows(); ++i) {
      if (!M->row(i).allFinite()) {
        throw InputError(std::string(M == &source ? "source" : "target") + " landmark " +
                         std::to_string(i + 1) + " is not finite (NaN or Inf); fix or remove it");
      }
    }
  }
  if (!std::isfinite(options.lambda) || options.lambda < 0.0) {
    throw InputError("lambda = " + format_g(options.lambda) + " is not a finite number >= 0");
  }
  if (options.kernel == Kernel::Wendland &&
      (!std::isfinite(options.support) || options.support <= 0.0)) {
    throw InputError("the wendland kernel needs a support radius > 0 (--support, metres); got " +
                     format_g(options.support));
  }
}

NormalisedLandmarks normalise_landmarks(const Eigen::MatrixX3d& source,
                                        const Eigen::MatrixX3d& target, double lambda) {
  NormalisedLandmarks nl;
  nl.centre = source.colwise().mean().transpose();
  const Eigen::MatrixX3d centred = source.rowwise() - nl.centre.transpose();
  nl.scale = centred.rowwise().norm().maxCoeff();
  if (!(nl.scale > 0.0)) {
    throw InputError(
        "all source landmarks are the same point; the spline needs at least 4 "
        "landmarks that are not coplanar");
  }
  Eigen::MatrixX3d C = centred / nl.scale;

  // Coplanar (or collinear) sources leave the affine part b1..b3 undetermined.
  {
    const Eigen::JacobiSVD<Eigen::MatrixX3d> svd(C);
    const Eigen::Vector3d sv = svd.singularValues();
    if (sv(2) <= 1e-9 * sv(0)) {
      throw InputError(
          "the source landmarks are coplanar (or collinear), so the affine part of "
          "the spline is undetermined; use landmarks that span 3D");
    }
  }

  // Duplicate sources: at lambda = 0 the same point cannot map to two targets, and two equal
  // pairs make K singular, so equal pairs are merged. At lambda > 0 duplicates are legitimate
  // (repeated noisy measurements) and K + lambda I stays regular.
  Eigen::MatrixX3d T = target;
  {
    std::vector<Eigen::Index> order(std::size_t(C.rows()));
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    std::sort(order.begin(), order.end(), [&C](Eigen::Index a, Eigen::Index b) {
      for (int d = 0; d < 3; ++d)
        if (C(a, d) != C(b, d)) return C(a, d) < C(b, d);
      return a < b;
    });
    const double tscale = 1.0 + target.cwiseAbs().maxCoeff();
    std::vector<char> keep(order.size(), 1);
    bool merged = false;
    for (std::size_t k = 1; k < order.size(); ++k) {
      const Eigen::Index a = order[k - 1], b = order[k];
      if ((C.row(a) - C.row(b)).cwiseAbs().maxCoeff() > kDuplicateTolerance) continue;
      if (lambda > 0.0) continue;
      if ((target.row(a) - target.row(b)).cwiseAbs().maxCoeff() > kDuplicateTolerance * tscale) {
        throw InputError("source landmarks " + rows_text(std::min(a, b), std::max(a, b)) +
                         " are the same point but have different targets; remove one of the "
                         "pairs, or smooth with lambda > 0 (--lambda)");
      }
      keep[std::size_t(std::max(a, b))] = 0;  // keep the first of a run of equal pairs
      merged = true;
    }
    if (merged) {
      Eigen::Index m = 0;
      for (Eigen::Index i = 0; i < C.rows(); ++i) {
        if (!keep[std::size_t(i)]) continue;
        C.row(m) = C.row(i);
        T.row(m) = T.row(i);
        ++m;
      }
      C.conservativeResize(m, 3);
      T.conservativeResize(m, 3);
    }
  }
  if (C.rows() < 4) {
    throw InputError("only " + std::to_string(C.rows()) +
                     " distinct landmark pairs; the affine part needs at least 4");
  }
  nl.C = std::move(C);
  nl.T = std::move(T);
  return nl;
}

std::string lapack_description() {
  const int threads = thread_count();
  return std::string(openblas_get_config()) + ", core " + openblas_get_corename() + ", " +
         std::to_string(threads) + (threads == 1 ? " thread" : " threads");
}

ThinPlateSpline fit_tps(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target,
                        const FitOptions& options) {
  check_fit_input(source, target, options);
  simd::select_target_from_environment();
  const Kernel kernel = options.kernel;
  const double sign = kernel_sign(kernel);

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
  SplineParts parts;
  parts.kernel = kernel;
  parts.support = options.support;
  parts.lambda = options.lambda;
  parts.source = source;
  parts.target = target;
  NormalisedLandmarks normalised = normalise_landmarks(source, target, options.lambda);
  parts.centre = normalised.centre;
  parts.scale = normalised.scale;
  Eigen::MatrixX3d C = std::move(normalised.C);
  const Eigen::MatrixX3d T = std::move(normalised.T);
  const Eigen::Index n = C.rows();
  parts.centres = (C * parts.scale).rowwise() + parts.centre.transpose();

  const double s = parts.scale;
  const double support_n = options.support / s;
  // lambda in normalised units (see the scaling argument above).
  const double lambda_n = kernel == Kernel::Paper        ? options.lambda / (s * s)
                          : kernel == Kernel::Biharmonic ? options.lambda / s
                                                         : options.lambda;

  Eigen::MatrixXd K = kernel_matrix_lower(kernel, C, support_n);  // eq. 4, lower triangle
  Eigen::MatrixXd P(n, 4);                                        // R of eq. 5
  P.col(0).setOnes();
  P.rightCols<3>() = C;

  Eigen::MatrixX3d W(n, 3);
  Eigen::Matrix<double, 4, 3> B;
  double condition = 0.0;
  double bending_n = 0.0;
  const std::string fix =
      "; remove nearly coincident landmarks or smooth with lambda > 0 (--lambda, e.g. 1e-6)";
  openblas_set_num_threads(thread_count());
  const int N = lapack_int(n);

  if (options.solver == Solver::NullSpace) {
    // P = Q [R1; 0]. With w = Q2 g the side conditions P^T w = 0 hold for every g, and
    // eq. 6 splits into (Q2^T (K + s lambda I) Q2) g = Q2^T t and R1 b = Q1^T (t - K w).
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
    // X = Z - V S / 2 (dsymm and dsyr2k read and write only the lower triangle).
    Eigen::MatrixXd Y(n, 4);
    {
      const int four = 4;
      const double one = 1.0, zero = 0.0;
      dsymm_("L", "L", &N, &four, &one, K.data(), &N, V.data(), &N, &zero, Y.data(), &N, 1, 1);
    }
    const Eigen::MatrixXd Z = Y * Tf;
    Eigen::Matrix4d S = Tf.transpose() * (V.transpose() * Y) * Tf;
    S = 0.5 * (S + S.transpose()).eval();
    const Eigen::MatrixXd X = Z - 0.5 * V * S;
    {
      const int four = 4;
      const double minus_one = -1.0, one = 1.0;
      dsyr2k_("L", "N", &N, &four, &minus_one, V.data(), &N, X.data(), &N, &one, K.data(), &N, 1,
              1);
    }
    Eigen::MatrixXd& M = K;  // lower triangle: Q^T K Q
    const Eigen::MatrixX3d Qt = T - V * (Tf.transpose() * (V.transpose() * T));  // Q^T t
    const Eigen::Matrix4d R1 = qr.matrixQR().topRows<4>().triangularView<Eigen::Upper>();
    const Eigen::Index m = n - 4;
    Eigen::MatrixXd g(m, 3);
    double energy_n = 0.0;  // sum_k w_k^T K w_k = sum_k g_k^T M22 g_k, normalised units
    if (m > 0) {
      // M21 (lower triangle) first: the factorisation below overwrites M22 in place.
      const Eigen::MatrixXd M21 = M.bottomLeftCorner(m, 4);
      // A = s M22 + lambda I, lower triangle, factorised in place by LAPACK's dpotrf.
      double* A = M.data() + 4 * n + 4;  // M(4, 4), leading dimension n
      for (Eigen::Index j = 0; j < m; ++j) {
        double* col = A + j * n;
        for (Eigen::Index i = j; i < m; ++i) col[i] *= sign;
        col[j] += lambda_n;
      }
      const int mm = lapack_int(m), three = 3;
      int info = 0;
      std::vector<double> work(std::size_t(3 * m));
      std::vector<int> iwork(static_cast<std::size_t>(m));
      const double anorm = dlansy_("1", "L", &mm, A, &N, work.data(), 1, 1);
      dpotrf_("L", &mm, A, &N, &info, 1);
      if (info != 0) {
        throw ComputeError(
            "the spline system is singular (its projected kernel matrix is not "
            "positive definite)" +
            fix);
      }
      double rcond = 0.0;
      dpocon_("L", &mm, A, &N, &anorm, &rcond, work.data(), iwork.data(), &info, 1);
      condition = 1.0 / rcond;
      g = Qt.bottomRows(m);
      dpotrs_("L", &mm, &three, A, &N, g.data(), &mm, &info, 1);
      g *= sign;
      // (M22 + s lambda I) g = Q2^T t, so g^T M22 g = g^T Q2^T t - s lambda g^T g.
      energy_n = (g.cwiseProduct(Qt.bottomRows(m))).sum() - sign * lambda_n * g.squaredNorm();
      Eigen::Matrix<double, 4, 3> rhs = Qt.topRows<4>() - M21.transpose() * g;
      B = R1.triangularView<Eigen::Upper>().solve(rhs);
    } else {
      B = R1.triangularView<Eigen::Upper>().solve(Qt.topRows<4>());
    }
    const Eigen::Vector4d d = R1.diagonal().cwiseAbs();
    condition = std::max(condition, d.maxCoeff() / d.minCoeff());
    // w = Q [0; g] = [0; g] - V Tf V^T [0; g]
    W.setZero();
    W.bottomRows(m) = g;
    W -= V * (Tf * (V.transpose() * W));
    bending_n = energy_n;
  } else {
    // The paper's literal L^-1 Q (eq. 7), by LAPACK's partial-pivoting LU (dgetrf).
    mirror_lower(K);
    const Eigen::Index nl = n + 4;
    Eigen::MatrixXd L = Eigen::MatrixXd::Zero(nl, nl);
    L.topLeftCorner(n, n) = K;
    L.topLeftCorner(n, n).diagonal().array() += sign * lambda_n;
    L.topRightCorner(n, 4) = P;
    L.bottomLeftCorner(4, n) = P.transpose();
    Eigen::MatrixXd x = Eigen::MatrixXd::Zero(nl, 3);
    x.topRows(n) = T;
    const int NL = lapack_int(nl), three = 3;
    std::vector<double> work(std::size_t(4 * nl));
    std::vector<int> ipiv(static_cast<std::size_t>(nl)), iwork(static_cast<std::size_t>(nl));
    int info = 0;
    const double anorm = dlange_("1", &NL, &NL, L.data(), &NL, work.data(), 1);
    dgetrf_(&NL, &NL, L.data(), &NL, ipiv.data(), &info);
    double rcond = 0.0;  // an exactly singular L (a zero pivot, info > 0) is refused below
    if (info == 0)
      dgecon_("1", &NL, L.data(), &NL, &anorm, &rcond, work.data(), iwork.data(), &info, 1);
    condition = 1.0 / rcond;
    dgetrs_("N", &NL, &three, L.data(), &NL, ipiv.data(), x.data(), &NL, &info, 1);
    W = x.topRows(n);
    B = x.bottomRows<4>();
    bending_n = (W.transpose() * K * W).trace();
  }

  if (!std::isfinite(condition) || condition > kMaxCondition || !W.allFinite() || !B.allFinite()) {
    throw ComputeError("the spline system is badly conditioned (condition estimate " +
                       format_g(condition) + ")" + fix);
  }
  parts.weights = W;
  parts.affine = B;
  parts.condition = condition;
  // Bending energy, sign * sum_k w_k^T K w_k, converted to the original units.
  const double unit = kernel == Kernel::Paper        ? 1.0 / (s * s)
                      : kernel == Kernel::Biharmonic ? 1.0 / s
                                                     : 1.0;
  parts.bending_energy = sign * bending_n * unit;
  return ThinPlateSpline(std::move(parts));
}

}  // namespace workspan
