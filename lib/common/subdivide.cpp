// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/subdivide.h"

#include "common/edge_table.h"

#include <algorithm>
#include <vector>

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
  EdgeTable midpoint(std::size_t(m.F.rows()) * 3 / 2);  // edge (lo, hi) -> new vertex
  const Eigen::Index nv = m.V.rows();
  TriangleMesh out;
  out.V.resize(nv + m.F.rows() * 3 / 2 + 3, 3);  // #E = 3 #F / 2 on a closed mesh
  out.V.topRows(nv) = m.V;
  Eigen::Index next = nv;
  const auto mid = [&](int a, int b) {
    int vertex = 0;
    if (midpoint.try_emplace(edge_key(a, b), int(next), &vertex)) {
      if (next >= out.V.rows()) out.V.conservativeResize(2 * out.V.rows(), 3);
      out.V.row(next++) = 0.5 * (m.V.row(a) + m.V.row(b));
    }
    return vertex;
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

namespace workspan {

TriangleMesh refine_by_image(
    const TriangleMesh& mesh,
    const std::function<Eigen::MatrixX3d(const Eigen::MatrixX3d&)>& image_of, double max_image_edge,
    Eigen::Index max_faces, Eigen::MatrixX3d& image, double max_deviation) {
  TriangleMesh m = mesh;
  image = image_of(m.V);
  const double limit2 = max_image_edge * max_image_edge;
  const double deviation2 = max_deviation * max_deviation;
  const bool bend = max_deviation > 0.0;
  const auto key = edge_key;
  EdgeTable settled(std::size_t(m.F.rows()) * 3 / 2);  // edges whose chord is close enough (bend)
  EdgeTable candidate, midpoint;
  // A face none of whose edges was split in a round has every edge short enough and (bend)
  // settled; edges do not change, so it never has a candidate again and is done: later rounds
  // copy it without looking its edges up.
  std::vector<char> done(std::size_t(m.F.rows()), 0);
  for (int round = 0; round < kMaxRefineRounds; ++round) {
    // The edges to look at: every edge whose image is too long, and (bend) every edge not yet
    // settled, whose midpoint's image is compared with its chord's midpoint.
    candidate.reset(std::size_t(m.F.rows()) * 3 / 2);  // edge (lo, hi) -> row in P
    std::vector<std::pair<int, int>> edges;
    std::vector<char> too_long;
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
      if (done[std::size_t(f)]) continue;
      for (int e = 0; e < 3; ++e) {
        const int a = m.F(f, e), b = m.F(f, (e + 1) % 3);
        const bool longer = (image.row(a) - image.row(b)).squaredNorm() > limit2;
        if (!longer && (!bend || settled.contains(key(a, b)))) continue;
        if (candidate.try_emplace(key(a, b), int(edges.size()))) {
          edges.emplace_back(a, b);
          too_long.push_back(longer);
        }
      }
    }
    if (edges.empty()) break;
    Eigen::MatrixX3d P(Eigen::Index(edges.size()), 3);
    for (std::size_t i = 0; i < edges.size(); ++i)
      P.row(Eigen::Index(i)) = 0.5 * (m.V.row(edges[i].first) + m.V.row(edges[i].second));
    const Eigen::MatrixX3d Q = image_of(P);
    // Split the long edges and the bent ones; the others are settled.
    midpoint.reset(edges.size());     // split edge (lo, hi) -> new vertex
    std::vector<Eigen::Index> added;  // rows of P and Q
    for (std::size_t i = 0; i < edges.size(); ++i) {
      const auto [a, b] = edges[i];
      const bool split =
          too_long[i] ||
          (Q.row(Eigen::Index(i)) - 0.5 * (image.row(a) + image.row(b))).squaredNorm() > deviation2;
      if (!split) {
        settled.try_emplace(key(a, b), 0);
        continue;
      }
      midpoint.try_emplace(key(a, b), int(m.V.rows() + Eigen::Index(added.size())));
      added.push_back(Eigen::Index(i));
    }
    Eigen::Index new_faces = 0;  // a triangle with k split edges becomes k + 1
    for (Eigen::Index f = 0; f < m.F.rows(); ++f)
      for (int e = 0; e < 3 && !done[std::size_t(f)]; ++e)
        new_faces += midpoint.contains(key(m.F(f, e), m.F(f, (e + 1) % 3))) ? 1 : 0;
    if (added.empty() || m.F.rows() + new_faces > max_faces) break;
    const Eigen::Index nv = m.V.rows(), na = Eigen::Index(added.size());
    m.V.conservativeResize(nv + na, 3);
    image.conservativeResize(nv + na, 3);
    for (Eigen::Index i = 0; i < na; ++i) {
      m.V.row(nv + i) = P.row(added[std::size_t(i)]);
      image.row(nv + i) = Q.row(added[std::size_t(i)]);
    }
    Eigen::MatrixX3i F(m.F.rows() + new_faces, 3);
    Eigen::Index next = 0;
    const auto mid = [&](int a, int b) {
      const int* v = midpoint.find(key(a, b));
      return v ? *v : -1;
    };
    std::vector<char> now_done(std::size_t(F.rows()), 0);
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
      int v[3] = {m.F(f, 0), m.F(f, 1), m.F(f, 2)};
      if (done[std::size_t(f)]) {
        now_done[std::size_t(next)] = 1;
        F.row(next++) << v[0], v[1], v[2];
        continue;
      }
      int s[3] = {mid(v[0], v[1]), mid(v[1], v[2]), mid(v[2], v[0])};  // s[e]: on edge e
      const int k = (s[0] >= 0) + (s[1] >= 0) + (s[2] >= 0);
      if (k == 0) {
        now_done[std::size_t(next)] = 1;
        F.row(next++) << v[0], v[1], v[2];
      } else if (k == 3) {
        F.row(next++) << v[0], s[0], s[2];
        F.row(next++) << s[0], v[1], s[1];
        F.row(next++) << s[2], s[1], v[2];
        F.row(next++) << s[0], s[1], s[2];
      } else {
        // Rotate so that edge 0 (v0 v1) is split and, for k = 2, edge 2 (v2 v0) is not.
        int r = 0;
        while (!(s[r] >= 0 && (k == 1 || s[(r + 2) % 3] < 0))) ++r;
        const int a = v[r], b = v[(r + 1) % 3], c = v[(r + 2) % 3];
        const int ab = s[r], bc = s[(r + 1) % 3];
        if (k == 1) {
          F.row(next++) << a, ab, c;
          F.row(next++) << ab, b, c;
        } else {
          F.row(next++) << ab, b, bc;
          F.row(next++) << a, ab, bc;
          F.row(next++) << a, bc, c;
        }
      }
    }
    m.F = std::move(F);
    done.swap(now_done);
  }
  return m;
}

}  // namespace workspan
