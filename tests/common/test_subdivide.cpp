// SPDX-License-Identifier: GPL-3.0-or-later
// common/subdivide.h: both refinements keep a closed, outward mesh and its volume, and
// refine_by_image leaves no image edge longer than asked.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <map>
#include <utility>

#include "common/subdivide.h"
#include "mesh/primitives.h"

using namespace workspan;

namespace {

// The unit cube [0, 1]^3, 12 outward triangles.
TriangleMesh unit_box() {
  return box_mesh(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), BoxDiagonal::OtherDiagonal);
}

// Every directed edge appears once and its reverse once: closed, manifold, consistently oriented.
bool closed_and_oriented(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int e = 0; e < 3; ++e) ++directed[{m.F(f, e), m.F(f, (e + 1) % 3)}];
  for (const auto& [edge, count] : directed) {
    if (count != 1) return false;
    const auto it = directed.find({edge.second, edge.first});
    if (it == directed.end() || it->second != 1) return false;
  }
  return true;
}

double signed_volume(const TriangleMesh& m) {
  double v = 0.0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

}  // namespace

TEST_CASE("subdivide: refinements keep the mesh closed, oriented and of the same volume",
          "[common]") {
  const TriangleMesh box = unit_box();
  const TriangleMesh uniform = subdivide(box, 0.3);
  CHECK(uniform.F.rows() == 12 * 64);
  CHECK(closed_and_oriented(uniform));
  CHECK(signed_volume(uniform) == Approx(1.0).epsilon(1e-12));

  // A map that stretches x by 10 near x = 1: only the stretched part is refined.
  const auto stretch = [](const Eigen::MatrixX3d& P) {
    Eigen::MatrixX3d Q = P;
    Q.col(0) = 10.0 * P.col(0).array().cube();
    return Q;
  };
  Eigen::MatrixX3d image;
  const TriangleMesh refined = refine_by_image(box, stretch, 0.5, 1000000, image);
  CHECK(closed_and_oriented(refined));
  CHECK(signed_volume(refined) == Approx(1.0).epsilon(1e-12));
  REQUIRE(image.rows() == refined.V.rows());
  CHECK(image.isApprox(stretch(refined.V)));
  double longest = 0.0;
  for (Eigen::Index f = 0; f < refined.F.rows(); ++f)
    for (int e = 0; e < 3; ++e)
      longest = std::max(
          longest, (image.row(refined.F(f, e)) - image.row(refined.F(f, (e + 1) % 3))).norm());
  CHECK(longest <= 0.5);
  // The face cap stops it early, still conforming.
  const TriangleMesh capped = refine_by_image(box, stretch, 0.01, 500, image);
  CHECK(capped.F.rows() <= 500);
  CHECK(closed_and_oriented(capped));
}

TEST_CASE("subdivide: refine_by_image with a chord tolerance follows a bending map", "[common]") {
  // The box centred at the origin, sent onto the sphere of radius 1 about it: every image
  // edge bends. A corner of the box's image is where a coarse mesh's chords cut deepest.
  TriangleMesh box = unit_box();
  box.V.array() -= 0.5;
  const auto to_sphere = [](const Eigen::MatrixX3d& P) {
    Eigen::MatrixX3d Q = P;
    Q.rowwise().normalize();
    return Q;
  };
  // The largest distance from the image of an edge's midpoint to its chord's midpoint.
  const auto worst_chord = [&](const TriangleMesh& m, const Eigen::MatrixX3d& image) {
    double worst = 0.0;
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
      for (int e = 0; e < 3; ++e) {
        const int a = m.F(f, e), b = m.F(f, (e + 1) % 3);
        const Eigen::MatrixX3d mid = 0.5 * (m.V.row(a) + m.V.row(b));
        worst =
            std::max(worst, (to_sphere(mid).row(0) - 0.5 * (image.row(a) + image.row(b))).norm());
      }
    }
    return worst;
  };
  Eigen::MatrixX3d image;
  // Image edges up to 0.3 long: the length test alone leaves chords about 1 % of the radius
  // off the sphere.
  const TriangleMesh by_length = refine_by_image(box, to_sphere, 0.3, 1000000, image);
  CHECK(worst_chord(by_length, image) > 0.005);
  const TriangleMesh bent = refine_by_image(box, to_sphere, 0.3, 1000000, image, 0.001);
  CHECK(closed_and_oriented(bent));
  CHECK(image.isApprox(to_sphere(bent.V)));
  CHECK(worst_chord(bent, image) <= 0.001);
  CHECK(bent.F.rows() > by_length.F.rows());
  // Nothing to bend: an affine map keeps the length test's mesh.
  const auto affine = [](const Eigen::MatrixX3d& P) { return Eigen::MatrixX3d(2.0 * P); };
  Eigen::MatrixX3d flat_image;
  const TriangleMesh flat = refine_by_image(box, affine, 0.3, 1000000, flat_image, 0.001);
  const TriangleMesh flat_by_length = refine_by_image(box, affine, 0.3, 1000000, flat_image);
  CHECK(flat.F.rows() == flat_by_length.F.rows());
}
