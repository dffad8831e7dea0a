// SPDX-License-Identifier: GPL-3.0-or-later
// InverseNormEstimate (tps/inverse_norm.h): LAPACK's xLACN2 driven by the caller's solves,
// against LAPACK's own estimate (dpocon, spocon) and the exact ||A^-1||_1.
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/QR>
#include <random>
#include <string>
#include <vector>

#include "tps/inverse_norm.h"
#include "tps/lapack.h"

using namespace workspan;

namespace {

// A random symmetric positive definite m by m matrix of condition about 10^decades: Q D Q^T
// with a random orthogonal Q and log-uniform D.
Eigen::MatrixXd random_spd(Eigen::Index m, double decades, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd G(m, m);
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = 0; i < m; ++i) G(i, j) = normal(rng);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ();
  Eigen::VectorXd d(m);
  for (Eigen::Index i = 0; i < m; ++i)
    d(i) = std::pow(10.0, -decades * double(i) / double(std::max<Eigen::Index>(m - 1, 1)));
  Eigen::MatrixXd A = Q * d.asDiagonal() * Q.transpose();
  return 0.5 * (A + A.transpose());
}

// The estimate with solves by `solve` (y = A^-1 x), and how many it took.
template <typename Solve>
double estimate_with(Eigen::Index m, Solve solve, int& solves, double* bound = nullptr) {
  InverseNormEstimate e(m);
  solves = 0;
  while (!e.done()) {
    e.take(solve(e.vector()));
    ++solves;
    if (bound) *bound = e.lower_bound();
  }
  return e.value();
}

}  // namespace

// G G^T + 1e-3 I for a random m by m G, or a Gaussian kernel matrix exp(-(p_i - p_j)^2) +
// 1e-6 I of m random points: matrices on which the iteration sometimes runs past its first
// round (7 to 9 solves instead of 4 or 5).
Eigen::MatrixXd random_gram(Eigen::Index m, bool gaussian, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixXd A(m, m);
  if (gaussian) {
    Eigen::VectorXd p(m);
    for (Eigen::Index i = 0; i < m; ++i) p(i) = normal(rng);
    for (Eigen::Index j = 0; j < m; ++j)
      for (Eigen::Index i = 0; i < m; ++i) A(i, j) = std::exp(-(p(i) - p(j)) * (p(i) - p(j)));
    A.diagonal().array() += 1e-6;
  } else {
    Eigen::MatrixXd G(m, m);
    for (Eigen::Index j = 0; j < m; ++j)
      for (Eigen::Index i = 0; i < m; ++i) G(i, j) = normal(rng);
    A = G * G.transpose();
    A.diagonal().array() += 1e-3;
  }
  return A;
}

TEST_CASE("tps: InverseNormEstimate gives dpocon's estimate from the same factor", "[tps]") {
  std::vector<Eigen::MatrixXd> cases;
  std::vector<std::string> names;
  for (const Eigen::Index m : {1, 2, 7, 60, 250})
    for (const double decades : {0.0, 3.0, 8.0})
      for (const unsigned seed : {1u, 2u}) {
        cases.push_back(random_spd(m, decades, seed + unsigned(m)));
        names.push_back("m " + std::to_string(m) + ", 10^" + std::to_string(int(decades)));
      }
  for (unsigned seed = 0; seed < 40; ++seed) {
    const Eigen::Index m = 10 + Eigen::Index(seed);
    cases.push_back(random_gram(m, seed % 2 == 1, seed));
    names.push_back("gram m " + std::to_string(m) + (seed % 2 ? " gaussian" : ""));
  }
  int longest = 0;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    INFO(names[c]);
    const Eigen::MatrixXd& A = cases[c];
    const Eigen::Index m = A.rows();
    Eigen::MatrixXd L = A;
    const int mm = int(m);
    int info = 0;
    lapack().dpotrf("L", &mm, L.data(), &mm, &info, 1);
    REQUIRE(info == 0);
    const double anorm = A.cwiseAbs().colwise().sum().maxCoeff();
    double rcond = 0.0;
    std::vector<double> work(std::size_t(3 * m));
    std::vector<int> iwork(static_cast<std::size_t>(m));
    lapack().dpocon("L", &mm, L.data(), &mm, &anorm, &rcond, work.data(), iwork.data(), &info, 1);
    REQUIRE(info == 0);
    const auto solve = [&](const Eigen::VectorXd& x) {
      Eigen::VectorXd y = x;
      const int one = 1;
      int status = 0;
      lapack().dpotrs("L", &mm, &one, L.data(), &mm, y.data(), &mm, &status, 1);
      return y;
    };
    int solves = 0;
    double bound = 0.0;
    const double est = estimate_with(m, solve, solves, &bound);
    // dpocon's estimate, 1 / (rcond ||A||_1): the same iteration on the same solves.
    CHECK(est == Approx(1.0 / (rcond * anorm)).epsilon(1e-9));
    CHECK(solves <= 11);  // xLACN2: at most 5 iterations of 2 solves, and the final one
    longest = std::max(longest, solves);
    // A lower bound of the exact norm, and not far below it on such matrices.
    const double exact = A.inverse().cwiseAbs().colwise().sum().maxCoeff();
    CHECK(est <= exact * (1.0 + 1e-8));
    CHECK(est >= exact / 3.0);
    CHECK(bound <= exact * (1.0 + 1e-8));
    CHECK(bound >= est * (1.0 - 1e-12));
  }
  CHECK(longest >= 7);  // some case iterated past the first round
}

TEST_CASE("tps: InverseNormEstimate on a float factor agrees with spocon", "[tps]") {
  // The dense fit's use: solves by a float Cholesky factor (spotrs), the vectors rounded to
  // float, as the mixed path makes them, against spocon on the same factor.
  const Eigen::Index m = 300;
  const Eigen::MatrixXd A = random_spd(m, 4.0, 7);
  Eigen::MatrixXf U = A.cast<float>();
  const int mm = int(m), four = 4;
  int info = 0;
  lapack().spotrf("U", &mm, U.data(), &mm, &info, 1);
  REQUIRE(info == 0);
  const float anorm = A.cast<float>().cwiseAbs().colwise().sum().maxCoeff();
  float rcond = 0.0f;
  std::vector<float> work(std::size_t(3 * m));
  std::vector<int> iwork(static_cast<std::size_t>(m));
  lapack().spocon("U", &mm, U.data(), &mm, &anorm, &rcond, work.data(), iwork.data(), &info, 1);
  REQUIRE(info == 0);
  Eigen::MatrixXf X = Eigen::MatrixXf::Constant(m, 4, 0.5f);  // three other columns, as there
  const auto solve = [&](const Eigen::VectorXd& x) {
    X.col(3) = x.cast<float>();
    int status = 0;
    lapack().spotrs("U", &mm, &four, U.data(), &mm, X.data(), &mm, &status, 1);
    const Eigen::VectorXd y = X.col(3).cast<double>();
    X.leftCols<3>().setConstant(0.5f);
    return y;
  };
  int solves = 0;
  const double est = estimate_with(m, solve, solves);
  CHECK(est * double(anorm) == Approx(1.0 / double(rcond)).epsilon(1e-4));
}
