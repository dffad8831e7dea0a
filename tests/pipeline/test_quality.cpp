// SPDX-License-Identifier: GPL-3.0-or-later
// measure_map (pipeline/quality.h) on maps whose answers are known: the identity, a uniform
// scaling, a mirror and a spline pushed through itself, between boxes and icospheres.
#include <catch2/catch.hpp>

#include <Eigen/LU>
#include <cmath>
#include <nlohmann/json.hpp>
#include <regex>

#include "common/error.h"
#include "common/threads.h"
#include "mapping/mapping.h"
#include "mesh/exact/measures.h"
#include "mesh/primitives.h"
#include "pipeline/quality.h"
#include "support/support.h"
#include "support/voxel_shapes.h"

using namespace workspan;
using Catch::Matchers::Contains;

namespace {

const Eigen::Vector3d kHalf(0.15, 0.10, 0.075);  // half extents of the test box (metres)

TriangleMesh test_box(double s = 1.0) {
  return box_mesh(-s * kHalf, s * kHalf);
}

/// An affine map x -> c + B (x - c) as a spline with no kernel centres (normalisation centre c,
/// scale 1: the affine part acts on x - c).
Mapping affine_map(const Eigen::Matrix3d& B, const Eigen::Vector3d& c = Eigen::Vector3d::Zero()) {
  SplineParts p;
  p.centre = c;
  p.scale = 1.0;
  p.affine.row(0) = c.transpose();
  p.affine.bottomRows<3>() = B.transpose();  // g = b0 + affine.bottomRows(3)^T (x - c)
  return Mapping(ThinPlateSpline(p));
}

/// A Lissajous trajectory filling `half` (half extents about the origin) to 90 %, in time order.
Eigen::MatrixX3d trajectory(const Eigen::Vector3d& half, int n = 4000) {
  Eigen::MatrixX3d X(n, 3);
  for (int k = 0; k < n; ++k) {
    const double t = 0.01 * k;
    X.row(k) << 0.9 * half.x() * std::sin(1.0 * t), 0.9 * half.y() * std::sin(1.3 * t + 0.4),
        0.9 * half.z() * std::sin(0.7 * t + 1.1);
  }
  return X;
}

/// The same inside a sphere of radius r: every point within 0.9 r of the centre.
Eigen::MatrixX3d sphere_trajectory(double r, int n = 4000) {
  const double a = 0.9 * r / std::sqrt(3.0);
  return trajectory(Eigen::Vector3d::Constant(a / 0.9), n);
}

double det_at(const Mapping& g, const Eigen::Vector3d& x) {
  return g.jacobian(x).determinant();
}

/// A spline that keeps the 8 corners of the cube [-a, a]^3 and sends its centre to `centre`.
Mapping corner_spline(double a, const Eigen::Vector3d& centre) {
  Eigen::MatrixX3d source(9, 3);
  for (int k = 0; k < 8; ++k) source.row(k) << (k & 1 ? a : -a), (k & 2 ? a : -a), (k & 4 ? a : -a);
  source.row(8).setZero();
  Eigen::MatrixX3d target = source;
  target.row(8) = centre.transpose();
  return Mapping(fit_tps(source, target));
}

}  // namespace

TEST_CASE("quality: the identity of a boundary onto itself folds nowhere and covers it exactly",
          "[pipeline][quality]") {
  const Mapping id = affine_map(Eigen::Matrix3d::Identity());
  struct Case {
    const char* name;
    TriangleMesh mesh;
    Eigen::MatrixX3d samples;
  };
  for (const Case& c : {Case{"box", test_box(), trajectory(kHalf)},
                        Case{"icosphere", icosphere_mesh(0.1, 3), sphere_trajectory(0.1)}}) {
    INFO(c.name);
    const MapQuality q = measure_map(id, c.mesh, c.mesh, c.samples);
    CHECK(q.samples.points == c.samples.rows());
    CHECK(q.samples.folded == 0);
    CHECK(q.grid.folded == 0);
    CHECK(q.grid.points > 0);
    CHECK(q.samples.worst_det == Approx(1.0).epsilon(1e-12));
    CHECK(q.grid.min_det_rel == Approx(1.0).epsilon(1e-12));
    CHECK(q.grid.p1_det_rel == Approx(1.0).epsilon(1e-12));
    CHECK(q.grid.anisotropy_max == Approx(1.0).epsilon(1e-9));
    CHECK(q.volume_change == Approx(1.0).epsilon(1e-12));
    CHECK(q.volume_ratio == Approx(1.0).epsilon(1e-12));
    CHECK(q.hausdorff < 1e-12);
    CHECK(q.reach == 1.0);
    CHECK(q.samples_inside == 1.0);
    CHECK(q.boundary_inside == 1.0);
    CHECK(q.max_outside == 0.0);
    CHECK(q.smoothness_p999 < 1e-15);
    CHECK(std::isnan(q.max_residual));  // no landmarks
    CHECK(q.eval_p50_us > 0.0);
    CHECK(q.eval_p99_us >= q.eval_p50_us);
    CHECK(q.eval_p50_in_order_us > 0.0);
    CHECK(q.eval_p99_in_order_us >= q.eval_p50_in_order_us);
    CHECK_FALSE(folds(q));
    CHECK_THAT(fold_message(q), Contains("folds nowhere"));
  }
}

TEST_CASE("quality: a uniform scaling by 0.5 has det_rel 1 onto the half-size box",
          "[pipeline][quality]") {
  const Mapping half = affine_map(0.5 * Eigen::Matrix3d::Identity());
  const MapQuality q = measure_map(half, test_box(), test_box(0.5), trajectory(kHalf));
  CHECK(q.volume_change == Approx(0.125).epsilon(1e-12));
  CHECK(q.samples.min_det_rel == Approx(1.0).epsilon(1e-12));
  CHECK(q.grid.min_det_rel == Approx(1.0).epsilon(1e-12));
  CHECK(q.grid.p1_det_rel == Approx(1.0).epsilon(1e-12));
  CHECK(q.volume_ratio == Approx(1.0).epsilon(1e-12));
  CHECK(q.hausdorff < 1e-12);
  CHECK(q.reach == 1.0);
  CHECK(q.grid.folded == 0);
}

TEST_CASE("quality: a uniform scaling by 0.5 onto the same box reaches 1/8 of it, 1/2 gap away",
          "[pipeline][quality]") {
  const Mapping half = affine_map(0.5 * Eigen::Matrix3d::Identity());
  const MapQuality q = measure_map(half, test_box(), test_box(), trajectory(kHalf));
  CHECK(q.samples.worst_det == Approx(0.125).epsilon(1e-12));
  CHECK(q.grid.min_det_rel == Approx(0.125).epsilon(1e-12));
  CHECK(q.volume_ratio == Approx(0.125).epsilon(1e-12));
  // Grid centres at (i + 0.5) / 40 of each side: exactly cells 10..29 of 40 per axis fall in
  // the middle half.
  CHECK(q.reach == Approx(0.125).epsilon(1e-12));
  // Farthest pair: an outer corner and the inner corner beside it.
  CHECK(q.hausdorff == Approx(0.5 * kHalf.norm()).epsilon(1e-12));
  CHECK(q.samples_inside == 1.0);
  CHECK(q.boundary_inside == 1.0);
  CHECK(q.max_outside == 0.0);
  CHECK(q.smoothness_p999 < 1e-15);
}

TEST_CASE("quality: a uniform scaling by 0.5 of an icosphere onto itself: reach 1/8, gap r/2",
          "[pipeline][quality]") {
  const double r = 0.1;
  const Eigen::Vector3d c(0.3, -0.2, 0.1);
  const TriangleMesh sphere = icosphere_mesh(r, 3, c);
  const Eigen::MatrixX3d X = sphere_trajectory(r).rowwise() + c.transpose();
  const MapQuality q =
      measure_map(affine_map(0.5 * Eigen::Matrix3d::Identity(), c), sphere, sphere, X);
  CHECK(q.grid.min_det_rel == Approx(0.125).epsilon(1e-12));
  CHECK(q.volume_ratio == Approx(0.125).epsilon(1e-12));
  CHECK(q.reach == Approx(0.125).margin(0.005));  // lattice points in a ball of 10 cells
  // The outer vertices are r / 2 from the inner polytope (which lies within r / 2 of c along
  // every vertex direction), every other point is nearer.
  CHECK(q.hausdorff == Approx(0.5 * r).epsilon(1e-9));
  CHECK(q.mean_distance > 0.4 * r);
  CHECK(q.mean_distance < 0.5 * r);
  CHECK(q.samples_inside == 1.0);
}

TEST_CASE("quality: a mirror folds on every sample and grid point", "[pipeline][quality]") {
  const Mapping mirror = affine_map(Eigen::Vector3d(-1.0, 1.0, 1.0).asDiagonal());
  const MapQuality q = measure_map(mirror, test_box(), test_box(), trajectory(kHalf));
  CHECK(q.samples.folded == q.samples.points);
  CHECK(q.grid.folded == q.grid.points);
  CHECK(q.samples.fraction == 1.0);
  CHECK(q.grid.fraction == 1.0);
  CHECK(q.samples.worst_det < 0.0);
  CHECK(q.grid.worst_det == Approx(-1.0).epsilon(1e-12));
  CHECK(q.volume_ratio == Approx(-1.0).epsilon(1e-12));  // the boundary turned inside out
  CHECK(folds(q));
  const std::string m = fold_message(q);
  CHECK_THAT(m, Contains("100.0 % of the 4000 master samples"));
  CHECK_THAT(m, Contains("det dg/dx = -1"));
}

TEST_CASE("quality: a spline with a landmark pushed through a corner folds where it says",
          "[pipeline][quality]") {
  // The 8 corners of a 0.2 m cube stay put; its centre is sent past the corner (1, 1, 1).
  const double a = 0.1;
  const Mapping g = corner_spline(a, Eigen::Vector3d::Constant(1.5 * a));
  const TriangleMesh cube = box_mesh(Eigen::Vector3d::Constant(-a), Eigen::Vector3d::Constant(a));
  const MapQuality q = measure_map(g, cube, cube, sphere_trajectory(a));

  CHECK(q.max_residual < 1e-12);
  REQUIRE(q.grid.folded > 0);
  CHECK(q.grid.worst_det <= 0.0);
  CHECK(det_at(g, q.grid.worst_point) == Approx(q.grid.worst_det).epsilon(1e-9));
  REQUIRE(folds(q));

  // The point fold_message names (coordinates rounded to 0.1 mm) folds too.
  const std::string m = fold_message(q);
  INFO(m);
  std::smatch match;
  const std::string number = R"((-?[0-9]+\.[0-9]+))";
  REQUIRE(std::regex_search(m, match,
                            std::regex("worst at [a-z ]+\\(" + number + ", " + number + ", " +
                                       number + "\\) m with det dg/dx = ([-0-9.e+]+)")));
  const Eigen::Vector3d named(std::stod(match[1]), std::stod(match[2]), std::stod(match[3]));
  CHECK(det_at(g, named) <= 0.0);
  CHECK(std::stod(match[4]) <= 0.0);
  CHECK_THAT(m, Contains("spline.lambda"));

  // The Hausdorff distance is hausdorff_distance's, on a folded (self-intersecting) image too.
  const TriangleMesh ball = icosphere_mesh(a, 2);
  const TriangleMesh image{g.evaluate(ball.V), ball.F};
  const MapQuality b = measure_map(g, ball, cube, sphere_trajectory(a));
  CHECK(b.hausdorff > 0.01);
  CHECK(b.hausdorff == Approx(hausdorff_distance(image, cube)).epsilon(1e-12));
  QualityOptions few;
  few.surface_samples = 500;
  CHECK(measure_map(g, ball, cube, sphere_trajectory(a), few).hausdorff ==
        Approx(hausdorff_distance(image, cube, 500)).epsilon(1e-12));
  // Given the image it already has (build_map's), measure_map measures the same.
  const MapQuality given = measure_map(g, ball, cube, sphere_trajectory(a), {}, &image.V);
  CHECK(given.hausdorff == b.hausdorff);
  CHECK(given.volume_ratio == b.volume_ratio);
  CHECK(given.boundary_inside == b.boundary_inside);
  CHECK(given.reach == b.reach);
}

TEST_CASE("quality: the grid has at least 40^3 cells and counts only points inside the master",
          "[pipeline][quality]") {
  const Mapping id = affine_map(Eigen::Matrix3d::Identity());
  SECTION("icosphere") {
    const double r = 0.1;
    const TriangleMesh sphere = icosphere_mesh(r, 3);
    const Eigen::MatrixX3d G = grid_inside(sphere, 40);
    const std::vector<bool> in = inside(sphere, G);
    CHECK(std::count(in.begin(), in.end(), true) == G.rows());
    // ... and no other centre is: the column rays agree with CGAL's inside test.
    Eigen::MatrixX3d all(40 * 40 * 40, 3);
    const Eigen::RowVector3d lo = sphere.V.colwise().minCoeff(), hi = sphere.V.colwise().maxCoeff();
    for (int c = 0; c < all.rows(); ++c)
      all.row(c) = lo + (Eigen::RowVector3d(c % 40, c / 40 % 40, c / 1600) +
                         Eigen::RowVector3d::Constant(0.5))
                                .cwiseProduct(hi - lo) /
                            40.0;
    const std::vector<bool> all_in = inside(sphere, all);
    CHECK(std::count(all_in.begin(), all_in.end(), true) == G.rows());
    CHECK(G.rowwise().norm().maxCoeff() <= r);
    // About the ball's share of its box, pi / 6, less the icosphere's missing caps.
    CHECK(double(G.rows()) / (40.0 * 40 * 40) == Approx(M_PI / 6).margin(0.02));
    const MapQuality q = measure_map(id, sphere, sphere, sphere_trajectory(r));
    CHECK(q.grid_cells == 40 * 40 * 40);
    CHECK(q.grid.points == G.rows());
  }
  SECTION("octahedron: columns through its vertices and edges count as CGAL's inside test does") {
    // With 41 cells per axis the middle column runs along the z axis, through the two apexes,
    // and the middle rows lie in the planes of edges: the tie rule decides those crossings.
    const double r = 0.1;
    const TriangleMesh oct = octahedron_sphere_mesh(r, 0);  // |x| + |y| + |z| <= r
    REQUIRE(check_mesh(oct).ok());
    const int n = 41;
    const Eigen::MatrixX3d G = grid_inside(oct, n);
    CHECK(double(G.rows()) / (n * n * n) == Approx(1.0 / 6).margin(0.01));
    Eigen::MatrixX3d all(n * n * n, 3);
    for (int c = 0; c < all.rows(); ++c)
      all.row(c) =
          Eigen::RowVector3d(-r, -r, -r) +
          (Eigen::RowVector3d(c % n, c / n % n, c / (n * n)) + Eigen::RowVector3d::Constant(0.5)) *
              (2 * r / n);
    const std::vector<bool> all_in = inside(oct, all);
    CHECK(std::count(all_in.begin(), all_in.end(), true) == G.rows());
    CHECK((G.cwiseAbs().rowwise().sum().array() <= r).all());
  }
  SECTION("c-shape: no grid point in the hollow") {
    const double voxel = 0.02;
    const TriangleMesh c = test::c_shape(voxel);
    const Eigen::MatrixX3d G = grid_inside(c, 48);
    REQUIRE(G.rows() > 0);
    for (Eigen::Index i = 0; i < G.rows(); ++i) {
      // Filled voxels: the wall i = 0 and the arms k = 0 and k = 5, j in {0, 1}.
      const Eigen::Vector3d v = G.row(i).transpose() / voxel;
      CHECK((v.x() <= 1.0 || v.z() <= 1.0 || v.z() >= 5.0));
    }
    QualityOptions coarse;
    coarse.grid = 48;
    const MapQuality q = measure_map(id, c, c, G, coarse);
    CHECK(q.grid_cells == 48 * 48 * 48);
    CHECK(q.grid.points == G.rows());
  }
  SECTION("a grid below 40 cells per axis is refused") {
    QualityOptions o;
    o.grid = 39;
    CHECK_THROWS_AS(measure_map(id, test_box(), test_box(), trajectory(kHalf), o), InputError);
    CHECK_THROWS_WITH(measure_map(id, test_box(), test_box(), trajectory(kHalf), o),
                      Contains("grid = 39") && Contains("40"));
  }
}

TEST_CASE("quality: a non-finite det counts as folded", "[pipeline][quality]") {
  // A spline whose affine part is NaN: every det is NaN.
  const Mapping nan_map = affine_map(Eigen::Matrix3d::Constant(std::nan("")));
  const MapQuality q = measure_map(nan_map, test_box(), test_box(), trajectory(kHalf, 100));
  CHECK(q.samples.folded == q.samples.points);
  CHECK(q.grid.folded == q.grid.points);
  CHECK(std::isinf(q.hausdorff));
  CHECK(q.samples_inside == 0.0);
  CHECK(folds(q));
  const nlohmann::json j = nlohmann::json::parse(map_quality_json(q));
  CHECK(j["grid"]["worst_det"].is_null());
  CHECK(j["hausdorff_m"].is_null());
}

TEST_CASE("quality: the JSON has every field, units in the names, NaN as null",
          "[pipeline][quality]") {
  const Mapping id = affine_map(Eigen::Matrix3d::Identity());
  const MapQuality q = measure_map(id, test_box(), test_box(), trajectory(kHalf));
  const nlohmann::json j = nlohmann::json::parse(map_quality_json(q));
  for (const char* key :
       {"samples", "grid", "grid_cells", "volume_change", "max_residual_m", "samples_inside",
        "max_outside_m", "boundary_inside", "volume_ratio", "hausdorff_m", "reach",
        "smoothness_p999", "smoothness_p999_per_s", "smoothness_skipped_steps", "eval_p50_us",
        "eval_p99_us", "eval_p50_in_order_us", "eval_p99_in_order_us", "seconds"}) {
    INFO(key);
    CHECK(j.contains(key));
  }
  for (const char* key :
       {"points", "folded", "fraction", "worst_point_m", "worst_det", "min_det_rel", "p1_det_rel",
        "anisotropy_p50", "anisotropy_p99", "anisotropy_max"}) {
    INFO(key);
    CHECK(j["samples"].contains(key));
    CHECK(j["grid"].contains(key));
  }
  CHECK(j["max_residual_m"].is_null());  // no landmarks
  CHECK(j["grid"]["points"].get<Eigen::Index>() == q.grid.points);
  CHECK(j["reach"].get<double>() == 1.0);
}

TEST_CASE("quality: without master samples the grid still measures folds, sample fields are null",
          "[pipeline][quality]") {
  const Mapping mirror = affine_map(Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal());
  const MapQuality q = measure_map(mirror, test_box(), test_box(), Eigen::MatrixX3d(0, 3));
  CHECK(q.samples.points == 0);
  CHECK(std::isnan(q.samples.fraction));
  CHECK(std::isnan(q.samples_inside));
  CHECK(std::isnan(q.smoothness_p999));
  CHECK(q.grid.fraction == 1.0);
  const std::string m = fold_message(q);
  CHECK_THAT(m, Contains("none of the 0 master samples"));
  CHECK_THAT(m, Contains("worst at grid point ("));
  const nlohmann::json j = nlohmann::json::parse(map_quality_json(q));
  CHECK(j["samples"]["fraction"].is_null());
  CHECK(j["samples_inside"].is_null());
  CHECK(j["eval_p50_us"].is_null());
  CHECK(j["eval_p99_in_order_us"].is_null());
}

TEST_CASE("quality: the smoothness leaves out jumps (kept spikes), counts them, and nothing else",
          "[pipeline][quality]") {
  // The spline of the folding test above: its Jacobian changes along the trajectory.
  const double a = 0.1;
  const Mapping g = corner_spline(a, Eigen::Vector3d(0.3 * a, 0.2 * a, 0.1 * a));
  const TriangleMesh cube = box_mesh(Eigen::Vector3d::Constant(-a), Eigen::Vector3d::Constant(a));
  const Eigen::MatrixX3d clean = sphere_trajectory(a);
  const MapQuality q = measure_map(g, cube, cube, clean);
  CHECK(q.smoothness_skipped == 0);  // no step of a smooth recording is a jump
  REQUIRE(q.smoothness_p999 > 0.0);
  // Three samples replaced by spikes far from their neighbours: 6 jumps, left out.
  Eigen::MatrixX3d spiky = clean;
  for (Eigen::Index k : {500, 1700, 3100}) spiky.row(k) = Eigen::RowVector3d(-0.9 * a, 0.9 * a, 0);
  const MapQuality s = measure_map(g, cube, cube, spiky);
  CHECK(s.smoothness_skipped == 6);
  CHECK(s.smoothness_p999 == Approx(q.smoothness_p999).epsilon(0.05));
  // Counted as jumps, they would dominate the percentile: with a factor that admits them the
  // smoothness is that of the spikes.
  QualityOptions admit;
  admit.jump_factor = 1e6;
  const MapQuality w = measure_map(g, cube, cube, spiky, admit);
  CHECK(w.smoothness_skipped == 0);
  CHECK(w.smoothness_p999 > 2.0 * q.smoothness_p999);
  QualityOptions bad;
  bad.jump_factor = 1.0;
  CHECK_THROWS_AS(measure_map(g, cube, cube, spiky, bad), InputError);
}

TEST_CASE("quality: grid_inside through a prepared query is the mesh version's",
          "[pipeline][quality]") {
  for (const TriangleMesh& m : {test::c_shape(0.02), icosphere_mesh(0.1, 2), test_box()}) {
    const MeshQuery query(m);
    for (const int n : {40, 41}) {
      const Eigen::MatrixX3d G = grid_inside(m, n);
      CHECK(test::same_bits(grid_inside(query, n), G));
    }
  }
  const MeshQuery open(test_box(), MeshQueryOptions{false, "the box"});
  CHECK_THROWS_AS(grid_inside(open, 40), InputError);
}

TEST_CASE("quality: g at the samples handed in (trajectory_smoothness's) measures as evaluated",
          "[pipeline][quality]") {
  const double a = 0.1;
  const Mapping g = corner_spline(a, Eigen::Vector3d(0.3 * a, 0.2 * a, 0.1 * a));
  const TriangleMesh cube = box_mesh(Eigen::Vector3d::Constant(-a), Eigen::Vector3d::Constant(a));
  const Eigen::MatrixX3d X = sphere_trajectory(a);
  QualityOptions o;
  o.timing_points = 0;  // no timing fields, which differ from run to run
  SampleImage image;
  const double smooth = trajectory_smoothness(g, X, o, &image);
  REQUIRE(image.values.rows() == X.rows());
  REQUIRE(image.jacobians.rows() == X.rows());
  const MapQuality evaluated = measure_map(g, cube, cube, X, o);
  const MapQuality given = measure_map(g, cube, cube, X, o, nullptr, &image);
  CHECK(smooth == evaluated.smoothness_p999);
  auto a_json = nlohmann::json::parse(map_quality_json(evaluated));
  auto b_json = nlohmann::json::parse(map_quality_json(given));
  a_json.erase("seconds");
  b_json.erase("seconds");
  CHECK(a_json.dump() == b_json.dump());
  CHECK(given.samples.worst_det == evaluated.samples.worst_det);
  CHECK(given.max_outside == evaluated.max_outside);
}

TEST_CASE("quality: grid_inside of a fine mesh is the same on 1, 2 and 3 threads",
          "[pipeline][quality]") {
  // 20,480 faces: enough for inside_cells to split its faces over the threads.
  const TriangleMesh sphere = icosphere_mesh(0.1, 5, Eigen::Vector3d(0.003, -0.002, 0.001));
  REQUIRE(sphere.F.rows() > 10000);
  set_thread_count(1);
  const Eigen::MatrixX3d one = grid_inside(sphere, 41);
  set_thread_count(2);
  const Eigen::MatrixX3d two = grid_inside(sphere, 41);
  set_thread_count(3);
  const Eigen::MatrixX3d three = grid_inside(sphere, 41);
  set_thread_count(0);
  REQUIRE(one.rows() > 1000);
  CHECK(test::same_bits(two, one));
  CHECK(test::same_bits(three, one));
}

TEST_CASE(
    "quality: distances to a fine image (searched in Z-order) are each point's searched alone",
    "[pipeline][quality]") {
  // g(master boundary) of 20,480 faces, past the size from which the slave boundary's surface
  // samples search it along a Z-order curve (each from the face the point before found): the
  // Hausdorff and mean distances are those of every sample searched alone, bit for bit.
  const TriangleMesh ball = icosphere_mesh(0.1, 5);
  REQUIRE(ball.F.rows() > 16384);
  const Mapping g = affine_map(Eigen::Vector3d(0.9, 1.1, 0.8).asDiagonal());
  const TriangleMesh slave = icosphere_mesh(0.095, 2, Eigen::Vector3d(0.002, -0.001, 0.003));
  const MapQuality q = measure_map(g, ball, slave, sphere_trajectory(0.08));
  const TriangleMesh image{g.evaluate(ball.V), ball.F};
  const MeshQuery to_image(image), to_slave(slave);
  // One side: the larger of the vertices' and the samples' distances, the mean over the
  // samples (quality.h).
  const auto side = [](const TriangleMesh& from, const MeshQuery& onto, double& mean) {
    const Eigen::MatrixX3d S = surface_samples(from, 20000);
    double largest = 0.0, sum = 0.0;
    for (Eigen::Index i = 0; i < S.rows(); ++i) {
      const double d = std::abs(onto.signed_distance(S.row(i).transpose()));
      largest = std::max(largest, d);
      if (i >= from.V.rows()) sum += d;
    }
    mean = sum / double(S.rows() - from.V.rows());
    return largest;
  };
  double mean_a = 0.0, mean_b = 0.0;
  const double a = side(image, to_slave, mean_a), b = side(slave, to_image, mean_b);
  CHECK(q.hausdorff == std::max(a, b));
  CHECK(q.mean_distance == 0.5 * (mean_a + mean_b));
  CHECK(b > 0.0);
}
