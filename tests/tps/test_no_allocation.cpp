// SPDX-License-Identifier: GPL-3.0-or-later
// One-point evaluation and the Jacobian allocate nothing on the heap (the 1 kHz loop).
//
// The test binary's malloc counts calls made while a flag is set and forwards to glibc's
// allocator (__libc_malloc), so free() and every other allocator entry point stay glibc's.
// Eigen's dynamic matrices and operator new both come through malloc.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <random>

#include "landmarks/ray_sets.h"
#include "mapping/flow.h"
#include "mapping/inverse.h"
#include "mapping/mapping.h"
#include "mapping/radial.h"
#include "tps/spline.h"

namespace {
thread_local bool counting = false;
thread_local long allocations = 0;
}  // namespace

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
// Under ASan or TSan (make sanitize, make tsan) malloc is the sanitizer's, and a replacement
// that forwards to glibc would hand the sanitizer's free() memory it never allocated: count
// through the sanitizer's allocation hook instead (declared here: GCC ships no header for it).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
[[maybe_unused]] const int hooks_installed = __sanitizer_install_malloc_and_free_hooks(
    [](const volatile void*, std::size_t) {
      if (counting) ++allocations;
    },
    [](const volatile void*) {});
}  // namespace
#else
extern "C" void* __libc_malloc(std::size_t size);

extern "C" void* malloc(std::size_t size) {
  if (counting) ++allocations;
  return __libc_malloc(size);
}
#endif

using namespace workspan;

TEST_CASE("tps: one-point evaluation and Jacobian make no heap allocation", "[tps]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixX3d S(101, 3);  // not a multiple of the evaluation block
  for (Eigen::Index i = 0; i < S.size(); ++i) S.data()[i] = u(rng);
  const Eigen::MatrixX3d T = 1.5 * S + S.cwiseProduct(S);
  // The counter itself works: a dynamic Eigen vector allocates.
  counting = true;
  allocations = 0;
  {
    Eigen::VectorXd v(1000);
    v.setOnes();
    REQUIRE(v.sum() == 1000.0);
  }
  counting = false;
  REQUIRE(allocations >= 1);

  FitOptions wendland{Kernel::Wendland, 0.0, 0.7};
  for (const FitOptions& o :
       {FitOptions{Kernel::Paper}, FitOptions{Kernel::Biharmonic}, wendland}) {
    INFO(kernel_name(o.kernel));
    const ThinPlateSpline g = fit_tps(S, T, o);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d jsum = Eigen::Matrix3d::Zero();
    counting = true;
    allocations = 0;
    for (int k = 0; k < 100; ++k) {
      const Eigen::Vector3d x(0.01 * k - 0.5, 0.3, -0.2);
      sum += g(x);
      jsum += g.jacobian(x);
    }
    counting = false;
    CHECK(allocations == 0);
    CHECK(sum.allFinite());
    CHECK(jsum.allFinite());
  }
}

TEST_CASE("mapping: inverting one point makes no heap allocation", "[mapping][inverse]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixX3d S(60, 3);
  for (Eigen::Index i = 0; i < S.size(); ++i) S.data()[i] = u(rng);
  const Eigen::MatrixX3d T = 1.2 * S + 0.1 * S.cwiseProduct(S);
  for (Kernel k : {Kernel::Paper, Kernel::Biharmonic}) {
    INFO(kernel_name(k));
    const ThinPlateSpline g = fit_tps(S, T, FitOptions{k});
    int converged = 0;
    counting = true;
    allocations = 0;
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d y = g(Eigen::Vector3d(0.005 * i - 0.25, 0.1, -0.2));
      converged += invert(g, y, inverse_start(g, y)).converged;
    }
    counting = false;
    CHECK(allocations == 0);
    CHECK(converged == 100);
  }
}

TEST_CASE("mapping: the flow's one-point value and Jacobian make no heap allocation",
          "[mapping][flow]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixX3d S(50, 3);
  for (Eigen::Index i = 0; i < S.size(); ++i) S.data()[i] = u(rng);
  const Eigen::MatrixX3d T = 1.2 * S + 0.3 * S.cwiseProduct(S);
  for (Kernel k : {Kernel::Paper, Kernel::Biharmonic}) {
    INFO(kernel_name(k));
    FlowOptions o;
    o.fit.kernel = k;
    const FlowMap f = fit_flow(S, T, S, o);
    REQUIRE(f.steps().size() >= 2);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), y;
    Eigen::Matrix3d jsum = Eigen::Matrix3d::Zero(), J;
    counting = true;
    allocations = 0;
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d x(0.01 * i - 0.5, 0.3, -0.2);
      sum += f(x);
      jsum += f.jacobian(x);
      f.evaluate(x, y, J);
      sum += y;
      jsum += J;
    }
    counting = false;
    CHECK(allocations == 0);
    CHECK(sum.allFinite());
    CHECK(jsum.allFinite());
  }
}

TEST_CASE("mapping: every model's one-point value, Jacobian and inverse make no heap allocation",
          "[mapping][radial]") {
  // Landmarks on a stretched sphere about one origin and an ellipsoid about another, along the
  // same directions (the radial model's input).
  const int n = 61;  // not a multiple of the evaluation block
  Eigen::MatrixX3d S(n, 3), T(n, 3);
  const Eigen::MatrixX3d U = fibonacci_directions(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d u = U.row(i).transpose();
    S.row(i) = (0.3 * (1.0 + 0.2 * u.x() * u.x()) * u).transpose();
    T.row(i) = (Eigen::Vector3d(1, 2, 3) + 0.5 * (1.0 + 0.4 * u.z() * u.z()) * u).transpose();
  }
  const RadialFrame master{Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()};
  const RadialFrame slave{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Ones()};
  FlowOptions flow;
  const Mapping models[] = {Mapping(fit_tps(S, T, FitOptions{Kernel::Biharmonic})),
                            Mapping(fit_radial(S, T, master, slave)),
                            Mapping(fit_flow(S, T, S, flow))};
  for (const Mapping& g : models) {
    INFO(map_model_name(g.model()));
    Eigen::Vector3d sum = Eigen::Vector3d::Zero(), y;
    Eigen::Matrix3d jsum = Eigen::Matrix3d::Zero(), J;
    int converged = 0;
    counting = true;
    allocations = 0;
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d x(0.004 * i - 0.2, 0.05, -0.1);
      g.evaluate(x, y, J);
      sum += g(x) + y;
      jsum += g.jacobian(x) + J;
      converged += invert(g, y, inverse_start(g, y)).converged;
    }
    counting = false;
    CHECK(allocations == 0);
    CHECK(sum.allFinite());
    CHECK(jsum.allFinite());
    CHECK(converged == 100);
  }
}
