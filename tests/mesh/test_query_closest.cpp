// SPDX-License-Identifier: GPL-3.0-or-later
// MeshQuery's distances (mesh/query.h) against the nearest face found face by face: the walk
// leaves out the nodes and the faces it can prove farther (a box beyond the best, a face whose
// plane is, less its rounding), so its squared distance must be the smallest of every face's,
// bit for bit, on fine and coarse meshes, ties (a box's edges), slivers and needles, and far
// from the origin.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "mesh/primitives.h"
#include "mesh/query.h"

using namespace workspan;

namespace {

// Every face of `mesh` as a mesh of its own (an open query each): its squared_distance is the
// distance to that one face, as the walk computes it for the face.
std::vector<MeshQuery> one_face_queries(const TriangleMesh& mesh) {
  std::vector<MeshQuery> q;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    TriangleMesh one;
    one.V.resize(3, 3);
    for (int k = 0; k < 3; ++k) one.V.row(k) = mesh.V.row(mesh.F(f, k));
    one.F.resize(1, 3);
    one.F << 0, 1, 2;
    q.emplace_back(one, MeshQueryOptions{false, "face"});
  }
  return q;
}

// A box moved far from the origin, where the roundings of coordinates are large.
TriangleMesh shifted_box(const Eigen::Vector3d& shift) {
  TriangleMesh m = box_mesh(Eigen::Vector3d(-0.1, -0.05, -0.02), Eigen::Vector3d(0.1, 0.05, 0.02));
  m.V.rowwise() += shift.transpose();
  return m;
}

}  // namespace

TEST_CASE("mesh query: a distance is the nearest face's, found face by face, bit for bit",
          "[mesh][query]") {
  struct Case {
    std::string name;
    TriangleMesh mesh;
  };
  std::vector<Case> cases = {
      {"icosphere", icosphere_mesh(0.12, 3)},
      {"ring sector", ring_sector_mesh(0.05, 0.2, 0.1, 0.3, 4.5, 24)},
      {"box (ties on its edges)",
       box_mesh(Eigen::Vector3d(-0.1, -0.1, -0.1), Eigen::Vector3d(0.05, 0.2, 0.3))},
      {"box far from the origin", shifted_box(Eigen::Vector3d(1e4, -3e3, 2e3))},
      {"icosphere far from the origin", icosphere_mesh(0.05, 2, Eigen::Vector3d(-5e2, 7e2, 1e3))}};
  // Needles: a flat double cone (a lens 2 mm thick, 0.2 m across) whose rim points are
  // spaced by angles from 1e-7 to 0.5 radians, so its faces range from well shaped to a ten
  // millionth as wide as they are long (past the bound of the plane test, which leaves those
  // in), and a rim point a hair out of the plane.
  {
    std::vector<double> steps;
    for (int i = 0; i < 60; ++i)
      steps.push_back(std::pow(10.0, -7.0 + 6.7 * ((i * 37) % 60) / 59.0));
    double total = 0.0;
    for (double s : steps) total += s;
    const int n = int(steps.size());
    TriangleMesh fan;
    fan.V.resize(n + 2, 3);
    fan.V.row(0) << 0.0, 0.0, 1e-3;
    fan.V.row(1) << 0.0, 0.0, -1e-3;
    double a = 0.0;
    for (int i = 0; i < n; ++i) {
      fan.V.row(2 + i) << 0.1 * std::cos(a), 0.1 * std::sin(a), i % 5 == 0 ? 1e-9 : 0.0;
      a += 2.0 * 3.141592653589793 * steps[std::size_t(i)] / total;
    }
    fan.F.resize(2 * n, 3);
    for (int i = 0; i < n; ++i) {
      const int p = 2 + i, q = 2 + (i + 1) % n;
      fan.F.row(2 * i) << 0, p, q;
      fan.F.row(2 * i + 1) << 1, q, p;
    }
    cases.push_back({"lens of needles", fan});
  }
  for (const Case& c : cases) {
    INFO(c.name);
    const MeshQuery query(c.mesh);
    const std::vector<MeshQuery> faces = one_face_queries(c.mesh);
    const Eigen::Vector3d lo = c.mesh.V.colwise().minCoeff(), hi = c.mesh.V.colwise().maxCoeff();
    const Eigen::Vector3d mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    std::uniform_int_distribution<Eigen::Index> any_face(0, c.mesh.F.rows() - 1);
    int differ = 0, hinted_differ = 0, hint = -1;
    for (int k = 0; k < 1500; ++k) {
      Eigen::Vector3d p = mid + half.cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng)));
      if (k % 5 == 1) {  // on a face, an edge or a vertex (ties between faces)
        const Eigen::Index f = any_face(rng);
        const Eigen::Vector3d a = c.mesh.V.row(c.mesh.F(f, 0)), b = c.mesh.V.row(c.mesh.F(f, 1)),
                              d = c.mesh.V.row(c.mesh.F(f, 2));
        p = k % 3 == 0 ? a : (k % 3 == 1 ? Eigen::Vector3d(0.5 * (a + b)) : (a + b + d) / 3.0);
      }
      double nearest = std::numeric_limits<double>::infinity();
      for (const MeshQuery& f : faces) nearest = std::min(nearest, f.squared_distance(p));
      differ += query.squared_distance(p) != nearest;
      hinted_differ += std::abs(query.signed_distance(p, hint)) != std::sqrt(nearest);
    }
    CHECK(differ == 0);
    CHECK(hinted_differ == 0);
  }
}
