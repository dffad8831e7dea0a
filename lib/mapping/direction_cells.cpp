// SPDX-License-Identifier: GPL-3.0-or-later
#include "mapping/direction_cells.h"

#include <Eigen/Geometry>
#include <algorithm>

namespace workspan {
namespace {

// The unit direction of point (s, t) in [-1, 1]^2 of cube face `face` (axis face / 2, sign
// of face % 2).
Eigen::Vector3d face_direction(int face, double s, double t) {
  const int axis = face / 2;
  Eigen::Vector3d v;
  v(axis) = face % 2 ? -1.0 : 1.0;
  v((axis + 1) % 3) = s;
  v((axis + 2) % 3) = t;
  return v.normalized();
}

}  // namespace

DirectionCells DirectionCells::build(int K) {
  DirectionCells c;
  c.centres.resize(3, 6 * K * K);
  c.radius.resize(6 * K * K);
  for (int face = 0; face < 6; ++face) {
    for (int i = 0; i < K; ++i) {
      for (int j = 0; j < K; ++j) {
        const double s0 = -1.0 + 2.0 * i / K, s1 = -1.0 + 2.0 * (i + 1) / K;
        const double t0 = -1.0 + 2.0 * j / K, t1 = -1.0 + 2.0 * (j + 1) / K;
        const int cell = (face * K + i) * K + j;
        const Eigen::Vector3d centre = face_direction(face, 0.5 * (s0 + s1), 0.5 * (t0 + t1));
        // The farthest of the corners and edge midpoints, with a margin for the arcs between.
        double d = 0.0;
        for (double x : {s0, 0.5 * (s0 + s1), s1})
          for (double y : {t0, 0.5 * (t0 + t1), t1})
            d = std::max(d, (face_direction(face, x, y) - centre).norm());
        c.centres.col(cell) = centre;
        c.radius(cell) = 1.05 * d;
      }
    }
  }
  return c;
}

int DirectionCells::cell_of(const Eigen::Vector3d& u, int K) {
  const Eigen::Vector3d a = u.cwiseAbs();
  int axis = 0;
  if (a(1) > a(axis)) axis = 1;
  if (a(2) > a(axis)) axis = 2;
  const int face = 2 * axis + (u(axis) < 0.0 ? 1 : 0);
  const double inv = 1.0 / a(axis);
  const auto index = [&](double c) {
    const double t = (c * inv + 1.0) * 0.5 * K;
    if (!(t >= 0.0)) return 0;  // also NaN (a direction from a non-finite point)
    return t < double(K) ? int(t) : K - 1;
  };
  return (face * K + index(u((axis + 1) % 3))) * K + index(u((axis + 2) % 3));
}

const DirectionCells& DirectionCells::get() {
  static const DirectionCells cells = build(kCells);
  return cells;
}

CellLists::CellLists(const Eigen::MatrixX3d& items,
                     const std::vector<std::vector<int>>& candidates) {
  const std::size_t cells = candidates.size();
  first.resize(cells);
  count.resize(cells);
  live.resize(cells);
  std::size_t total = 0;
  for (const auto& c : candidates) total += (c.size() + kBlock - 1) / kBlock * kBlock;
  index.reserve(total);
  x.reserve(total);
  y.reserve(total);
  z.reserve(total);
  for (std::size_t cell = 0; cell < cells; ++cell) {
    const std::vector<int>& c = candidates[cell];
    const std::size_t padded = (c.size() + kBlock - 1) / kBlock * kBlock;
    first[cell] = int(index.size());
    count[cell] = int(padded);
    live[cell] = int(c.size());
    for (std::size_t k = 0; k < padded; ++k) {
      const bool candidate = k < c.size();
      const int row = candidate ? c[k] : c[0];
      index.push_back(candidate ? row : -1);
      x.push_back(items(row, 0));
      y.push_back(items(row, 1));
      z.push_back(items(row, 2));
    }
  }
}

void CellLists::prefetch(int c, const double* extra) const {
  const std::size_t n = std::size_t(count[std::size_t(c)]);
  if (n == 0) return;
  const std::size_t begin = std::size_t(first[std::size_t(c)]);
  const auto lines = [&](const double* a) {
    constexpr std::size_t kLine = 64 / sizeof(double);
    for (std::size_t k = 0; k < n; k += kLine) __builtin_prefetch(a + begin + k);
    __builtin_prefetch(a + begin + n - 1);  // the last line, when begin is not on a line
  };
  lines(x.data());
  lines(y.data());
  lines(z.data());
  if (extra) lines(extra);
}

}  // namespace workspan
