// SPDX-License-Identifier: GPL-3.0-or-later
// The thread count (common/threads.h: WORKSPAN_THREADS, set_thread_count) changes how the
// dense factorisation (OpenBLAS) and the batch loops split their work, not the results.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "common/error.h"
#include "common/parallel.h"
#include "common/threads.h"
#include "support/support.h"
#include "tps/spline.h"

using namespace workspan;
using Catch::Matchers::Contains;

namespace {

double rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& ref) {
  return (a - ref).cwiseAbs().maxCoeff() / ref.cwiseAbs().maxCoeff();
}

struct RestoreThreads {
  ~RestoreThreads() { set_thread_count(0); }
};

}  // namespace

TEST_CASE("threads: fits and evaluations agree across thread counts to 1e-13", "[tps][threads]") {
  RestoreThreads restore;
  // Large enough that OpenBLAS splits the factorisation, the projection and the refinement's
  // products are split over threads (tps/system.cpp, kParallelWork) and so is the batch.
  const Eigen::MatrixX3d S = test::random_points(1100, 21, 0.2);
  const Eigen::MatrixX3d T = S + 0.3 * S.cwiseProduct(S).rowwise().reverse();
  const Eigen::MatrixX3d X = test::random_points(20000, 22, 0.22);
  for (Solver solver : {Solver::NullSpace, Solver::LU}) {
    for (Kernel kernel : {Kernel::Paper, Kernel::Biharmonic}) {
      INFO(kernel_name(kernel) << (solver == Solver::LU ? " LU" : " null-space"));
      FitOptions o;
      o.kernel = kernel;
      o.solver = solver;
      // In double: the mixed factorisation's float factor depends on how OpenBLAS splits it, and
      // its refinement stops at a residual test, not at the same bits (the case below).
      o.precision = Precision::Double;
      set_thread_count(1);
      const ThinPlateSpline g1 = fit_tps(S, T, o);
      const Eigen::MatrixX3d y1 = g1.evaluate(X);
      const Eigen::MatrixXd j1 = g1.evaluate_jacobians(X);
      for (int threads : {2, 3}) {
        INFO(threads << " threads");
        set_thread_count(threads);
        REQUIRE(thread_count() == threads);
        const ThinPlateSpline g = fit_tps(S, T, o);
        CHECK(rel_diff(g.evaluate(X), y1) <= 1e-13);
        CHECK(rel_diff(g1.evaluate(X), y1) == 0.0);  // evaluation: the same bits
        CHECK(rel_diff(g1.evaluate_jacobians(X), j1) == 0.0);
        CHECK(std::abs(g.bending_energy() - g1.bending_energy()) <=
              1e-11 * std::abs(g1.bending_energy()));
      }
    }
  }
}

TEST_CASE("threads: mixed-precision fits agree across thread counts to their refinement's test",
          "[tps][threads]") {
  RestoreThreads restore;
  const Eigen::MatrixX3d S = test::random_points(1100, 23, 0.2);
  const Eigen::MatrixX3d T = S + 0.3 * S.cwiseProduct(S).rowwise().reverse();
  const Eigen::MatrixX3d X = test::random_points(5000, 24, 0.22);
  set_thread_count(1);
  const ThinPlateSpline g1 = fit_tps(S, T, FitOptions{});
  REQUIRE(g1.refinement_steps() > 0);  // the float factor was kept
  const Eigen::MatrixX3d y1 = g1.evaluate(X);
  for (int threads : {2, 3}) {
    INFO(threads << " threads");
    set_thread_count(threads);
    const ThinPlateSpline g = fit_tps(S, T, FitOptions{});
    // Each refinement stops once max |r| <= sqrt(m) eps ||A||_1 max |g| (tps/spline.h,
    // Precision::Auto), which bounds g's difference by the condition estimate times that; the
    // values of g differ far less (1.5e-13 here when this test was written).
    CHECK(rel_diff(g.evaluate(X), y1) <= 1e-11);
    CHECK((g.evaluate(S) - T).cwiseAbs().maxCoeff() <= 1e-12);
  }
}

TEST_CASE("threads: WORKSPAN_THREADS sets the count, a bad value is refused",
          "[tps][threads][cli]") {
  RestoreThreads restore;
  ::setenv("WORKSPAN_THREADS", "3", 1);
  CHECK(thread_count() == 3);
  ::setenv("WORKSPAN_THREADS", "0", 1);
  CHECK_THROWS_AS(thread_count(), InputError);
  CHECK_THROWS_WITH(thread_count(), Contains("WORKSPAN_THREADS=0"));
  const test::RunResult bad = test::run_workspan("--version");
  ::setenv("WORKSPAN_THREADS", "1", 1);
  const test::RunResult one = test::run_workspan("--version");
  ::unsetenv("WORKSPAN_THREADS");
  CHECK(thread_count() >= 1);
  CHECK(bad.exit_code == 1);
  CHECK_THAT(bad.err, Contains("workspan: error: WORKSPAN_THREADS=0 is not a positive integer"));
  CHECK(one.exit_code == 0);
  CHECK_THAT(one.out, Contains("1 thread"));
}

TEST_CASE("threads: an exception in a batch loop's thread reaches the caller, OpenBLAS is capped",
          "[tps][threads]") {
  RestoreThreads restore;
  set_thread_count(4);
  // Thrown in the chunk of the third thread: before, std::terminate; now rethrown once every
  // thread has been joined, and the other chunks ran.
  std::vector<int> done(400, 0);
  const auto f = [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index i = begin; i < end; ++i) done[std::size_t(i)] = 1;
    if (begin <= 250 && 250 < end) throw InputError("row 250");
  };
  CHECK_THROWS_WITH(parallel_for_rows(400, 1e9, f), Contains("row 250"));
  CHECK(std::count(done.begin(), done.end(), 1) == 400);
  // More threads than the hardware has: the batch loops take them, OpenBLAS does not.
  set_thread_count(kMaxThreads);
  CHECK(thread_count() == kMaxThreads);
  CHECK(blas_thread_count() == int(std::max(1u, std::thread::hardware_concurrency())));
  set_thread_count(1);
  CHECK(blas_thread_count() == 1);
}
