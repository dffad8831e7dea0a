// SPDX-License-Identifier: GPL-3.0-or-later
// Measures on meshes with known answers: volume, area, validity check, inside, closest
// points, Hausdorff distance, volume IoU.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "boundary/iou.h"
#include "common/error.h"
#include "mesh/exact/measures.h"
#include "support/shapes.h"

using workspan::TestShape;
using workspan::TriangleMesh;

namespace {

TriangleMesh translated(TriangleMesh m, const Eigen::RowVector3d& t) {
  m.V.rowwise() += t;
  return m;
}

}  // namespace

TEST_CASE("measures: truth meshes are valid boundaries with the analytic volume", "[boundary]") {
  for (const TestShape s : workspan::test_shapes()) {
    INFO(workspan::shape_name(s));
    const TriangleMesh m = workspan::shape_mesh(s, 256);
    const workspan::MeshCheck c = workspan::check_mesh(m);
    CHECK(c.ok());
    CHECK(c.message == "ok");
    CHECK(c.components == 1);
    // 256 segments a turn: polygonal volume below the circle's by (2 pi / 256)^2 / 6 ~ 1e-4.
    CHECK(workspan::volume(m) == Approx(workspan::shape_volume(s)).epsilon(3e-4));
  }
  const TriangleMesh box = workspan::shape_mesh(TestShape::Box);
  CHECK(workspan::area(box) == Approx(2 * (0.3 * 0.2 + 0.3 * 0.15 + 0.2 * 0.15)));
}

TEST_CASE("measures: check_mesh names holes, flips, inward orientation and pinched vertices",
          "[boundary]") {
  const TriangleMesh box = workspan::shape_mesh(TestShape::Box);

  TriangleMesh hole = box;
  hole.F.conservativeResize(box.F.rows() - 1, 3);
  auto c = workspan::check_mesh(hole);
  CHECK_FALSE(c.closed);
  CHECK_THAT(c.message, Catch::Matchers::Contains("not closed"));

  TriangleMesh flipped = box;
  std::swap(flipped.F(0, 1), flipped.F(0, 2));
  c = workspan::check_mesh(flipped);
  CHECK(c.closed);
  CHECK_FALSE(c.oriented);

  TriangleMesh inward = box;
  inward.F.col(1).swap(inward.F.col(2));
  c = workspan::check_mesh(inward);
  CHECK(c.oriented);
  CHECK_FALSE(c.outward);

  // Two boxes touching at one corner: closed edges but a vertex joining two fans.
  TriangleMesh pinched;
  const TriangleMesh other = translated(box, Eigen::RowVector3d(0.3, 0.2, 0.15));
  pinched.V.resize(box.V.rows() * 2 - 1, 3);
  pinched.V.topRows(box.V.rows()) = box.V;
  // Reuse the shared corner (+x,+y,+z of the first box = -x,-y,-z of the second).
  Eigen::Index shared_first = 0, shared_second = 0;
  for (Eigen::Index i = 0; i < box.V.rows(); ++i) {
    if ((box.V.row(i) - Eigen::RowVector3d(0.15, 0.1, 0.075)).norm() < 1e-12) shared_first = i;
    if ((other.V.row(i) - Eigen::RowVector3d(0.15, 0.1, 0.075)).norm() < 1e-12) shared_second = i;
  }
  Eigen::VectorXi remap(other.V.rows());
  Eigen::Index next = box.V.rows();
  for (Eigen::Index i = 0; i < other.V.rows(); ++i) {
    if (i == shared_second) {
      remap(i) = static_cast<int>(shared_first);
    } else {
      pinched.V.row(next) = other.V.row(i);
      remap(i) = static_cast<int>(next++);
    }
  }
  pinched.F.resize(box.F.rows() * 2, 3);
  pinched.F.topRows(box.F.rows()) = box.F;
  for (Eigen::Index f = 0; f < other.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) pinched.F(box.F.rows() + f, k) = remap(other.F(f, k));
  }
  c = workspan::check_mesh(pinched);
  CHECK(c.closed);
  CHECK_FALSE(c.manifold);
  CHECK_THROWS_AS(workspan::require_closed(pinched, "test mesh"), workspan::InputError);
  CHECK_NOTHROW(workspan::require_closed(box, "box"));
}

TEST_CASE("measures: inside agrees with the analytic shape away from the surface", "[boundary]") {
  for (const TestShape s : {TestShape::Sphere, TestShape::CShape}) {
    INFO(workspan::shape_name(s));
    const TriangleMesh m = workspan::shape_mesh(s, 128);
    Eigen::MatrixX3d P = Eigen::MatrixX3d::Random(3000, 3) * 0.14;
    const std::vector<bool> truth = workspan::shape_contains(s, P);
    const std::vector<bool> in = workspan::inside(m, P);
    const Eigen::MatrixX3d C = workspan::closest_points(m, P);
    int disagreements = 0, far_disagreements = 0;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      if (in[i] != truth[i]) {
        ++disagreements;
        // Only points within the polygonal approximation's gap (< 0.12 (2 pi/128)^2/8 m) may
        // differ.
        if ((C.row(i) - P.row(i)).norm() > 1e-4) ++far_disagreements;
      }
    }
    CHECK(far_disagreements == 0);
    CHECK(disagreements <= 3);
  }
}

TEST_CASE("measures: closest points of a sphere lie on it, radially", "[boundary]") {
  const TriangleMesh m = workspan::shape_mesh(TestShape::Sphere, 128);
  Eigen::MatrixX3d P(3, 3);
  P << 0.3, 0, 0, 0, -0.05, 0, 0.1, 0.1, 0.1;
  const Eigen::MatrixX3d C = workspan::closest_points(m, P);
  for (Eigen::Index i = 0; i < 3; ++i) {
    CHECK(C.row(i).norm() == Approx(0.1).epsilon(1e-3));
    CHECK(C.row(i).normalized().dot(P.row(i).normalized()) == Approx(1.0).epsilon(1e-3));
  }
}

TEST_CASE("measures: Hausdorff distance of shifted boxes is the shift, both ways", "[boundary]") {
  const TriangleMesh a = workspan::shape_mesh(TestShape::Box);
  const TriangleMesh b = translated(a, Eigen::RowVector3d(0.01, 0.0, 0.0));
  CHECK(workspan::hausdorff_distance(a, b) == Approx(0.01).epsilon(1e-9));
  CHECK(workspan::hausdorff_distance(a, a) == Approx(0.0).margin(1e-15));
  // Asymmetric pair: a small box inside a big one. h(small, big) is 0.05 m at most, h(big,
  // small) is the corner-to-corner gap; the symmetric distance is the larger one.
  TriangleMesh small = a;
  small.V *= 0.5;
  const double corner_gap = (Eigen::Vector3d(0.15, 0.1, 0.075) * 0.5).norm();
  CHECK(workspan::hausdorff_distance(a, small) == Approx(corner_gap).epsilon(1e-9));
  CHECK(workspan::hausdorff_distance(small, a) == Approx(corner_gap).epsilon(1e-9));
}

TEST_CASE("measures: volume IoU of half-overlapping boxes is 1/3 by corefinement and grid",
          "[boundary]") {
  const TriangleMesh a = workspan::shape_mesh(TestShape::Box);
  const TriangleMesh b = translated(a, Eigen::RowVector3d(0.15, 0.0, 0.0));
  workspan::IouOptions exact;
  exact.method = workspan::IouMethod::Corefine;
  const auto r = workspan::volume_iou(a, b, exact);
  CHECK(r.used == workspan::IouMethod::Corefine);
  CHECK(r.iou == Approx(1.0 / 3.0).epsilon(1e-9));
  workspan::IouOptions grid;
  grid.method = workspan::IouMethod::Grid;
  const auto g = workspan::volume_iou(a, b, grid);
  CHECK(g.used == workspan::IouMethod::Grid);
  CHECK(g.iou == Approx(1.0 / 3.0).epsilon(0.02));
  CHECK(workspan::volume_iou(a, a) == Approx(1.0).epsilon(1e-9));
  const TriangleMesh far = translated(a, Eigen::RowVector3d(1.0, 0.0, 0.0));
  CHECK(workspan::volume_iou(a, far) == Approx(0.0).margin(1e-12));
  // Curved shapes: the grid matches corefinement within its documented error.
  const TriangleMesh c = workspan::shape_mesh(TestShape::CShape, 96);
  const TriangleMesh s =
      translated(workspan::shape_mesh(TestShape::Sphere, 48), Eigen::RowVector3d(0.0, 0.08, 0.0));
  const double exact_cs = workspan::volume_iou(c, s, exact).iou;
  CHECK(workspan::volume_iou(c, s, grid).iou == Approx(exact_cs).epsilon(0.03));
}
