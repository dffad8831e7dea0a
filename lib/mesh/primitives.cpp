// SPDX-License-Identifier: GPL-3.0-or-later
#include "mesh/primitives.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <tuple>
#include <utility>
#include <vector>

namespace workspan {
namespace {

constexpr double kPi = std::numbers::pi;

/// Vertices and triangles collected one at a time.
class MeshBuilder {
 public:
  int vertex(double x, double y, double z) {
    V_.emplace_back(x, y, z);
    return static_cast<int>(V_.size()) - 1;
  }
  void tri(int a, int b, int c) { F_.emplace_back(a, b, c); }
  /// a, b, c, d counter-clockwise seen from outside.
  void quad(int a, int b, int c, int d) { tri(a, b, c), tri(a, c, d); }
  TriangleMesh mesh() const {
    TriangleMesh m;
    m.V.resize(static_cast<Eigen::Index>(V_.size()), 3);
    for (std::size_t i = 0; i < V_.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = V_[i];
    m.F.resize(static_cast<Eigen::Index>(F_.size()), 3);
    for (std::size_t i = 0; i < F_.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = F_[i];
    return m;
  }

 private:
  std::vector<Eigen::RowVector3d> V_;
  std::vector<Eigen::RowVector3i> F_;
};

/// Subdivide a polyhedron with unit vertices `subdivisions` times (each triangle into its three
/// corner triangles and the middle one, the new vertices at the edge midpoints pushed onto the
/// unit sphere, numbered in the order the faces first name the edges), then scale by `radius`
/// and move to `centre`. A corner triangle's row starts at its corner, or with
/// `corner_in_place` keeps the corner where the parent has it.
TriangleMesh subdivided_sphere(std::vector<Eigen::Vector3d> V, std::vector<Eigen::Vector3i> F,
                               int subdivisions, bool corner_in_place, double radius,
                               const Eigen::Vector3d& centre) {
  for (int level = 0; level < subdivisions; ++level) {
    std::map<std::pair<int, int>, int> midpoint;
    const auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto found = midpoint.find(key);
      if (found != midpoint.end()) return found->second;
      V.push_back((V[static_cast<std::size_t>(a)] + V[static_cast<std::size_t>(b)]).normalized());
      const int index = static_cast<int>(V.size()) - 1;
      midpoint.emplace(key, index);
      return index;
    };
    std::vector<Eigen::Vector3i> next;
    next.reserve(4 * F.size());
    for (const auto& f : F) {
      const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      next.emplace_back(f[0], ab, ca);
      if (corner_in_place) {
        next.emplace_back(ab, f[1], bc);
        next.emplace_back(ca, bc, f[2]);
      } else {
        next.emplace_back(f[1], bc, ab);
        next.emplace_back(f[2], ca, bc);
      }
      next.emplace_back(ab, bc, ca);
    }
    F = std::move(next);
  }
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) {
    m.V.row(static_cast<Eigen::Index>(i)) = (centre + radius * V[i]).transpose();
  }
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = F[i];
  return m;
}

}  // namespace

TriangleMesh box_mesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, BoxDiagonal diagonal) {
  TriangleMesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    m.V.row(i) << (i & 1 ? hi.x() : lo.x()), (i & 2 ? hi.y() : lo.y()), (i & 4 ? hi.z() : lo.z());
  }
  // The sides z = lo, z = hi, y = lo, y = hi, x = lo, x = hi as quads counter-clockwise seen
  // from outside, each from its lowest-numbered corner.
  constexpr int kSides[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  // A triangle's row starts at its lowest index (a rotation: the orientation stays).
  const auto put = [&m](Eigen::Index row, int a, int b, int c) {
    while (a > b || a > c) std::tie(a, b, c) = std::make_tuple(b, c, a);
    m.F.row(row) << a, b, c;
  };
  m.F.resize(12, 3);
  for (int side = 0; side < 6; ++side) {
    const auto [a, b, c, d] = kSides[side];
    if (diagonal == BoxDiagonal::ThroughLowestCorner) {
      put(2 * side, a, b, c);
      put(2 * side + 1, a, c, d);
    } else {
      put(2 * side, a, b, d);
      put(2 * side + 1, b, c, d);
    }
  }
  return m;
}

TriangleMesh prism_mesh(const Eigen::MatrixX2d& polygon, double height) {
  MeshBuilder b;
  const int n = static_cast<int>(polygon.rows());
  std::vector<int> lo(n), hi(n);
  for (int k = 0; k < n; ++k) {
    lo[k] = b.vertex(polygon(k, 0), polygon(k, 1), -height / 2.0);
    hi[k] = b.vertex(polygon(k, 0), polygon(k, 1), height / 2.0);
  }
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % n;
    b.quad(lo[k], lo[k1], hi[k1], hi[k]);
  }
  for (int k = 1; k + 1 < n; ++k) {
    b.tri(hi[0], hi[k], hi[k + 1]);
    b.tri(lo[0], lo[k + 1], lo[k]);
  }
  return b.mesh();
}

TriangleMesh cylinder_mesh(double radius, double z0, double z1, int segments, int rings,
                           CylinderFaces order) {
  TriangleMesh m;
  const int n = segments * (rings + 1) + 2;
  m.V.resize(n, 3);
  for (int r = 0; r <= rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const double a = 2.0 * kPi * s / segments;
      m.V.row(r * segments + s) << radius * std::cos(a), radius * std::sin(a),
          z0 + (z1 - z0) * r / rings;
    }
  }
  const int bottom = n - 2, top = n - 1;
  m.V.row(bottom) << 0.0, 0.0, z0;
  m.V.row(top) << 0.0, 0.0, z1;
  std::vector<Eigen::Vector3i> f;
  f.reserve(static_cast<std::size_t>(2 * segments * (rings + 1)));
  const auto sides = [&](int r, int s) {
    const int a = r * segments + s, b = r * segments + (s + 1) % segments;
    f.emplace_back(a, b, b + segments);
    f.emplace_back(a, b + segments, a + segments);
  };
  const auto caps = [&](int s) {
    f.emplace_back(bottom, (s + 1) % segments, s);
    f.emplace_back(top, rings * segments + s, rings * segments + (s + 1) % segments);
  };
  if (order == CylinderFaces::SidesThenCaps) {
    for (int r = 0; r < rings; ++r) {
      for (int s = 0; s < segments; ++s) sides(r, s);
    }
    for (int s = 0; s < segments; ++s) caps(s);
  } else {
    for (int s = 0; s < segments; ++s) {
      for (int r = 0; r < rings; ++r) sides(r, s);
      caps(s);
    }
  }
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = f[i];
  return m;
}

TriangleMesh ring_sector_mesh(double inner, double outer, double height, double theta0, double span,
                              int segments) {
  MeshBuilder b;
  const bool full = span >= 2.0 * kPi;
  const int n =
      full ? segments : std::max(2, static_cast<int>(std::ceil(segments * span / (2.0 * kPi))));
  const int count = full ? n : n + 1;
  std::vector<int> ob(count), ot(count), ib(count), it(count);
  const double z0 = -height / 2.0, z1 = height / 2.0;
  for (int k = 0; k < count; ++k) {
    const double a = theta0 + span * k / n;
    const double c = std::cos(a), s = std::sin(a);
    ob[k] = b.vertex(outer * c, outer * s, z0);
    ot[k] = b.vertex(outer * c, outer * s, z1);
    ib[k] = b.vertex(inner * c, inner * s, z0);
    it[k] = b.vertex(inner * c, inner * s, z1);
  }
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % count;
    b.quad(ob[k], ob[k1], ot[k1], ot[k]);  // outer wall
    b.quad(ib[k], it[k], it[k1], ib[k1]);  // inner wall, facing the axis
    b.quad(ot[k], ot[k1], it[k1], it[k]);  // top
    b.quad(ob[k], ib[k], ib[k1], ob[k1]);  // bottom
  }
  if (!full) {
    b.quad(ib[0], ob[0], ot[0], it[0]);
    b.quad(ib[n], it[n], ot[n], ob[n]);
  }
  return b.mesh();
}

TriangleMesh icosphere_mesh(double radius, int subdivisions, const Eigen::Vector3d& centre) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> V = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& v : V) v.normalize();
  std::vector<Eigen::Vector3i> F = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  return subdivided_sphere(std::move(V), std::move(F), subdivisions, false, radius, centre);
}

TriangleMesh octahedron_sphere_mesh(double radius, int subdivisions,
                                    const Eigen::Vector3d& centre) {
  std::vector<Eigen::Vector3d> V = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                    {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  std::vector<Eigen::Vector3i> F = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                    {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return subdivided_sphere(std::move(V), std::move(F), subdivisions, true, radius, centre);
}

TriangleMesh uv_sphere_mesh(double r, int segments) {
  MeshBuilder b;
  const int stacks = std::max(2, segments / 2), slices = std::max(3, segments);
  const int north = b.vertex(0, 0, r);
  std::vector<std::vector<int>> v(stacks + 1, std::vector<int>(slices));
  for (int i = 1; i < stacks; ++i) {
    const double polar = kPi * i / stacks;
    for (int j = 0; j < slices; ++j) {
      const double az = 2.0 * kPi * j / slices;
      v[i][j] = b.vertex(r * std::sin(polar) * std::cos(az), r * std::sin(polar) * std::sin(az),
                         r * std::cos(polar));
    }
  }
  const int south = b.vertex(0, 0, -r);
  for (int j = 0; j < slices; ++j) {
    const int j1 = (j + 1) % slices;
    b.tri(v[1][j], v[1][j1], north);
    b.tri(v[stacks - 1][j], south, v[stacks - 1][j1]);
    for (int i = 1; i + 1 < stacks; ++i) b.quad(v[i + 1][j], v[i + 1][j1], v[i][j1], v[i][j]);
  }
  return b.mesh();
}

}  // namespace workspan
