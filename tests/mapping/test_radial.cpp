// SPDX-License-Identifier: GPL-3.0-or-later
// The radial model (mapping/radial.h): fold-free on random star-shaped pairs of boundaries
// (extreme aspect ratios, a 50x stretch across directions, an origin near the wall), exact at
// the landmarks, analytic Jacobian, exact inverse, bit-exact mapping file.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "common/error.h"
#include "landmarks/ray_sets.h"
#include "mapping/hull_radius.h"
#include "mapping/inverse.h"
#include "mapping/mapping.h"
#include "mapping/mapping_file.h"
#include "mapping/radial.h"
#include "mesh/primitives.h"
#include "support/support.h"
#include "tps/simd.h"

using namespace workspan;

namespace {

// A random smooth star-shaped radial function rho(u) > 0: exp of a few random lobes, scaled
// so that max / min over the directions is about `spread`.
struct RadialShape {
  Eigen::MatrixX3d lobes;  // lobe axes
  Eigen::VectorXd amp;

  double log_rho(const Eigen::Vector3d& u) const {
    double f = 0.0;
    for (Eigen::Index k = 0; k < lobes.rows(); ++k)
      f += amp(k) * std::exp(4.0 * (lobes.row(k).dot(u) - 1.0));
    return f;
  }
};

RadialShape random_shape(std::mt19937& rng, double spread) {
  std::normal_distribution<double> n(0, 1);
  RadialShape s;
  s.lobes.resize(6, 3);
  s.amp.resize(6);
  for (int k = 0; k < 6; ++k) {
    Eigen::Vector3d a(n(rng), n(rng), n(rng));
    s.lobes.row(k) = a.normalized().transpose();
    s.amp(k) = n(rng);
  }
  // Rescale the amplitudes so that the log-range is log(spread).
  const Eigen::MatrixX3d D = fibonacci_directions(2000);
  double lo = 1e300, hi = -1e300;
  for (Eigen::Index i = 0; i < D.rows(); ++i) {
    const double f = s.log_rho(D.row(i).transpose());
    lo = std::min(lo, f);
    hi = std::max(hi, f);
  }
  s.amp *= std::log(spread) / (hi - lo);
  return s;
}

struct Case {
  RadialFrame master, slave;
  Eigen::MatrixX3d source, target;
};

// Landmarks on the two star-shaped boundaries along n common directions of the frames.
Case random_case(unsigned seed, double spread, const Eigen::Vector3d& master_scale,
                 const Eigen::Vector3d& slave_scale, int n = 100) {
  std::mt19937 rng(seed);
  const RadialShape m = random_shape(rng, std::sqrt(spread));
  const RadialShape s = random_shape(rng, std::sqrt(spread));
  Case c;
  c.master.origin = Eigen::Vector3d(0.1, -0.2, 0.3);
  c.master.scale = master_scale;
  c.slave.origin = Eigen::Vector3d(1.0, 2.0, -0.5);
  c.slave.scale = slave_scale;
  const Eigen::MatrixX3d U = fibonacci_directions(n);
  c.source.resize(n, 3);
  c.target.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d u = U.row(i).transpose();
    c.source.row(i) =
        (c.master.origin + c.master.scale.cwiseProduct(std::exp(m.log_rho(u)) * u)).transpose();
    c.target.row(i) =
        (c.slave.origin + c.slave.scale.cwiseProduct(std::exp(s.log_rho(u)) * u)).transpose();
  }
  return c;
}

Eigen::Matrix3d central_differences(const RadialMap& g, const Eigen::Vector3d& x, double h) {
  Eigen::Matrix3d J;
  for (int c = 0; c < 3; ++c) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(c) = h;
    J.col(c) = (g(x + d) - g(x - d)) / (2.0 * h);
  }
  return J;
}

}  // namespace

TEST_CASE("radial: no fold anywhere on a dense grid, for random star-shaped pairs",
          "[mapping][radial]") {
  struct Variant {
    const char* name;
    double spread;
    Eigen::Vector3d ms, ss;
  };
  const Variant variants[] = {
      {"moderate", 3.0, {0.3, 0.2, 0.25}, {0.2, 0.2, 0.3}},
      {"extreme aspect", 3.0, {0.5, 0.01, 0.2}, {0.02, 0.6, 0.05}},
      {"50x stretch across directions", 50.0, {0.3, 0.2, 0.25}, {0.2, 0.2, 0.3}},
  };
  for (unsigned seed = 1; seed <= 4; ++seed) {
    for (const Variant& v : variants) {
      INFO(v.name << ", seed " << seed);
      const Case c = random_case(seed, v.spread, v.ms, v.ss);
      const RadialMap g = fit_radial(c.source, c.target, c.master, c.slave);
      // A 41^3 grid over the master landmarks' box, grown by half: inside, outside, and
      // through the core around the origin.
      const Eigen::Vector3d lo = c.source.colwise().minCoeff().transpose();
      const Eigen::Vector3d hi = c.source.colwise().maxCoeff().transpose();
      const Eigen::Vector3d mid = 0.5 * (lo + hi), half = 0.75 * (hi - lo);
      const int n = 41;
      double min_det = 1e300;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
          for (int k = 0; k < n; ++k) {
            const Eigen::Vector3d f(2.0 * i / (n - 1) - 1, 2.0 * j / (n - 1) - 1,
                                    2.0 * k / (n - 1) - 1);
            const Eigen::Vector3d x = mid + half.cwiseProduct(f);
            min_det = std::min(min_det, g.jacobian(x).determinant());
          }
      CHECK(min_det > 0.0);
      // At the origin and next to it the map is the core's s0 scaling, not a fold either.
      CHECK(g.jacobian(c.master.origin).determinant() > 0.0);
      CHECK(g.jacobian(c.master.origin + Eigen::Vector3d(1e-9, 0, 0)).determinant() > 0.0);
    }
  }
}

TEST_CASE("radial: every landmark maps exactly onto its target", "[mapping][radial]") {
  for (double spread : {1.5, 50.0}) {
    const Case c = random_case(11, spread, {0.4, 0.05, 0.2}, {0.1, 0.3, 0.3});
    const Mapping g = fit_radial(c.source, c.target, c.master, c.slave);
    CHECK(g.landmark_residuals().rowwise().norm().maxCoeff() <= 1e-9);
  }
}

TEST_CASE("radial: the analytic Jacobian equals central differences, core and beyond",
          "[mapping][radial]") {
  const Case c = random_case(5, 10.0, {0.3, 0.1, 0.2}, {0.2, 0.25, 0.15});
  const RadialMap g = fit_radial(c.source, c.target, c.master, c.slave);
  const double eps = g.parts().core_radius;
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0, 1);
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector3d u = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    // Radii (normalised units) in the core, at its edge and beyond the landmarks.
    const double r = eps * (0.05 + 0.02 * t);
    const Eigen::Vector3d x = c.master.origin + c.master.scale.cwiseProduct(r * u);
    const Eigen::Matrix3d J = g.jacobian(x);
    const Eigen::Matrix3d F = central_differences(g, x, 1e-7 * c.master.scale.minCoeff());
    INFO("r / eps = " << r / eps);
    CHECK((J - F).norm() <= 1e-5 * J.norm());
    CHECK(J.determinant() > 0.0);
  }
}

TEST_CASE("radial: the inverse is exact and invert converges at once from it",
          "[mapping][radial][inverse]") {
  const Case c = random_case(3, 20.0, {0.3, 0.1, 0.2}, {0.2, 0.25, 0.15});
  const Mapping g = fit_radial(c.source, c.target, c.master, c.slave);
  const RadialMap& r = *g.radial();
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0, 1);
  for (int t = 0; t < 300; ++t) {
    const Eigen::Vector3d u = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const double rad = 0.002 * t * r.parts().core_radius * 10.0;
    const Eigen::Vector3d x = c.master.origin + c.master.scale.cwiseProduct(rad * u);
    const Eigen::Vector3d y = g(x);
    CHECK((r.inverse(y) - x).norm() <= 1e-12 * (1.0 + x.norm()));
    const InverseResult res = invert(g, y, inverse_start(g, y));
    CHECK(res.converged);
    CHECK(res.iterations <= 1);
  }
}

TEST_CASE("radial: more pairs than a dense solve can take are refused, naming the count",
          "[mapping][radial]") {
  const Case c = random_case(4, 2.0, {0.3, 0.2, 0.25}, {0.2, 0.2, 0.3}, 3001);
  CHECK_THROWS_WITH(fit_radial(c.source, c.target, c.master, c.slave),
                    Catch::Contains("3001") && Catch::Contains("landmarks.count"));
}

TEST_CASE("radial: pairs not on common rays are refused, naming the pair", "[mapping][radial]") {
  Case c = random_case(2, 3.0, {0.3, 0.2, 0.25}, {0.2, 0.2, 0.3});
  c.target.row(7) += Eigen::RowVector3d(0.05, 0.0, 0.0);
  try {
    (void)fit_radial(c.source, c.target, c.master, c.slave);
    FAIL("no error");
  } catch (const InputError& e) {
    // Row 7 is pair 8: the radial messages count pairs from 1, as the spline's do.
    CHECK_THAT(e.what(),
               Catch::Contains("landmark pair 8 (master") && Catch::Contains("common ray"));
  }
}

TEST_CASE("radial: the messages count landmark pairs from 1, as the rows of the pairs file",
          "[mapping][radial]") {
  // They counted from 0, and a pair after a merged repeat by the directions kept ("pairs 2
  // and 5" for rows 4 and 6 below).
  Case c = random_case(2, 3.0, {0.3, 0.2, 0.25}, {0.2, 0.2, 0.3});
  c.source.row(1) = c.source.row(0);  // a repeat of pair 1, merged with it
  c.target.row(1) = c.target.row(0);
  // Pair 6 on pair 4's rays, stretched differently.
  c.source.row(5) = c.source.row(3);
  c.target.row(5) =
      c.slave.origin.transpose() + 1.1 * (c.target.row(3) - c.slave.origin.transpose());
  CHECK_THROWS_WITH(fit_radial(c.source, c.target, c.master, c.slave),
                    Catch::StartsWith("radial map: landmark pairs 4 and 6 share a direction"));
  Case o = random_case(2, 3.0, {0.3, 0.2, 0.25}, {0.2, 0.2, 0.3});
  o.source.row(0) = o.master.origin.transpose();
  CHECK_THROWS_WITH(fit_radial(o.source, o.target, o.master, o.slave),
                    Catch::StartsWith("radial map: landmark pair 1 sits at its ray origin"));
}

TEST_CASE("radial: the mapping file round-trips bit-identically and old readers refuse it",
          "[mapping][radial][mapping_file]") {
  test::ScratchDir dir;
  const Case c = random_case(8, 5.0, {0.3, 0.2, 0.25}, {0.2, 0.2, 0.3});
  const Mapping g = fit_radial(c.source, c.target, c.master, c.slave);
  write_mapping(dir / "radial.json", g);
  const Mapping back = read_map(dir / "radial.json");
  REQUIRE(back.model() == MapModel::Radial);
  const Eigen::MatrixX3d X = test::random_points(500, 3, 0.3, 0.1);
  CHECK(test::same_bits(back.evaluate(X), g.evaluate(X)));
  CHECK(test::same_bits(back.evaluate_jacobians(X), g.evaluate_jacobians(X)));
  CHECK(mapping_json(back) == mapping_json(g));
  // The thin plate spline reader names the model and the reader to use.
  try {
    (void)read_mapping(dir / "radial.json");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("radial") && Catch::Contains("read_map"));
  }
  // A version-1 reader refuses by the version; a later model name is refused by this one.
  std::string text = test::read_text(dir / "radial.json");
  const auto at = text.find("\"radial\"");
  REQUIRE(at != std::string::npos);
  text.replace(at, 8, "\"spiral\"");
  test::write_text(dir / "spiral.json", text);
  try {
    (void)read_map(dir / "spiral.json");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Catch::Contains("spiral.json") && Catch::Contains("\"spiral\""));
  }
}

namespace {

// A convex polytope: the convex hull of a stretched, rotated icosahedron-like point set is
// awkward to build without CGAL here, so take an axis-aligned box with one corner cut off
// (7 planes) given directly as planes a_f = n_f / d_f about the origin.
Eigen::MatrixX3d cut_box_planes(const Eigen::Vector3d& origin) {
  // Box [-1, 2] x [-0.5, 0.5] x [-0.3, 0.9] and the cut x + y + z <= 2.
  std::vector<std::pair<Eigen::Vector3d, double>> planes = {
      {{1, 0, 0}, 2.0},
      {{-1, 0, 0}, 1.0},
      {{0, 1, 0}, 0.5},
      {{0, -1, 0}, 0.5},
      {{0, 0, 1}, 0.9},
      {{0, 0, -1}, 0.3},
      {Eigen::Vector3d(1, 1, 1).normalized(), 2.0 / std::sqrt(3.0)}};
  Eigen::MatrixX3d A(Eigen::Index(planes.size()), 3);
  for (std::size_t f = 0; f < planes.size(); ++f) {
    const Eigen::Vector3d& n = planes[f].first;
    A.row(Eigen::Index(f)) = (n / (planes[f].second - n.dot(origin))).transpose();
  }
  return A;
}

}  // namespace

TEST_CASE("hull radius: the smoothed radii bracket the polytope's and meet it on its faces",
          "[mapping][radial]") {
  const Eigen::Vector3d origin(0.2, -0.1, 0.1);
  const Eigen::MatrixX3d A = cut_box_planes(origin);
  const SmoothHullRadius inner(A, 100.0, SmoothSide::Inner), outer(A, 100.0, SmoothSide::Outer);
  const Eigen::MatrixX3d D = fibonacci_directions(4000);
  int on_face = 0;
  for (Eigen::Index i = 0; i < D.rows(); ++i) {
    const Eigen::Vector3d u = D.row(i).transpose();
    const Eigen::VectorXd dots = A * u;
    const double exact = dots.maxCoeff();  // 1 / rho
    const double hi = inner.inverse_radius(u), lo = outer.inverse_radius(u);
    CHECK(hi >= exact * (1.0 - 1e-14));
    CHECK(lo <= exact * (1.0 + 1e-14));
    CHECK(hi - exact <= std::log(7.0) / 100.0 + 1e-12);
    // Away from every edge (the second-best facet 0.5 below in a.u), both are exact.
    Eigen::VectorXd sorted = dots;
    std::sort(sorted.data(), sorted.data() + sorted.size());
    if (sorted(sorted.size() - 1) - sorted(sorted.size() - 2) > 0.5) {
      ++on_face;
      CHECK(std::abs(hi - exact) <= 1e-12 * exact);
      CHECK(std::abs(lo - exact) <= 1e-12 * exact);
    }
    // The gradients are those of the functions (central differences along two tangents).
    for (const SmoothHullRadius* h : {&inner, &outer}) {
      Eigen::Vector3d g;
      h->inverse_radius(u, &g);
      const Eigen::Vector3d t = u.unitOrthogonal();
      const double step = 1e-6;
      const double fd = (h->inverse_radius((u + step * t).normalized()) -
                         h->inverse_radius((u - step * t).normalized())) /
                        (2.0 * step);
      CHECK(std::abs(g.dot(t) - fd) <= 1e-5 * (1.0 + std::abs(fd)));
    }
  }
  CHECK(on_face > 1000);
}

TEST_CASE("radial hull variant: fold-free, landmarks exact, the master boundary onto the slave's",
          "[mapping][radial]") {
  // Master: the cut box about one origin; slave: the same polytope scaled and shifted (a
  // different frame), landmarks on common rays.
  const Eigen::Vector3d om(0.2, -0.1, 0.1);
  const Eigen::MatrixX3d Am = cut_box_planes(om);
  Eigen::MatrixX3d As = cut_box_planes(Eigen::Vector3d(-0.3, 0.2, 0.0));
  As.col(2) *= 0.5;  // a different shape: stretched twice along z in its frame
  RadialFrame master{om, Eigen::Vector3d::Ones()}, slave{Eigen::Vector3d(5, 6, 7), {2, 1, 1}};
  const Eigen::MatrixX3d U = fibonacci_directions(100);
  Eigen::MatrixX3d S(100, 3), T(100, 3);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d u = U.row(i).transpose();
    S.row(i) = (master.origin + u / (Am * u).maxCoeff()).transpose();
    T.row(i) = (slave.origin + slave.scale.cwiseProduct(u / (As * u).maxCoeff())).transpose();
  }
  RadialHulls hulls;
  hulls.master_planes = Am;
  hulls.slave_planes = As;
  const Mapping g = fit_radial(S, T, master, slave, RadialOptions{}, hulls);
  CHECK(g.landmark_residuals().rowwise().norm().maxCoeff() <= 1e-9);
  const RadialMap& r = *g.radial();
  double worst = 0.0, min_det = 1e300;
  const Eigen::MatrixX3d D = fibonacci_directions(3000);
  for (Eigen::Index i = 0; i < D.rows(); ++i) {
    const Eigen::Vector3d u = D.row(i).transpose();
    // A master boundary point goes onto the slave boundary, up to the edges' rounding.
    const Eigen::Vector3d x = master.origin + u / (Am * u).maxCoeff();
    const Eigen::Vector3d q = (g(x) - slave.origin).cwiseQuotient(slave.scale);
    const double slave_radius = 1.0 / (As * q.normalized()).maxCoeff();
    worst = std::max(worst, std::abs(q.norm() - slave_radius) / slave_radius);
    for (double t : {0.01, 0.3, 0.99, 1.5})
      min_det =
          std::min(min_det, r.jacobian(master.origin + t * (x - master.origin)).determinant());
  }
  CHECK(worst <= 0.03);
  CHECK(min_det > 0.0);
  test::ScratchDir dir;
  write_mapping(dir / "hull.json", g);
  const Mapping back = read_map(dir / "hull.json");
  const Eigen::MatrixX3d X = test::random_points(300, 5, 0.5, 0.1);
  CHECK(test::same_bits(back.evaluate(X), g.evaluate(X)));
  CHECK(test::same_bits(back.evaluate_jacobians(X), g.evaluate_jacobians(X)));
}

TEST_CASE("hull radius: the cell tables skip nothing that counts (many facets, every side)",
          "[mapping][radial]") {
  // 600 planes tangent to an ellipsoid in random directions: a polytope with many small facets
  // and shallow edges, like the convex hull of a dense recording.
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  const Eigen::Vector3d axes(0.9, 0.35, 0.5);
  Eigen::MatrixX3d A(600, 3);
  for (Eigen::Index f = 0; f < A.rows(); ++f) {
    const Eigen::Vector3d v = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    // The tangent plane at the ellipsoid point p = axes .* v: n = v ./ axes, n . x = n . p.
    const Eigen::Vector3d n = v.cwiseQuotient(axes);
    A.row(f) = (n / n.dot(axes.cwiseProduct(v))).transpose();
  }
  const Eigen::MatrixX3d D = fibonacci_directions(20000);
  // Every instruction set this CPU runs (mapping/hull_simd.h), against the same reference.
  for (const std::string& target : simd::available_targets()) {
    simd::select_target(target);
    // The default window and cube map, and the shell profile's master hull (radial.cpp): a
    // narrower window on a coarser map, whose skipped terms are below 1e-10 of h.
    struct Config {
      double beta, window;
      int cells;
      double tolerance;
    };
    for (const Config& config : {Config{30.0, 40.0, 16, 1e-14}, Config{400.0, 40.0, 16, 1e-14},
                                 Config{60.0, 25.0, 8, 1e-10}}) {
      const double beta = config.beta;
      for (SmoothSide side : {SmoothSide::Inner, SmoothSide::Outer}) {
        const SmoothHullRadius h(A, beta, side, config.window, config.cells);
        double worst = 0.0, worst_grad = 0.0;
        for (Eigen::Index i = 0; i < D.rows(); ++i) {
          const Eigen::Vector3d u = D.row(i).transpose();
          // The reference: every facet, no table.
          const Eigen::ArrayXd d = (A * u).array();
          const double M = d.maxCoeff();
          const Eigen::ArrayXd w = (beta * (d - M)).exp();
          const Eigen::Vector3d mean_a = (A.transpose() * w.matrix()) / w.sum();
          double ref;
          Eigen::Vector3d ref_grad;
          if (side == SmoothSide::Inner) {
            ref = M + std::log(w.sum()) / beta;
            ref_grad = mean_a;
          } else {
            const double mean_d = (w * (d - M)).sum() / w.sum();
            ref = M + mean_d;
            const Eigen::Vector3d mean_da = (A.transpose() * (w * (d - M)).matrix()) / w.sum();
            ref_grad = mean_a + beta * (mean_da - mean_d * mean_a);
          }
          Eigen::Vector3d grad;
          const double got = h.inverse_radius(u, &grad);
          worst = std::max(worst, std::abs(got - ref) / ref);
          worst_grad = std::max(worst_grad, (grad - ref_grad).norm() / ref_grad.norm());
        }
        CAPTURE(target, beta, config.window, side == SmoothSide::Inner);
        CHECK(worst <= config.tolerance);
        CHECK(worst_grad <= 100.0 * config.tolerance);
      }
    }
  }
  simd::select_target("auto");
}

namespace {

// #n planes a_f = n_f / d_f (about `origin`) tangent to the ellipsoid with these semi-axes
// (centred at 0) in random directions: a polytope of many small facets, like a dense hull.
Eigen::MatrixX3d ellipsoid_planes(unsigned seed, int n, const Eigen::Vector3d& axes,
                                  const Eigen::Vector3d& origin) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::MatrixX3d A(n, 3);
  for (int f = 0; f < n; ++f) {
    const Eigen::Vector3d v = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    const Eigen::Vector3d normal_f = v.cwiseQuotient(axes).normalized();
    const double d = normal_f.dot(axes.cwiseProduct(v));  // tangent at axes .* v
    A.row(f) = (normal_f / (d - normal_f.dot(origin))).transpose();
  }
  return A;
}

struct HullCase {
  RadialFrame master, slave;
  RadialHulls hulls;
  Eigen::MatrixX3d source, target;
};

// Landmarks on both polytopes along 100 common directions of the frames.
HullCase hull_case(const Eigen::MatrixX3d& Am, const Eigen::MatrixX3d& As, RadialProfile profile) {
  HullCase c;
  c.master = {Eigen::Vector3d(0.1, 0.2, -0.3), Eigen::Vector3d(0.3, 0.2, 0.25)};
  c.slave = {Eigen::Vector3d(1.0, -2.0, 0.5), Eigen::Vector3d(0.2, 0.4, 0.3)};
  c.hulls.master_planes = Am;
  c.hulls.slave_planes = As;
  c.hulls.profile = profile;
  if (profile == RadialProfile::Core) {
    c.hulls.master_sharpness = c.hulls.sharpness;
    c.hulls.margin = RadialHulls::kCoreMargin;
    c.hulls.correction_support = RadialHulls::kCoreSupport;
  }
  const Eigen::MatrixX3d U = fibonacci_directions(100);
  c.source.resize(100, 3);
  c.target.resize(100, 3);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d u = U.row(i).transpose();
    c.source.row(i) =
        (c.master.origin + c.master.scale.cwiseProduct(u / (Am * u).maxCoeff())).transpose();
    c.target.row(i) =
        (c.slave.origin + c.slave.scale.cwiseProduct(u / (As * u).maxCoeff())).transpose();
  }
  return c;
}

}  // namespace

TEST_CASE(
    "radial hull variant, both profiles: no fold on a dense grid, landmarks exact, "
    "Jacobian, inverse and file exact (extreme aspect, origin near the wall)",
    "[mapping][radial]") {
  // Master: a flat ellipsoid (20:1) seen from near its wall; slave: an elongated one, so the
  // stretch varies about 20x across directions.
  const Eigen::MatrixX3d Am =
      ellipsoid_planes(3, 400, {1.0, 0.3, 0.05}, Eigen::Vector3d(0.8, 0.05, 0.0));
  const Eigen::MatrixX3d As = ellipsoid_planes(4, 150, {0.2, 1.0, 0.4}, Eigen::Vector3d::Zero());
  for (const auto& [profile, kappa] :
       {std::pair{RadialProfile::Shell, 0.5}, std::pair{RadialProfile::Shell, 1.0},
        std::pair{RadialProfile::Shell, 0.05}, std::pair{RadialProfile::Core, 1.0}}) {
    const bool shell = profile == RadialProfile::Shell;
    CAPTURE(shell, kappa);
    HullCase c = hull_case(Am, As, profile);
    c.hulls.shell_end_slope = kappa;
    const Mapping g = fit_radial(c.source, c.target, c.master, c.slave, RadialOptions{}, c.hulls);
    const RadialMap& r = *g.radial();
    CHECK(g.landmark_residuals().rowwise().norm().maxCoeff() <= 1e-9);
    // det > 0 from the origin to beyond the boundary, along 3000 directions.
    const Eigen::MatrixX3d D = fibonacci_directions(3000);
    double min_det = 1e300;
    for (Eigen::Index i = 0; i < D.rows(); ++i) {
      const Eigen::Vector3d u = D.row(i).transpose();
      const double rho = 1.0 / (Am * u).maxCoeff();
      for (double t : {0.001, 0.1, 0.3, 0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 0.99, 1.0, 1.3}) {
        const Eigen::Vector3d x = c.master.origin + c.master.scale.cwiseProduct(t * rho * u);
        min_det = std::min(min_det, r.jacobian(x).determinant());
      }
    }
    CHECK(min_det > 0.0);
    // The analytic Jacobian against central differences, and the exact inverse, at radii
    // across the shell's pieces.
    std::mt19937 rng(5);
    std::normal_distribution<double> n(0, 1);
    std::uniform_real_distribution<double> t01(0.05, 1.4);
    for (int k = 0; k < 300; ++k) {
      const Eigen::Vector3d u = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
      const double rho = 1.0 / (Am * u).maxCoeff();
      const Eigen::Vector3d x = c.master.origin + c.master.scale.cwiseProduct(t01(rng) * rho * u);
      const Eigen::Matrix3d J = r.jacobian(x);
      const Eigen::Matrix3d F = central_differences(r, x, 1e-7 * c.master.scale.minCoeff());
      CHECK((J - F).norm() <= 1e-5 * J.norm());
      CHECK((r.inverse(r(x)) - x).norm() <= 1e-12 * (1.0 + x.norm()));
    }
    // On the rounded master boundary (and beyond it, where R is affine in r) dR/dr = kappa R(1)
    // / rho~, along 500 directions: in the frames, dR/dr = u . (A_s^-1 J A_m u).
    if (shell) {
      const SmoothHullRadius rounded(Am, c.hulls.master_sharpness, SmoothSide::Outer);
      const Eigen::MatrixX3d E = fibonacci_directions(500);
      for (Eigen::Index i = 0; i < E.rows(); ++i) {
        const Eigen::Vector3d u = E.row(i).transpose();
        const double rho = 1.0 / rounded.inverse_radius(u);
        const auto at = [&](double t) {
          return Eigen::Vector3d(c.master.origin + c.master.scale.cwiseProduct(t * rho * u));
        };
        const double R1 = (r(at(1.0)) - c.slave.origin).cwiseQuotient(c.slave.scale).norm();
        for (double t : {1.0, 1.2}) {
          const Eigen::Matrix3d J = r.jacobian(at(t));
          const double dR_dr = u.dot(c.slave.scale.cwiseInverse().asDiagonal() * J *
                                     c.master.scale.asDiagonal() * u);
          CHECK(dR_dr == Approx(kappa * R1 / rho).epsilon(1e-7));
        }
      }
    }
    // Through the file: the shell needs version 3, which a version-2 reader refuses, and an end
    // slope below 1 version 4, which a version-3 reader refuses.
    test::ScratchDir dir;
    write_mapping(dir / "hull.json", g);
    const std::string text = test::read_text(dir / "hull.json");
    CHECK_THAT(text, Catch::Contains(!shell        ? "\"version\": 2"
                                     : kappa < 1.0 ? "\"version\": 4"
                                                   : "\"version\": 3"));
    CHECK((text.find("\"shell\"") != std::string::npos) == shell);
    CHECK((text.find("\"shell_end_slope\"") != std::string::npos) == (shell && kappa < 1.0));
    const Mapping back = read_map(dir / "hull.json");
    const Eigen::MatrixX3d X = test::random_points(300, 6, 0.3, 0.1);
    CHECK(test::same_bits(back.evaluate(X), g.evaluate(X)));
    CHECK(test::same_bits(back.evaluate_jacobians(X), g.evaluate_jacobians(X)));
    CHECK(mapping_json(back) == mapping_json(g));
  }
}

TEST_CASE("radial shell: a version-3 file without its profile fields is refused, naming them",
          "[mapping][radial][mapping_file]") {
  const Eigen::MatrixX3d Am = ellipsoid_planes(5, 100, {0.5, 0.4, 0.3}, Eigen::Vector3d::Zero());
  const HullCase c = hull_case(Am, Am, RadialProfile::Shell);
  const std::string good =
      mapping_json(fit_radial(c.source, c.target, c.master, c.slave, RadialOptions{}, c.hulls));
  {  // version 3 is the radial model's only: a flow there is refused
    std::string bad = good;
    const auto at = bad.find("\"radial\"");
    REQUIRE(at != std::string::npos);
    bad.replace(at, 8, "\"flow\"");
    try {
      (void)parse_map(bad, "shell.json");
      FAIL("no error for a flow in version 3");
    } catch (const InputError& e) {
      CHECK_THAT(e.what(), Catch::Contains("shell.json") && Catch::Contains("flow in version 2"));
    }
  }
  for (const std::string field : {"shell_peak", "shell_start", "master_sharpness", "profile"}) {
    std::string bad = good;
    const auto at = bad.find("\"" + field + "\"");
    REQUIRE(at != std::string::npos);
    bad.replace(at, field.size() + 2, "\"x" + field + "\"");
    try {
      (void)parse_map(bad, "shell.json");
      FAIL("no error for " << field);
    } catch (const InputError& e) {
      CHECK_THAT(e.what(), Catch::Contains("shell.json") && Catch::Contains(field));
    }
  }
}

TEST_CASE(
    "radial shell: a version-4 file needs an end slope from 0.05 to below 1, and the library "
    "refuses one outside its range",
    "[mapping][radial][mapping_file]") {
  const Eigen::MatrixX3d Am = ellipsoid_planes(5, 100, {0.5, 0.4, 0.3}, Eigen::Vector3d::Zero());
  HullCase c = hull_case(Am, Am, RadialProfile::Shell);
  c.hulls.shell_end_slope = 0.5;
  const std::string good =
      mapping_json(fit_radial(c.source, c.target, c.master, c.slave, RadialOptions{}, c.hulls));
  REQUIRE_THAT(good,
               Catch::Contains("\"version\": 4") && Catch::Contains("\"shell_end_slope\": 0.5"));
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string bad = good;
    const auto at = bad.find(from);
    REQUIRE(at != std::string::npos);
    bad.replace(at, from.size(), to);
    return bad;
  };
  for (const char* value : {"0.01", "1", "1.5", "-0.5", "null", "\"0.5\""}) {
    CAPTURE(value);
    CHECK_THROWS_WITH(
        parse_map(with("\"shell_end_slope\": 0.5", std::string("\"shell_end_slope\": ") + value),
                  "slope.json"),
        Catch::Contains("slope.json") && Catch::Contains("shell_end_slope"));
  }
  CHECK_THROWS_WITH(parse_map(with("\"shell_end_slope\"", "\"xshell_end_slope\""), "slope.json"),
                    Catch::Contains("slope.json") && Catch::Contains("shell_end_slope"));
  // The same map as version 3 would be read with end slope 1, so the version stays 4 and a
  // reader that knows only 1 to 3 refuses it; the library refuses the slope outside its range.
  c.hulls.shell_end_slope = 0.04;
  CHECK_THROWS_WITH(fit_radial(c.source, c.target, c.master, c.slave, RadialOptions{}, c.hulls),
                    Catch::Contains("end slope"));
}

TEST_CASE(
    "radial shell: Psi and E are C1 with Psi' = H and E' = S in [0, 1], Psi(1) = H(1) = h1, "
    "and the end slope's coefficients put R = T and dR/dr = kappa R / r on the boundary",
    "[mapping][radial]") {
  for (const auto& [a, b] : {std::pair{0.5, 0.85}, std::pair{0.2, 0.4}, std::pair{0.7, 0.95}}) {
    for (const double kappa : {1.0, 0.5, 0.05}) {
      CAPTURE(a, b, kappa);
      const ShellRamp ramp(a, b, kappa);
      CHECK(ramp.h1() == Approx((1.0 - a) / (1.0 + b)));
      CHECK(ramp(1.0).Psi == Approx(ramp.h1()).epsilon(1e-14));
      CHECK(ramp(1.0).H == Approx(ramp.h1()).epsilon(1e-14));
      const double c = 0.5 * (1.0 - b);
      CHECK(ramp(1.0).E == Approx(c).epsilon(1e-14));
      CHECK(ramp(1.0).S == 1.0);
      CHECK(ramp(b).E == 0.0);
      if (kappa == 1.0) CHECK((ramp.dip() == 0.0 && ramp.beta() == 1.0));
      // On the boundary, for any tau and s0 the shell is given: R(1) = s0 + h1 D - e c = tau
      // and dR/dr = s0 + h1 D - e = kappa tau (rho = 1).
      for (const auto& [tau, s0] :
           {std::pair{1.0, 1.0}, std::pair{2.5, 0.7}, std::pair{0.9, 0.4}}) {
        const double D = (ramp.beta() * tau - s0) / ramp.h1(),
                     e = ramp.dip() * (s0 + ramp.h1() * D);
        CHECK(s0 + D * ramp(1.0).Psi - e * ramp(1.0).E == Approx(tau).epsilon(1e-13));
        CHECK(s0 + D * ramp(1.0).H - e * ramp(1.0).S == Approx(kappa * tau).epsilon(1e-13));
      }
      const double h = 1e-6;
      for (double t = 0.0; t <= 1.6; t += 0.0137) {
        const ShellRamp::Value v = ramp(t);
        CHECK(v.H >= 0.0);
        CHECK(v.H <= 1.0);
        CHECK(v.S >= 0.0);
        CHECK(v.S <= 1.0);
        CHECK((ramp(t + h).Psi - ramp(t - h).Psi) / (2 * h) == Approx(v.H).margin(1e-8));
        CHECK((ramp(t + h).E - ramp(t - h).E) / (2 * h) == Approx(v.S).margin(1e-8));
        // H and S themselves continuous (|H'| <= 1.5 / the narrower piece): no jump at the
        // pieces' ends.
        CHECK(std::abs(ramp(t + h).H - ramp(t - h).H) <= 4.0 * h / std::min(b - a, 1.0 - b));
        CHECK(std::abs(ramp(t + h).S - ramp(t - h).S) <= 4.0 * h / (1.0 - b));
      }
      for (double end : {a, b, 1.0}) {
        CHECK(std::abs(ramp(end + 1e-12).Psi - ramp(end - 1e-12).Psi) <= 1e-11);
        CHECK(std::abs(ramp(end + 1e-12).H - ramp(end - 1e-12).H) <= 1e-10);
        CHECK(std::abs(ramp(end + 1e-12).E - ramp(end - 1e-12).E) <= 1e-11);
        CHECK(std::abs(ramp(end + 1e-12).S - ramp(end - 1e-12).S) <= 1e-10);
      }
    }
  }
}

TEST_CASE(
    "hull planes: a fine convex mesh is checked edge by edge; a dent or a second shell "
    "is refused",
    "[mapping][radial]") {
  // 81,920 faces and 40,962 vertices: more plane-vertex pairs than the all-against-all test
  // takes, so convexity is decided by the edges and the solid angle alone.
  const Eigen::Vector3d origin(0.01, -0.02, 0.03), scale(0.1, 0.1, 0.1);
  const TriangleMesh sphere = icosphere_mesh(0.1, 6, origin);
  REQUIRE(double(sphere.F.rows()) * double(sphere.V.rows()) > 2e8);
  const Eigen::MatrixX3d planes = hull_planes(sphere, origin, scale);
  CHECK(planes.rows() == sphere.F.rows());
  // One vertex pushed in by 1 % of the radius: its edges turn the wrong way.
  TriangleMesh dented = sphere;
  dented.V.row(123) = origin.transpose() + 0.99 * (dented.V.row(123) - origin.transpose());
  CHECK_THROWS_WITH(hull_planes(dented, origin, scale),
                    Catch::Matchers::Contains("not convex") &&
                        Catch::Matchers::Contains("outside the plane of its neighbour"));
  // A second, smaller sphere inside the first: each shell is convex at every edge, but the
  // directions from the origin are covered twice.
  const TriangleMesh inner = icosphere_mesh(0.05, 6, origin);
  TriangleMesh two = sphere;
  two.V.resize(sphere.V.rows() + inner.V.rows(), 3);
  two.V << sphere.V, inner.V;
  two.F.resize(sphere.F.rows() + inner.F.rows(), 3);
  two.F << sphere.F, (inner.F.array() + int(sphere.V.rows())).matrix();
  CHECK_THROWS_WITH(hull_planes(two, origin, scale),
                    Catch::Matchers::Contains("covers the directions 2 times"));
  // The same checks on a coarse mesh, where every vertex is also tested against every plane.
  const TriangleMesh coarse = icosphere_mesh(0.1, 2, origin);
  CHECK(hull_planes(coarse, origin, scale).rows() == coarse.F.rows());
  TriangleMesh coarse_dent = coarse;
  coarse_dent.V.row(5) = origin.transpose() + 0.9 * (coarse_dent.V.row(5) - origin.transpose());
  CHECK_THROWS_WITH(hull_planes(coarse_dent, origin, scale),
                    Catch::Matchers::Contains("not convex"));
}

namespace {

/// Mapping::operator() (for the radial model its value-only path, RadialMap::value) and the
/// batch evaluate(X) against the value that comes with the Jacobian, bit for bit, at `X`.
void check_value_alone(const Mapping& g, const Eigen::MatrixX3d& X) {
  int differ = 0;
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    const Eigen::Vector3d x = X.row(i).transpose();
    Eigen::Vector3d y;
    Eigen::Matrix3d J;
    g.evaluate(x, y, J);
    differ += !test::same_bits(g(x), y);
  }
  CHECK(differ == 0);
  Eigen::MatrixX3d Y;
  Eigen::MatrixXd JX;
  g.evaluate(X, Y, JX);
  CHECK(test::same_bits(g.evaluate(X), Y));
}

/// Points about a frame's origin: the origin itself, within 1e-9 of it, in the core, across
/// the shell's pieces and beyond the boundary (radius t * rho_hint along random directions),
/// far away, and random points of the box.
Eigen::MatrixX3d points_about(const RadialFrame& f, double rho_hint, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> t(0.0, 1.6);
  Eigen::MatrixX3d X(4000, 3);
  X.row(0) = f.origin.transpose();
  X.row(1) = (f.origin + Eigen::Vector3d(1e-9, -2e-10, 0.0)).transpose();
  X.row(2) = (f.origin + Eigen::Vector3d(1e3, -2e3, 5e2)).transpose();
  for (Eigen::Index i = 3; i < X.rows(); ++i) {
    const Eigen::Vector3d u = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const double r = i % 10 == 0 ? 1e-3 * t(rng) : t(rng);  // a tenth near the origin
    X.row(i) = (f.origin + f.scale.cwiseProduct(r * rho_hint * u)).transpose();
  }
  X.bottomRows(500) =
      test::random_points(500, seed + 1, 2.0 * f.scale.maxCoeff() * rho_hint).rowwise() +
      f.origin.transpose();
  return X;
}

}  // namespace

TEST_CASE(
    "radial, flow, tps: the value alone is the value evaluated with the Jacobian, bit for bit",
    "[mapping][radial]") {
  // The spline variant (star-shaped pairs, extreme aspect too), the hull variant with both
  // profiles, the flow and the thin plate spline, all through Mapping.
  for (unsigned seed = 1; seed <= 3; ++seed) {
    INFO("seed " << seed);
    const Case c =
        random_case(seed, seed == 3 ? 50.0 : 3.0, {0.3, 0.2, 0.25},
                    seed == 2 ? Eigen::Vector3d(0.02, 0.6, 0.05) : Eigen::Vector3d(0.2, 0.2, 0.3));
    const Mapping spline = fit_radial(c.source, c.target, c.master, c.slave);
    REQUIRE(spline.radial()->parts().hulls.empty());
    check_value_alone(spline, points_about(c.master, 1.0, seed));
  }
  const Eigen::MatrixX3d Am =
      ellipsoid_planes(3, 400, {1.0, 0.3, 0.05}, Eigen::Vector3d(0.8, 0.05, 0.0));
  const Eigen::MatrixX3d As = ellipsoid_planes(4, 150, {0.2, 1.0, 0.4}, Eigen::Vector3d::Zero());
  for (RadialProfile profile : {RadialProfile::Shell, RadialProfile::Core}) {
    INFO((profile == RadialProfile::Shell ? "shell" : "core"));
    const HullCase c = hull_case(Am, As, profile);
    const Mapping g = fit_radial(c.source, c.target, c.master, c.slave, RadialOptions{}, c.hulls);
    REQUIRE(!g.radial()->parts().hulls.empty());
    // rho about 1 / max a_f . u: the ellipsoid's radii in the frame, up to 1 / 0.05.
    check_value_alone(g, points_about(c.master, 0.2, 7));
    check_value_alone(g, points_about(c.master, 1.0, 8));
  }
  {
    // A dense master hull (1,500 facets, like a hull of a long recording) rounded softly, so
    // that many facets count in each sum, with a denser slave: where a value path that summed
    // in another order (a fused multiply-add where the full path rounds twice) differed.
    const Eigen::MatrixX3d Dm =
        ellipsoid_planes(12, 1500, {0.6, 0.5, 0.4}, Eigen::Vector3d(0.05, -0.02, 0.03));
    const Eigen::MatrixX3d Ds = ellipsoid_planes(13, 300, {0.5, 0.8, 0.6}, Eigen::Vector3d::Zero());
    const HullCase c = hull_case(Dm, Ds, RadialProfile::Shell);
    const Mapping g = fit_radial(c.source, c.target, c.master, c.slave, RadialOptions{}, c.hulls);
    for (unsigned seed : {14u, 15u, 16u, 17u, 18u})
      check_value_alone(g, points_about(c.master, 1.5, seed));
  }
  const Case c = random_case(5, 3.0, {0.3, 0.2, 0.25}, {0.2, 0.2, 0.3}, 60);
  FitOptions o;
  o.kernel = Kernel::Biharmonic;
  check_value_alone(fit_tps(c.source, c.target, o), points_about(c.master, 1.0, 9));
  const Eigen::MatrixX3d near = points_about(c.master, 1.0, 10).topRows(300);
  check_value_alone(fit_flow(c.source, c.target, near, FlowOptions{}),
                    points_about(c.master, 1.0, 11));
}
