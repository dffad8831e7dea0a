// SPDX-License-Identifier: GPL-3.0-or-later
// The run-time dispatched hot loops (tps/simd.h): every instruction set this machine has
// agrees with a scalar reference written here from tps/kernel.h (std::log, std::sqrt), and
// forcing a target works or is refused clearly.
#include <catch2/catch.hpp>

#include <hwy/targets.h>
#include <Eigen/Dense>
#include <cmath>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "common/error.h"
#include "support/support.h"
#include "tps/simd.h"
#include "tps/spline.h"

using namespace workspan;
using Catch::Matchers::Contains;

namespace {

constexpr double kTol = 1e-13;  // relative to the largest magnitude of the reference

double rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& ref) {
  return (a - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
}

// g and dg/dx of the spline's parts, term by term with the scalar kernel functions.
Eigen::Vector3d reference_value(const SplineParts& p, const Eigen::Vector3d& x) {
  const Eigen::Vector3d q = (x - p.centre) / p.scale;
  Eigen::Vector3d g = p.affine.row(0).transpose() + p.affine.bottomRows<3>().transpose() * q;
  for (Eigen::Index i = 0; i < p.centres.rows(); ++i) {
    const Eigen::Vector3d c = (p.centres.row(i).transpose() - p.centre) / p.scale;
    g += p.weights.row(i).transpose() * kernel_value(p.kernel, (q - c).norm(), p.support / p.scale);
  }
  return g;
}

Eigen::Matrix3d reference_jacobian(const SplineParts& p, const Eigen::Vector3d& x) {
  const Eigen::Vector3d q = (x - p.centre) / p.scale;
  Eigen::Matrix3d J = p.affine.bottomRows<3>().transpose();
  for (Eigen::Index i = 0; i < p.centres.rows(); ++i) {
    const Eigen::Vector3d d = q - (p.centres.row(i).transpose() - p.centre) / p.scale;
    const double f = kernel_derivative_over_r(p.kernel, d.norm(), p.support / p.scale);
    J += p.weights.row(i).transpose() * (f * d.transpose());
  }
  return J / p.scale;
}

// Restores the best target when a test section ends, also when it fails.
struct RestoreTarget {
  ~RestoreTarget() {
    simd::set_cpu_targets_for_test(0);
    simd::select_target("auto");
  }
};

}  // namespace

TEST_CASE("simd: the machine's targets include the portable baseline, best first", "[tps][simd]") {
  const std::vector<std::string> targets = simd::available_targets();
  REQUIRE(!targets.empty());
  CHECK(targets.back() == "scalar");
  RestoreTarget restore;
  simd::select_target("auto");
  CHECK(simd::current_target() == targets.front());
  CHECK_THAT(simd::describe(), Contains(targets.front()));
}

TEST_CASE("simd: the program's CPU detection finds the targets Highway's library finds",
          "[tps][simd]") {
  // The program dispatches without libhwy.so (tps/dispatch.h); the tests link it to compare.
  RestoreTarget restore;
  simd::set_cpu_targets_for_test(0);
  const std::int64_t hwy_mask = hwy::SupportedTargets() & HWY_TARGETS;
  std::vector<std::string> expected;
  for (const auto& [bit, name] : std::vector<std::pair<std::int64_t, std::string>>{
           {HWY_AVX3, "avx3"}, {HWY_AVX2, "avx2"}, {HWY_SSE4, "sse4"}, {HWY_SSSE3, "ssse3"}})
    if (hwy_mask & bit) expected.push_back(name);
  expected.push_back("scalar");
  CHECK(simd::available_targets() == expected);
}

TEST_CASE("simd: every target assembles K as the scalar reference does", "[tps][simd]") {
  RestoreTarget restore;
  const Eigen::MatrixX3d C = test::random_points(37, 5, 0.6);  // 37: a tail in every width
  for (const std::string& target : simd::available_targets()) {
    simd::select_target(target);
    REQUIRE(simd::current_target() == target);
    for (Kernel kernel : {Kernel::Paper, Kernel::Biharmonic, Kernel::Wendland}) {
      INFO(target << " " << kernel_name(kernel));
      const double support = 0.9;
      const Eigen::Index n = C.rows();
      Eigen::MatrixXd K = Eigen::MatrixXd::Constant(n, n, -7.0);
      simd::kernel_matrix_lower(kernel, C.col(0).data(), C.col(1).data(), C.col(2).data(),
                                std::size_t(n), support, K.data());
      Eigen::MatrixXd ref = Eigen::MatrixXd::Constant(n, n, -7.0);
      for (Eigen::Index j = 0; j < n; ++j)
        for (Eigen::Index i = j; i < n; ++i)
          ref(i, j) = kernel_value(kernel, (C.row(i) - C.row(j)).norm(), support);
      CHECK(rel_diff(K, ref) <= kTol);  // the upper triangle is untouched (-7 in both)
      CHECK(K.diagonal().cwiseAbs().maxCoeff() == kernel_value(kernel, 0.0, support));
      // In column ranges (the fit's threads), the same bits.
      Eigen::MatrixXd parts = Eigen::MatrixXd::Constant(n, n, -7.0);
      for (const auto& [begin, end] : {std::pair<int, int>{0, 1}, {1, 12}, {12, 13}, {13, 37}})
        simd::kernel_matrix_lower(kernel, C.col(0).data(), C.col(1).data(), C.col(2).data(),
                                  std::size_t(n), support, std::size_t(begin), std::size_t(end),
                                  parts.data());
      CHECK(test::same_bits(parts, K));
    }
  }
}

TEST_CASE("simd: every target's symmetric product and projection agree with dense Eigen",
          "[tps][simd]") {
  RestoreTarget restore;
  const Eigen::Index m = 37, lda = 41;  // 37: a tail in every width; lda > m: a strided A
  Eigen::MatrixXd full = Eigen::MatrixXd::Random(m, m);
  full = (full + full.transpose()).eval();
  Eigen::MatrixXd A = Eigen::MatrixXd::Constant(lda, m, std::nan(""));  // the upper part: NaN
  for (Eigen::Index j = 0; j < m; ++j) A.col(j).segment(j, m - j) = full.col(j).tail(m - j);
  const Eigen::MatrixXd X = Eigen::MatrixXd::Random(m, 4);
  // The projection's inputs: K (n by n, lower), V and X (n by 4).
  const Eigen::Index n = m;
  const Eigen::MatrixXd V = Eigen::MatrixXd::Random(n, 4), W = Eigen::MatrixXd::Random(n, 4);
  const double sign = -1.0, lambda = 0.25;
  Eigen::MatrixXd M = full - V * W.transpose() - W * V.transpose();
  M.bottomRightCorner(n - 4, n - 4) *= sign;
  M.bottomRightCorner(n - 4, n - 4).diagonal().array() += lambda;
  const Eigen::VectorXd colsum_ref = M.bottomRightCorner(n - 4, n - 4).cwiseAbs().colwise().sum();
  for (const std::string& target : simd::available_targets()) {
    simd::select_target(target);
    for (std::size_t k = 1; k <= 4; ++k) {
      INFO(target << ", " << k << " columns");
      const Eigen::MatrixXd Xk = X.leftCols(Eigen::Index(k));
      const Eigen::MatrixXd ref = full * Xk;
      // Two column ranges, each into its own sum, add up to A X.
      Eigen::MatrixXd y1 = Eigen::MatrixXd::Zero(m, Eigen::Index(k)), y2 = y1;
      simd::symmetric_lower_product(A.data(), std::size_t(lda), std::size_t(m), Xk.data(), k, 0, 13,
                                    y1.data());
      simd::symmetric_lower_product(A.data(), std::size_t(lda), std::size_t(m), Xk.data(), k, 13,
                                    std::size_t(m), y2.data());
      CHECK(rel_diff(y1 + y2, ref) <= kTol);
    }
    INFO(target << ", projection");
    Eigen::MatrixXd K = Eigen::MatrixXd::Constant(n, n, 5.0);  // the upper part stays 5
    K.triangularView<Eigen::Lower>() = full;
    Eigen::VectorXd colsum = Eigen::VectorXd::Zero(n - 4);
    simd::project_lower(K.data(), std::size_t(n), V.data(), W.data(), sign, lambda, 0, 9,
                        colsum.data());
    simd::project_lower(K.data(), std::size_t(n), V.data(), W.data(), sign, lambda, 9,
                        std::size_t(n), colsum.data());
    Eigen::MatrixXd lower = K.triangularView<Eigen::Lower>();
    Eigen::MatrixXd lower_ref = M.triangularView<Eigen::Lower>();
    CHECK(rel_diff(lower, lower_ref) <= kTol);
    CHECK(K.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().cwiseAbs().maxCoeff() == 5.0);
    CHECK(rel_diff(colsum, colsum_ref) <= kTol);
  }
}

TEST_CASE("simd: every target evaluates g and dg/dx as the scalar reference does", "[tps][simd]") {
  RestoreTarget restore;
  const Eigen::MatrixX3d S = test::random_points(61, 7, 0.2, 0.3);
  const Eigen::MatrixX3d T = 1.3 * S + 2.0 * S.cwiseProduct(S);
  // Queries include the landmarks themselves (r = 0 against one centre).
  Eigen::MatrixX3d X(50, 3);
  X.topRows(40) = test::random_points(40, 8, 0.25, 0.3);
  X.bottomRows(10) = S.topRows(10);
  FitOptions wendland{Kernel::Wendland, 0.0, 0.3};
  for (const FitOptions& o :
       {FitOptions{Kernel::Paper}, FitOptions{Kernel::Biharmonic}, wendland}) {
    const ThinPlateSpline g = fit_tps(S, T, o);
    Eigen::MatrixX3d ref(X.rows(), 3);
    Eigen::MatrixXd ref_j(X.rows(), 9);
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      ref.row(i) = reference_value(g.parts(), X.row(i).transpose()).transpose();
      const Eigen::Matrix3d J = reference_jacobian(g.parts(), X.row(i).transpose());
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) ref_j(i, 3 * r + c) = J(r, c);
    }
    for (const std::string& target : simd::available_targets()) {
      INFO(target << " " << kernel_name(o.kernel));
      simd::select_target(target);
      CHECK(rel_diff(g.evaluate(X), ref) <= kTol);
      CHECK(rel_diff(g.evaluate_jacobians(X), ref_j) <= kTol);
      Eigen::MatrixX3d one(X.rows(), 3);
      Eigen::MatrixXd one_j(X.rows(), 9);
      for (Eigen::Index i = 0; i < X.rows(); ++i) {
        one.row(i) = g(X.row(i).transpose()).transpose();
        const Eigen::Matrix3d J = g.jacobian(X.row(i).transpose());
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) one_j(i, 3 * r + c) = J(r, c);
      }
      CHECK(rel_diff(one, ref) <= kTol);
      CHECK(rel_diff(one_j, ref_j) <= kTol);
      // The fit itself (K assembled by this target) agrees with the best target's fit.
      const ThinPlateSpline h = fit_tps(S, T, o);
      CHECK(rel_diff(h.parts().weights, g.parts().weights) <= 1e-10);
      CHECK(rel_diff(h.evaluate(X), ref) <= 1e-12);
    }
  }
}

TEST_CASE("simd: forcing an unknown target or one the CPU lacks is refused", "[tps][simd]") {
  RestoreTarget restore;
  CHECK_THROWS_AS(simd::select_target("avx9"), InputError);
  CHECK_THROWS_WITH(simd::select_target("avx9"), Contains("avx9") && Contains("scalar"));
  // A CPU with SSE4 at most (mocked): avx2 is refused, sse4 and scalar are accepted.
  simd::set_cpu_targets_for_test(HWY_SSE4 | HWY_SSSE3);
  CHECK_THROWS_WITH(simd::select_target("avx2"), Contains("lacks AVX2") && Contains("sse4"));
  CHECK_NOTHROW(simd::select_target("sse4"));
  CHECK(simd::current_target() == "sse4");
  CHECK_NOTHROW(simd::select_target("auto"));
  CHECK(simd::current_target() == "sse4");
}

TEST_CASE("simd: WORKSPAN_SIMD forces the target of the command line, or is refused",
          "[tps][simd][cli]") {
  const std::vector<std::string> targets = simd::available_targets();
  ::setenv("WORKSPAN_SIMD", "scalar", 1);
  const test::RunResult scalar = test::run_workspan("--version");
  ::setenv("WORKSPAN_SIMD", "avx9", 1);
  const test::RunResult bad = test::run_workspan("--version");
  ::unsetenv("WORKSPAN_SIMD");
  const test::RunResult best = test::run_workspan("--version");
  CHECK(scalar.exit_code == 0);
  CHECK_THAT(scalar.out, Contains("simd: scalar"));
  CHECK(best.exit_code == 0);
  CHECK_THAT(best.out, Contains("simd: " + targets.front()));
  CHECK(bad.exit_code == 1);
  CHECK_THAT(bad.err, Contains("workspan: error: WORKSPAN_SIMD=avx9"));
}
