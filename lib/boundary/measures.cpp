// SPDX-License-Identifier: GPL-3.0-or-later
// The measures that need no spatial search: volume, area and the validity check.
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdint>
#include <numeric>

#include "boundary/measures.h"
#include "common/error.h"

namespace workspan {
namespace {

Eigen::Vector3d corner(const TriangleMesh& m, Eigen::Index f, int k) {
  return m.V.row(m.F(f, k)).transpose();
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

/// One face side of an undirected edge: the edge (lo, hi), the face, and whether the face
/// traverses it as lo -> hi.
struct EdgeSide {
  std::uint64_t key;
  int face;
  bool forward;
};

}  // namespace

double volume(const TriangleMesh& mesh) {
  double six_v = 0.0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    six_v += corner(mesh, f, 0).dot(corner(mesh, f, 1).cross(corner(mesh, f, 2)));
  }
  return six_v / 6.0;
}

double area(const TriangleMesh& mesh) {
  double twice = 0.0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = corner(mesh, f, 0);
    twice += (corner(mesh, f, 1) - a).cross(corner(mesh, f, 2) - a).norm();
  }
  return twice / 2.0;
}

MeshCheck check_mesh(const TriangleMesh& mesh) {
  MeshCheck c;
  const Eigen::Index nf = mesh.F.rows();
  const Eigen::Index nv = mesh.V.rows();
  if (nf == 0) {
    c.message = "the mesh has no faces";
    return c;
  }
  if (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= nv) {
    c.message = "a face index is out of range";
    return c;
  }
  for (Eigen::Index f = 0; f < nf; ++f) {
    const int a = mesh.F(f, 0), b = mesh.F(f, 1), d = mesh.F(f, 2);
    const Eigen::Vector3d p = corner(mesh, f, 0);
    if (a == b || b == d || a == d) {
      ++c.degenerate_faces;
    } else if ((corner(mesh, f, 1) - p).cross(corner(mesh, f, 2) - p).squaredNorm() == 0.0) {
      ++c.zero_area_faces;
    }
  }

  std::vector<EdgeSide> sides;
  sides.reserve(static_cast<std::size_t>(3 * nf));
  for (Eigen::Index f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const auto u = static_cast<std::uint64_t>(mesh.F(f, k));
      const auto v = static_cast<std::uint64_t>(mesh.F(f, (k + 1) % 3));
      const std::uint64_t lo = std::min(u, v), hi = std::max(u, v);
      sides.push_back({(lo << 32) | hi, static_cast<int>(f), u < v});
    }
  }
  std::sort(sides.begin(), sides.end(),
            [](const EdgeSide& x, const EdgeSide& y) { return x.key < y.key; });

  int open_edges = 0, crowded_edges = 0, misoriented_edges = 0;
  UnionFind faces(static_cast<std::size_t>(nf));
  // Face corners (3 f + k) around each vertex, joined across shared edges: a manifold vertex
  // ends with one group (one fan of faces).
  UnionFind corners(static_cast<std::size_t>(3 * nf));
  const auto corner_of = [&](int f, std::uint64_t vertex) {
    for (int k = 0; k < 3; ++k) {
      if (static_cast<std::uint64_t>(mesh.F(f, k)) == vertex) return 3 * f + k;
    }
    return -1;
  };
  for (std::size_t i = 0; i < sides.size();) {
    std::size_t j = i;
    while (j < sides.size() && sides[j].key == sides[i].key) ++j;
    const std::size_t count = j - i;
    if (count == 1) ++open_edges;
    if (count > 2) ++crowded_edges;
    if (count == 2) {
      const EdgeSide& s = sides[i];
      const EdgeSide& t = sides[i + 1];
      if (s.forward == t.forward) ++misoriented_edges;
      faces.unite(s.face, t.face);
      for (const std::uint64_t vertex :
           {std::uint64_t{s.key >> 32}, std::uint64_t{s.key & 0xffffffffU}}) {
        const int cs = corner_of(s.face, vertex), ct = corner_of(t.face, vertex);
        if (cs >= 0 && ct >= 0) corners.unite(cs, ct);
      }
    }
    i = j;
  }
  std::vector<int> roots;
  for (Eigen::Index f = 0; f < nf; ++f) roots.push_back(faces.find(static_cast<int>(f)));
  std::sort(roots.begin(), roots.end());
  c.components = static_cast<int>(std::unique(roots.begin(), roots.end()) - roots.begin());

  std::vector<int> fan_root(static_cast<std::size_t>(nv), -1);
  int pinched_vertices = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      const int root = corners.find(static_cast<int>(3 * f + k));
      if (fan_root[v] == -1) {
        fan_root[v] = root;
      } else if (fan_root[v] != root && fan_root[v] >= 0) {
        fan_root[v] = -2;  // counted once
        ++pinched_vertices;
      }
    }
  }

  c.closed = open_edges == 0 && crowded_edges == 0;
  c.manifold = c.closed && pinched_vertices == 0;
  c.oriented = c.closed && misoriented_edges == 0;
  const double v = volume(mesh);
  c.outward = c.oriented && v > 0.0;
  if (open_edges > 0) {
    c.message = "not closed: " + std::to_string(open_edges) + " edges have only one face";
  } else if (crowded_edges > 0) {
    c.message =
        "not manifold: " + std::to_string(crowded_edges) + " edges have more than two faces";
  } else if (pinched_vertices > 0) {
    c.message = "not manifold: " + std::to_string(pinched_vertices) +
                " vertices join separate fans of faces";
  } else if (misoriented_edges > 0) {
    c.message = "inconsistent orientation: " + std::to_string(misoriented_edges) +
                " edges are traversed the same way by both faces";
  } else if (!c.outward) {
    c.message = "oriented inward (negative volume); flip the faces";
  } else if (c.degenerate_faces > 0) {
    c.message = std::to_string(c.degenerate_faces) + " degenerate faces (a vertex repeated)";
  } else {
    c.message = "ok";
  }
  return c;
}

void require_closed(const TriangleMesh& mesh, const std::string& what) {
  const MeshCheck c = check_mesh(mesh);
  if (!c.ok()) {
    throw InputError(what + " is not a valid boundary (" + c.message +
                     "); recompute it with 'workspan boundary --method alpha-wrap' or "
                     "'--method convex'");
  }
}

}  // namespace workspan
