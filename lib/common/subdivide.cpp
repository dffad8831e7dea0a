// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/subdivide.h"

#include <algorithm>
#include <cstdint>
#include <unordered_map>

namespace workspan {
namespace {

double longest_edge(const TriangleMesh& m) {
  double longest = 0.0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    for (int e = 0; e < 3; ++e)
      longest = std::max(longest, (m.V.row(m.F(f, e)) - m.V.row(m.F(f, (e + 1) % 3))).norm());
  return longest;
}

TriangleMesh split_once(const TriangleMesh& m) {
  std::unordered_map<std::uint64_t, int> midpoint;  // edge (lo, hi) -> new vertex
  midpoint.reserve(std::size_t(m.F.rows()) * 2);
  const Eigen::Index nv = m.V.rows();
  TriangleMesh out;
  out.V.resize(nv + m.F.rows() * 3 / 2 + 3, 3);  // #E = 3 #F / 2 on a closed mesh
  out.V.topRows(nv) = m.V;
  Eigen::Index next = nv;
  const auto mid = [&](int a, int b) {
    const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::uint32_t(std::max(a, b));
    const auto [it, inserted] = midpoint.try_emplace(key, int(next));
    if (inserted) {
      if (next >= out.V.rows()) out.V.conservativeResize(2 * out.V.rows(), 3);
      out.V.row(next++) = 0.5 * (m.V.row(a) + m.V.row(b));
    }
    return it->second;
  };
  out.F.resize(4 * m.F.rows(), 3);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const int a = m.F(f, 0), b = m.F(f, 1), c = m.F(f, 2);
    const int ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    out.F.row(4 * f + 0) << a, ab, ca;
    out.F.row(4 * f + 1) << ab, b, bc;
    out.F.row(4 * f + 2) << ca, bc, c;
    out.F.row(4 * f + 3) << ab, bc, ca;
  }
  out.V.conservativeResize(next, 3);
  return out;
}

}  // namespace

TriangleMesh subdivide(const TriangleMesh& mesh, double max_edge, Eigen::Index max_faces) {
  TriangleMesh m = mesh;
  while (m.F.rows() > 0 && longest_edge(m) > max_edge && 4 * m.F.rows() <= max_faces)
    m = split_once(m);
  return m;
}

}  // namespace workspan
