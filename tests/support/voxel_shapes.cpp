// SPDX-License-Identifier: GPL-3.0-or-later
#include "support/voxel_shapes.h"

#include <array>
#include <map>
#include <utility>
#include <vector>

namespace workspan::test {

TriangleMesh voxel_solid(int n, const std::function<bool(int, int, int)>& filled, double voxel,
                         const Eigen::Vector3d& offset) {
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

TriangleMesh c_shape(double voxel) {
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
