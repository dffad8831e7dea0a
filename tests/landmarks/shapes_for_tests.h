// SPDX-License-Identifier: GPL-3.0-or-later
// Closed, outward-oriented meshes generated in code for the landmark tests: icospheres,
// boxes, cylinders and solids made of voxels (a C-shape whose median lies in its hollow).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <vector>

#include "mesh/mesh.h"

namespace workspan::test {

/// Icosphere of `radius` around `centre`, subdivided `levels` times (20 * 4^levels faces).
inline TriangleMesh icosphere(double radius, int levels,
                              const Eigen::Vector3d& centre = Eigen::Vector3d::Zero()) {
  const double p = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0},
                                    {0, -1, p}, {0, 1, p}, {0, -1, -p}, {0, 1, -p},
                                    {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
  for (auto& x : v) x.normalize();
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    const auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[static_cast<std::size_t>(a)] + v[static_cast<std::size_t>(b)]).normalized());
      return mid[key] = static_cast<int>(v.size() - 1);
    };
    std::vector<std::array<int, 3>> g;
    for (const auto& t : f) {
      const int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      g.push_back({t[0], a, c});
      g.push_back({t[1], b, a});
      g.push_back({t[2], c, b});
      g.push_back({a, b, c});
    }
    f = g;
  }
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i)
    m.V.row(static_cast<Eigen::Index>(i)) = (centre + radius * v[i]).transpose();
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i)
    m.F.row(static_cast<Eigen::Index>(i)) << f[i][0], f[i][1], f[i][2];
  return m;
}

/// Closed cylinder around the z axis: `segments` around, `rings` bands along the height,
/// capped by fans around a centre vertex.
inline TriangleMesh cylinder(double radius, double height, int segments = 48, int rings = 8) {
  const double pi = 3.14159265358979323846;
  TriangleMesh m;
  const int n = segments * (rings + 1) + 2;
  m.V.resize(n, 3);
  for (int r = 0; r <= rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const double a = 2.0 * pi * s / segments;
      m.V.row(r * segments + s) << radius * std::cos(a), radius * std::sin(a), height * r / rings;
    }
  }
  const int bottom = n - 2, top = n - 1;
  m.V.row(bottom) << 0, 0, 0;
  m.V.row(top) << 0, 0, height;
  std::vector<Eigen::Vector3i> f;
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const int a = r * segments + s, b = r * segments + (s + 1) % segments;
      f.emplace_back(a, b, b + segments);
      f.emplace_back(a, b + segments, a + segments);
    }
  }
  for (int s = 0; s < segments; ++s) {
    f.emplace_back(bottom, (s + 1) % segments, s);
    f.emplace_back(top, rings * segments + s, rings * segments + (s + 1) % segments);
  }
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = f[i];
  return m;
}

/// The boundary of a union of unit voxels (i, j, k) in [0, n)^3 for which filled(i, j, k),
/// scaled by `voxel` (metres) and shifted by `offset`: each face between a filled and an
/// empty voxel becomes two outward triangles. Closed and manifold as long as no two filled
/// voxels touch only along an edge or at a corner.
inline TriangleMesh voxel_solid(int n, const std::function<bool(int, int, int)>& filled,
                                double voxel = 1.0,
                                const Eigen::Vector3d& offset = Eigen::Vector3d::Zero()) {
  const auto is = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < n && j < n && k < n && filled(i, j, k);
  };
  std::map<std::array<int, 3>, int> index;
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  const auto vertex = [&](std::array<int, 3> c) {
    const auto it = index.find(c);
    if (it != index.end()) return it->second;
    v.push_back(offset + voxel * Eigen::Vector3d(c[0], c[1], c[2]));
    return index[c] = static_cast<int>(v.size() - 1);
  };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        if (!is(i, j, k)) continue;
        for (int axis = 0; axis < 3; ++axis) {
          for (int side = 0; side < 2; ++side) {
            std::array<int, 3> nb = {i, j, k};
            nb[static_cast<std::size_t>(axis)] += side == 0 ? -1 : 1;
            if (is(nb[0], nb[1], nb[2])) continue;
            // The face's four corners, counter-clockwise seen from outside.
            const int u = (axis + 1) % 3, w = (axis + 2) % 3;
            std::array<int, 3> base = {i, j, k};
            base[static_cast<std::size_t>(axis)] += side;
            std::array<std::array<int, 3>, 4> q;
            for (auto& c : q) c = base;
            q[1][static_cast<std::size_t>(u)] += 1;
            q[2][static_cast<std::size_t>(u)] += 1;
            q[2][static_cast<std::size_t>(w)] += 1;
            q[3][static_cast<std::size_t>(w)] += 1;
            int a = vertex(q[0]), b = vertex(q[1]), c = vertex(q[2]), d = vertex(q[3]);
            if (side == 0) std::swap(b, d);
            f.emplace_back(a, b, c);
            f.emplace_back(a, c, d);
          }
        }
      }
    }
  }
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = v[i];
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = f[i];
  return m;
}

/// Axis-aligned box [lo, hi] as voxels 1 x 1 x 1 (12 triangles).
inline TriangleMesh box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh m = voxel_solid(1, [](int, int, int) { return true; });
  m.V = (m.V.array().rowwise() * (hi - lo).transpose().array()).matrix().rowwise() + lo.transpose();
  return m;
}

/// A thick C in the x-z plane, extruded along y: a 6 x 6 ring of voxels, 1 voxel thick,
/// open on the +x side, 2 voxels deep. Its hollow holds the per-axis median of its vertices.
inline TriangleMesh c_shape(double voxel = 0.1) {
  return voxel_solid(
      6,
      [](int i, int j, int k) {
        if (j > 1) return false;
        const bool ring = i == 0 || k == 0 || k == 5;
        return ring;  // left wall, bottom and top arms; the right side stays open
      },
      voxel);
}

}  // namespace workspan::test
