// SPDX-License-Identifier: GPL-3.0-or-later
// The four boundary methods on shapes with known boundaries (tests/support/shapes.h).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <vector>

#include "boundary/boundary.h"
#include "common/error.h"
#include "demo/simulate.h"
#include "mesh/exact/measures.h"
#include "support/shapes.h"

using workspan::Boundary;
using workspan::BoundaryMethod;
using workspan::BoundaryOptions;
using workspan::TestShape;

namespace {

Boundary run(const Eigen::MatrixX3d& P, BoundaryMethod method, BoundaryOptions o = {}) {
  o.method = method;
  return workspan::compute_boundary(P, o);
}

double relative_error(double v, double truth) {
  return std::abs(v - truth) / truth;
}

}  // namespace

TEST_CASE("boundary: the convex hull holds every sample and matches convex volumes", "[boundary]") {
  for (const TestShape s : {TestShape::Box, TestShape::Cylinder, TestShape::Sphere}) {
    const Eigen::MatrixX3d P = workspan::sample_shape(s, 4000, 11);
    for (const auto engine : {workspan::HullEngine::Qhull, workspan::HullEngine::Cgal}) {
      INFO(workspan::shape_name(s) << " " << workspan::hull_engine_name(engine));
      BoundaryOptions o;
      o.hull = engine;
      const Boundary b = run(P, BoundaryMethod::Convex, o);
      CHECK(workspan::check_mesh(b.mesh).ok());
      CHECK(workspan::fraction_inside(b.mesh, P) == 1.0);
      // The hull of 4000 uniform samples misses a shell of order n^(-2/3) of the volume
      // (measured: sphere 7.0 %, the worst), never more than the true shape.
      const double v = workspan::volume(b.mesh);
      CHECK(v < workspan::shape_volume(s));
      CHECK(relative_error(v, workspan::shape_volume(s)) < 0.08);
    }
  }
}

TEST_CASE("boundary: Qhull and CGAL give the same hull", "[boundary]") {
  const Eigen::MatrixX3d P = workspan::sample_shape(TestShape::CShape, 3000, 5);
  BoundaryOptions cgal;
  cgal.hull = workspan::HullEngine::Cgal;
  const Boundary q = run(P, BoundaryMethod::Convex);
  const Boundary c = run(P, BoundaryMethod::Convex, cgal);
  CHECK(workspan::volume(q.mesh) == Approx(workspan::volume(c.mesh)).epsilon(1e-12));
  CHECK(q.mesh.V.rows() == c.mesh.V.rows());
}

TEST_CASE("boundary: slices on a convex shape come close to the convex hull", "[boundary]") {
  for (const TestShape s : {TestShape::Sphere, TestShape::Cylinder}) {
    const Eigen::MatrixX3d P = workspan::sample_shape(s, 6000, 3);
    const double hull = workspan::volume(run(P, BoundaryMethod::Convex).mesh);
    for (const auto axis : {workspan::SliceAxis::Z, workspan::SliceAxis::X}) {
      INFO(workspan::shape_name(s) << " axis " << (axis == workspan::SliceAxis::Z ? "z" : "x"));
      BoundaryOptions o;
      o.axis = axis;
      const Boundary b = run(P, BoundaryMethod::Slices, o);
      CHECK(workspan::check_mesh(b.mesh).ok());
      CHECK(b.bands == 12);  // 6000 samples / 500 per band
      CHECK(b.slice_thickness > 0.0);
      CHECK(b.skipped.empty());
      // Measured: sphere 6.6 % (z) and 6.2 % (x) from the hull, the cylinder closer.
      CHECK(relative_error(workspan::volume(b.mesh), hull) < 0.08);
    }
  }
}

TEST_CASE("boundary: slices report the bands they skip", "[boundary]") {
  // Two slabs with an empty gap between them.
  Eigen::MatrixX3d P = workspan::sample_shape(TestShape::Box, 2000, 9);
  for (Eigen::Index i = 0; i < P.rows(); ++i) P(i, 2) += P(i, 2) > 0.0 ? 0.1 : -0.1;
  BoundaryOptions o;
  o.slice_thickness = 0.02;
  const Boundary b = run(P, BoundaryMethod::Slices, o);
  CHECK(workspan::check_mesh(b.mesh).ok());
  CHECK(b.slice_thickness == 0.02);
  REQUIRE(b.skipped.size() >= 8);  // the 0.2 m gap holds 10 bands, the end ones partly
  for (const auto& skip : b.skipped) {
    CHECK(skip.reason == "fewer than 3 samples");
    CHECK(skip.lo > -0.1);
    CHECK(skip.hi < 0.1 + 1e-12);
  }
}

TEST_CASE("boundary: slices of a pyramid's corners are one band's prism, not a flat one",
          "[boundary]") {
  // The apex alone in the upper band (skipped) left the base's square stacked on itself at one
  // height: no volume, which the check calls inward-oriented.
  Eigen::MatrixX3d P(5, 3);
  P << 0, 0, 1, -1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0;
  for (const auto axis : {workspan::SliceAxis::Z, workspan::SliceAxis::X}) {
    INFO("axis " << (axis == workspan::SliceAxis::Z ? "z" : "x"));
    BoundaryOptions o;
    o.axis = axis;
    const Boundary b = run(P, BoundaryMethod::Slices, o);
    CHECK(workspan::check_mesh(b.mesh).ok());
    CHECK(workspan::volume(b.mesh) > 0.0);
  }
  BoundaryOptions o;
  const Boundary b = run(P, BoundaryMethod::Slices, o);
  CHECK(b.bands == 1);
  CHECK(b.slice_thickness == 1.0);
  CHECK(b.skipped.empty());
  CHECK(workspan::volume(b.mesh) == Approx(4.0).epsilon(1e-12));  // the 2 x 2 x 1 prism
  CHECK(b.mesh.V.col(2).minCoeff() == 0.0);                       // from the base up to the apex
  CHECK(b.mesh.V.col(2).maxCoeff() == 1.0);
  // A thickness given stays, and the flat stack it gives is refused.
  o.slice_thickness = 0.3;
  CHECK_THROWS_AS(run(P, BoundaryMethod::Slices, o), workspan::ComputeError);
}

TEST_CASE("boundary: each method's boundary carries its check, for the stages after it",
          "[boundary]") {
  const Eigen::MatrixX3d P = workspan::sample_shape(TestShape::CShape, 3000, 5);
  for (const BoundaryMethod m : {BoundaryMethod::Slices, BoundaryMethod::Convex,
                                 BoundaryMethod::AlphaShape, BoundaryMethod::AlphaWrap}) {
    INFO(workspan::method_name(m));
    const Boundary b = run(P, m);
    const workspan::MeshCheck c = workspan::check_mesh(b.mesh);
    CHECK(b.check.ok());
    CHECK(b.check.message == c.message);
    CHECK(b.check.components == c.components);
    CHECK(b.check.solids == c.solids);
    CHECK(b.check.cavities == c.cavities);
    CHECK(b.check.cavity_volume == c.cavity_volume);
    CHECK(b.check.zero_area_faces == c.zero_area_faces);
  }
}

TEST_CASE("boundary: the alpha wrap encloses every sample and is a closed manifold", "[boundary]") {
  for (const TestShape s : {TestShape::Sphere, TestShape::CShape}) {
    INFO(workspan::shape_name(s));
    const Eigen::MatrixX3d P = workspan::sample_shape(s, 5000, 21);
    const Boundary b = run(P, BoundaryMethod::AlphaWrap);
    const workspan::MeshCheck c = workspan::check_mesh(b.mesh);
    CHECK(c.ok());
    CHECK(c.components == 1);
    CHECK(workspan::fraction_inside(b.mesh, P) == 1.0);
    CHECK(b.alpha == Approx(workspan::bounding_box_diagonal(P) / 20.0));
  }
}

TEST_CASE("boundary: a recording that rests at one position wraps as if it were there once",
          "[boundary][hardening]") {
  // 60,000 samples at one position (a minute's rest at 1 kHz) once overflowed the stack in the
  // k-d tree of CGAL's wrap oracle, which cannot split more than 10 equal points apart.
  const Eigen::MatrixX3d S = workspan::sample_shape(TestShape::Sphere, 2000, 5);
  Eigen::MatrixX3d P(S.rows() + 60000, 3);
  P << S, S.row(0).replicate(60000, 1);
  const Boundary once = run(S, BoundaryMethod::AlphaWrap);
  const Boundary rested = run(P, BoundaryMethod::AlphaWrap);
  CHECK(workspan::check_mesh(rested.mesh).ok());
  CHECK(rested.mesh.V == once.mesh.V);
  CHECK(rested.mesh.F == once.mesh.F);
}

TEST_CASE("boundary: the alpha-shape volume grows with alpha", "[boundary]") {
  const Eigen::MatrixX3d P = workspan::sample_shape(TestShape::CShape, 3000, 4);
  const Boundary first = run(P, BoundaryMethod::AlphaShape);
  CHECK(workspan::check_mesh(first.mesh).ok());
  CHECK(first.alpha >= 8.0 * first.optimal_alpha);
  double previous = workspan::volume(first.mesh);
  int compared = 0;
  for (const double factor : {2.0, 4.0, 16.0, 64.0, 1000.0}) {
    INFO("alpha x " << factor);
    BoundaryOptions o;
    o.alpha = first.alpha * factor;
    try {
      const Boundary b = run(P, BoundaryMethod::AlphaShape, o);
      const double v = workspan::volume(b.mesh);
      CHECK(v >= previous * (1.0 - 1e-12));
      previous = v;
      ++compared;
    } catch (const workspan::ComputeError&) {
      // A user alpha whose shape touches itself at an edge is refused (not manifold); the
      // nesting of alpha shapes still holds across the ones that are manifold.
    }
  }
  CHECK(compared >= 2);
  // Every alpha shape lies inside the convex hull (the limit as alpha grows).
  CHECK(previous <= workspan::volume(run(P, BoundaryMethod::Convex).mesh) * (1.0 + 1e-12));
}

TEST_CASE(
    "boundary: on hollow and C-shaped workspaces the alpha methods are far closer to "
    "the true volume than the convex methods",
    "[boundary]") {
  for (const TestShape s : {TestShape::HollowCylinder, TestShape::CShape}) {
    INFO(workspan::shape_name(s));
    const Eigen::MatrixX3d P = workspan::sample_shape(s, 8000, 17);
    const double truth = workspan::shape_volume(s);
    const double e_convex =
        relative_error(workspan::volume(run(P, BoundaryMethod::Convex).mesh), truth);
    const double e_slices =
        relative_error(workspan::volume(run(P, BoundaryMethod::Slices).mesh), truth);
    const double e_shape =
        relative_error(workspan::volume(run(P, BoundaryMethod::AlphaShape).mesh), truth);
    const double e_wrap =
        relative_error(workspan::volume(run(P, BoundaryMethod::AlphaWrap).mesh), truth);
    INFO("errors: convex " << e_convex << " slices " << e_slices << " alpha-shape " << e_shape
                           << " alpha-wrap " << e_wrap);
    // Measured (seed 17, 8000 samples): convex hull +53 % (hollow) / +58 % (C), slices
    // +50 % / +53 %; alpha shape -9 % / -9 %, alpha wrap -6 % / -5 %.
    CHECK(e_convex > 0.4);
    CHECK(e_slices > 0.4);
    CHECK(e_shape < 0.12);
    CHECK(e_wrap < 0.08);
  }
}

TEST_CASE("boundary: bad samples are rejected with one clear message", "[boundary]") {
  const auto rejects = [](const Eigen::MatrixX3d& P, const std::string& part,
                          BoundaryMethod m = BoundaryMethod::Convex) {
    INFO(part);
    try {
      run(P, m);
      FAIL("no error");
    } catch (const workspan::InputError& e) {
      CHECK_THAT(e.what(), Catch::Matchers::Contains(part));
      CHECK(std::string(e.what()).find('\n') == std::string::npos);
    }
  };
  rejects(Eigen::MatrixX3d::Random(3, 3), "at least 4 samples");
  Eigen::MatrixX3d nan = Eigen::MatrixX3d::Random(10, 3);
  nan(4, 1) = std::numeric_limits<double>::quiet_NaN();
  rejects(nan, "sample 4");
  nan(4, 1) = std::numeric_limits<double>::infinity();
  rejects(nan, "non-finite");
  Eigen::MatrixX3d flat = Eigen::MatrixX3d::Random(50, 3);
  flat.col(2).setConstant(0.25);
  rejects(flat, "z = 0.25");
  Eigen::MatrixX3d plane = Eigen::MatrixX3d::Random(50, 3);
  plane.col(2) = plane.col(0) + plane.col(1);  // tilted plane: no constant coordinate
  for (const BoundaryMethod m : {BoundaryMethod::Convex, BoundaryMethod::Slices,
                                 BoundaryMethod::AlphaShape, BoundaryMethod::AlphaWrap}) {
    rejects(plane, "coplanar", m);
  }
  Eigen::MatrixX3d line(20, 3);
  for (int i = 0; i < 20; ++i) line.row(i) << i, 2.0 * i, -0.5 * i;
  rejects(line, "collinear");
  // A cloud 1e-150 or 1e150 m across: its volumes under- or overflow (the alpha shape said
  // "alpha -nan m^2", the hulls "oriented inward").
  for (const double scale : {1e-150, 1e150}) {
    for (const BoundaryMethod m :
         {BoundaryMethod::Convex, BoundaryMethod::AlphaShape, BoundaryMethod::AlphaWrap}) {
      rejects(Eigen::MatrixX3d::Random(50, 3) * scale, "give the coordinates in metres", m);
    }
  }
}

TEST_CASE("boundary: an alpha too small to hold the shape together is an error", "[boundary]") {
  const Eigen::MatrixX3d P = workspan::sample_shape(TestShape::Sphere, 2000, 8);
  BoundaryOptions o;
  o.alpha = 1e-10;  // m^2: far below the sample spacing
  CHECK_THROWS_AS(run(P, BoundaryMethod::AlphaShape, o), workspan::ComputeError);
  o.alpha = -1.0;
  CHECK_THROWS_AS(run(P, BoundaryMethod::AlphaShape, o), workspan::InputError);
  BoundaryOptions w;
  w.wrap_alpha = 1e-7;  // metres: the wrap would need billions of cells
  CHECK_THROWS_AS(run(P, BoundaryMethod::AlphaWrap, w), workspan::InputError);
  BoundaryOptions h;
  h.slice_thickness = 1e-9;
  CHECK_THROWS_AS(run(P, BoundaryMethod::Slices, h), workspan::InputError);
}

TEST_CASE("boundary: method names round-trip", "[boundary]") {
  for (const BoundaryMethod m : {BoundaryMethod::Slices, BoundaryMethod::Convex,
                                 BoundaryMethod::AlphaShape, BoundaryMethod::AlphaWrap}) {
    CHECK(workspan::parse_boundary_method(workspan::method_name(m)) == m);
  }
  CHECK_THROWS_AS(workspan::parse_boundary_method("hull"), workspan::InputError);
}

TEST_CASE("boundary: the CGAL hull of repeated points (CGAL issue #6543) equals Qhull's",
          "[boundary][hardening]") {
  // 4 points each given twice once corrupted the heap inside convex_hull_3; half the samples
  // repeated once crashed it; the shipped container demo read past the vertex array.
  Eigen::MatrixX3d tetra(8, 3);
  tetra << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  const Eigen::MatrixX3d S = workspan::sample_shape(TestShape::Sphere, 500, 2);
  Eigen::MatrixX3d half(750, 3);
  half << S, S.topRows(250);
  for (const Eigen::MatrixX3d& P : {tetra, half}) {
    BoundaryOptions cgal;
    cgal.hull = workspan::HullEngine::Cgal;
    const Boundary c = run(P, BoundaryMethod::Convex, cgal);
    const Boundary q = run(P, BoundaryMethod::Convex);
    CHECK(workspan::check_mesh(c.mesh).ok());
    CHECK(c.mesh.F.maxCoeff() < c.mesh.V.rows());
    CHECK(workspan::volume(c.mesh) == Approx(workspan::volume(q.mesh)).epsilon(1e-12));
  }
  CHECK(workspan::volume(run(tetra, BoundaryMethod::Convex).mesh) == Approx(1.0 / 6.0));
  // Fewer than 4 distinct points: a clear error, not a crash.
  Eigen::MatrixX3d three(6, 3);
  three << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0;
  BoundaryOptions cgal;
  cgal.hull = workspan::HullEngine::Cgal;
  CHECK_THROWS_AS(run(three, BoundaryMethod::Convex, cgal), workspan::InputError);
}

TEST_CASE("boundary: the default alpha shape doubles alpha until it is one piece", "[boundary]") {
  // A short recording of the container, 20 s at 200 Hz: at 8x CGAL's optimal alpha for one
  // solid component the regularized shape still has 2 pieces, which the default used to refuse.
  workspan::demo::SimulationOptions s;
  s.scenario = "container";
  s.seed = 1;
  s.duration = 20.0;
  s.rate = 200.0;
  const Eigen::MatrixX3d P = workspan::demo::simulate(s).positions;
  const Boundary b = run(P, BoundaryMethod::AlphaShape);
  CHECK(workspan::check_mesh(b.mesh).ok());
  CHECK(workspan::volume(b.mesh) > 0.0);
  CHECK_THAT(b.notes, Catch::Matchers::Contains("pieces, doubled"));
  // A given alpha is the user's: the same split is an error naming a way out.
  BoundaryOptions o;
  o.alpha = 8.0 * b.optimal_alpha;
  try {
    (void)run(P, BoundaryMethod::AlphaShape, o);
    FAIL("no error");
  } catch (const workspan::ComputeError& e) {
    CHECK_THAT(e.what(), Catch::Matchers::Contains("pieces; use a larger boundary.alpha"));
  }
}

TEST_CASE("boundary: the alpha shape's mesh does not depend on the heap", "[boundary]") {
  // CGAL's facets come in the order of its cells in memory; the output is numbered from the
  // coordinates instead, so the same samples give the same mesh whatever was allocated before
  // (issue 14: two `map --boundary alpha-shape` runs once wrote differently ordered files).
  const Eigen::MatrixX3d P = workspan::sample_shape(TestShape::CShape, 3000, 4);
  const Boundary first = run(P, BoundaryMethod::AlphaShape);
  std::vector<std::vector<char>> clutter;  // move the heap about between the two runs
  for (int k = 1; k <= 200; ++k) clutter.emplace_back(std::size_t(k * 37 % 1000 + 1), 'x');
  for (std::size_t k = 0; k < clutter.size(); k += 2)
    clutter[k].clear(), clutter[k].shrink_to_fit();
  const Boundary second = run(P, BoundaryMethod::AlphaShape);
  CHECK(first.mesh.V == second.mesh.V);
  CHECK(first.mesh.F == second.mesh.F);
  // Vertices in lexicographic order, each face starting at its smallest index.
  for (Eigen::Index i = 1; i < first.mesh.V.rows(); ++i) {
    const Eigen::RowVector3d a = first.mesh.V.row(i - 1), b = first.mesh.V.row(i);
    CHECK(std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3));
  }
  for (Eigen::Index f = 0; f < first.mesh.F.rows(); ++f)
    CHECK(first.mesh.F(f, 0) == first.mesh.F.row(f).minCoeff());
  CHECK(workspan::check_mesh(first.mesh).ok());
}
