// SPDX-License-Identifier: GPL-3.0-or-later
// The blocked Cholesky factorisations of the dense fit (tps/cholesky.h) against the matrices
// they factor and LAPACK's own potrf.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "tps/cholesky.h"
#include "tps/lapack.h"

using namespace workspan;

namespace {

// A random symmetric positive definite m by m matrix, B B^T / m + I, stored with a leading
// dimension of m + 3 and NaN in the rows past m (which no factorisation may read).
template <class T>
Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> spd(int m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd B(m, m);
  for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = normal(rng);
  const Eigen::MatrixXd A = B * B.transpose() / double(m) + Eigen::MatrixXd::Identity(m, m);
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> S(m + 3, m);
  S.setConstant(std::numeric_limits<T>::quiet_NaN());
  S.topRows(m) = A.cast<T>();
  return S;
}

// Poison the triangle a factorisation must leave alone (upper: the strictly lower one).
template <class M>
void poison(M& S, int m, bool upper) {
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i)
      if (upper ? i > j : i < j) S(i, j) = std::numeric_limits<typename M::Scalar>::infinity();
}

// How many entries of the poisoned triangle and of the rows past m were changed.
template <class M>
int untouched(const M& S, int m, bool upper) {
  int changed = 0;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < int(S.rows()); ++i) {
      if (i >= m)
        changed += !std::isnan(S(i, j));
      else if (upper ? i > j : i < j)
        changed += !std::isinf(S(i, j));
    }
  return changed;
}

// max |F^T F - A| (upper) or |F F^T - A| (lower) over the triangle, F the factor in S.
template <class M, class A>
double reconstruction_error(const M& S, const A& original, int m, bool upper) {
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(m, m);
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i)
      if (upper ? i <= j : i >= j) F(i, j) = double(S(i, j));
  const Eigen::MatrixXd R =
      upper ? Eigen::MatrixXd(F.transpose() * F) : Eigen::MatrixXd(F * F.transpose());
  return (R - original.topRows(m).template cast<double>()).cwiseAbs().maxCoeff();
}

}  // namespace

TEST_CASE("cholesky: the blocked factors reproduce A, agree with LAPACK's, and touch nothing else",
          "[tps][cholesky]") {
  for (int m : {1, 7, 191, 192, 193, 400, 577}) {
    for (int threads : {1, 2, 3, 5}) {
      INFO("m " << m << ", threads " << threads);
      const int lda = m + 3;
      // float, upper (the mixed path's factor)
      const Eigen::MatrixXf Af = spd<float>(m, unsigned(m));
      Eigen::MatrixXf F = Af, G = Af;
      poison(F, m, true);
      REQUIRE(blocked_cholesky_upper(F.data(), m, lda, threads) == 0);
      int info = 0;
      lapack().spotrf("U", &m, G.data(), &lda, &info, 1);
      REQUIRE(info == 0);
      CHECK(reconstruction_error(F, Af, m, true) <= 50.0 * m * 6e-8);
      double diff = 0.0;
      for (int j = 0; j < m; ++j)
        for (int i = 0; i <= j; ++i) diff = std::max(diff, double(std::abs(F(i, j) - G(i, j))));
      CHECK(diff <= 1e-4);
      CHECK(untouched(F, m, true) == 0);
      // double, lower (the double path's)
      const Eigen::MatrixXd Ad = spd<double>(m, unsigned(m) + 1);
      Eigen::MatrixXd D = Ad, E = Ad;
      poison(D, m, false);
      REQUIRE(blocked_cholesky_lower(D.data(), m, lda, threads) == 0);
      lapack().dpotrf("L", &m, E.data(), &lda, &info, 1);
      REQUIRE(info == 0);
      CHECK(reconstruction_error(D, Ad, m, false) <= 50.0 * m * 1.2e-16);
      diff = 0.0;
      for (int j = 0; j < m; ++j)
        for (int i = j; i < m; ++i) diff = std::max(diff, std::abs(D(i, j) - E(i, j)));
      CHECK(diff <= 1e-12);
      CHECK(untouched(D, m, false) == 0);
    }
  }
}

TEST_CASE("cholesky: the same bits every run for a given thread count", "[tps][cholesky]") {
  const int m = 700, lda = m + 3;
  for (int threads : {1, 2, 4}) {
    INFO("threads " << threads);
    const Eigen::MatrixXf A = spd<float>(m, 11);
    Eigen::MatrixXf F1 = A, F2 = A;
    REQUIRE(blocked_cholesky_upper(F1.data(), m, lda, threads) == 0);
    REQUIRE(blocked_cholesky_upper(F2.data(), m, lda, threads) == 0);
    CHECK(std::memcmp(F1.data(), F2.data(), sizeof(float) * std::size_t(m) * lda) == 0);
    const Eigen::MatrixXd B = spd<double>(m, 12);
    Eigen::MatrixXd D1 = B, D2 = B;
    REQUIRE(blocked_cholesky_lower(D1.data(), m, lda, threads) == 0);
    REQUIRE(blocked_cholesky_lower(D2.data(), m, lda, threads) == 0);
    CHECK(std::memcmp(D1.data(), D2.data(), sizeof(double) * std::size_t(m) * lda) == 0);
  }
}

TEST_CASE("cholesky: a matrix that is not positive definite gives LAPACK's info",
          "[tps][cholesky]") {
  // The identity with a negative pivot at row p (0-based): the leading minor of order p + 1
  // is the first that is not positive definite, in the first block, at a block's edge and in
  // a later one.
  const int m = 600, lda = m;
  for (int p : {0, 5, 191, 192, 450, 599}) {
    for (int threads : {1, 2}) {
      INFO("pivot " << p << ", threads " << threads);
      Eigen::MatrixXf F = Eigen::MatrixXf::Identity(m, m);
      F(p, p) = -1.0f;
      Eigen::MatrixXf G = F;
      int info = 0;
      lapack().spotrf("U", &m, G.data(), &lda, &info, 1);
      CHECK(info == p + 1);
      CHECK(blocked_cholesky_upper(F.data(), m, lda, threads) == p + 1);
      Eigen::MatrixXd D = Eigen::MatrixXd::Identity(m, m);
      D(p, p) = -1.0;
      CHECK(blocked_cholesky_lower(D.data(), m, lda, threads) == p + 1);
    }
  }
}
