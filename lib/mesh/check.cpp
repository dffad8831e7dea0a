// SPDX-License-Identifier: GPL-3.0-or-later
#include "mesh/check.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

#include "common/edge_table.h"
#include "common/error.h"
#include "common/format.h"
#include "mesh/query.h"

namespace workspan {
namespace {

Eigen::Vector3d corner(const TriangleMesh& m, Eigen::Index f, int k) {
  return m.V.row(m.F(f, k)).transpose();
}

/// Six times the signed volume, with every vertex taken relative to `origin` (a corner of the
/// bounding box keeps the products small for meshes far from the origin).
double six_volume(const TriangleMesh& m, const Eigen::RowVector3d& origin) {
  double six = 0.0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)) - origin, b = m.V.row(m.F(f, 1)) - origin,
                          c = m.V.row(m.F(f, 2)) - origin;
    six += a.dot(b.cross(c));
  }
  return six;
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

/// One connected component of a closed mesh, with its own vertices.
struct Shell {
  TriangleMesh mesh;
  Eigen::Vector3d lo, hi;  // bounding box
  double volume6 = 0.0;    // six times its signed volume (> 0: it faces outward)
};

std::vector<Shell> split_shells(const TriangleMesh& m, const std::vector<int>& face_shell,
                                int shells) {
  std::vector<Shell> out(static_cast<std::size_t>(shells));
  std::vector<int> count(static_cast<std::size_t>(shells), 0);
  for (const int s : face_shell) ++count[static_cast<std::size_t>(s)];
  std::vector<int> local(static_cast<std::size_t>(m.V.rows()), -1);
  std::vector<std::vector<int>> vertices(static_cast<std::size_t>(shells));
  for (int s = 0; s < shells; ++s) out[s].mesh.F.resize(count[s], 3);
  std::fill(count.begin(), count.end(), 0);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const auto s = static_cast<std::size_t>(face_shell[static_cast<std::size_t>(f)]);
    for (int k = 0; k < 3; ++k) {
      int& l = local[static_cast<std::size_t>(m.F(f, k))];
      if (l < 0) {  // a vertex belongs to one shell: shells share no edge, a manifold no vertex
        l = static_cast<int>(vertices[s].size());
        vertices[s].push_back(m.F(f, k));
      }
      out[s].mesh.F(count[s], k) = l;
    }
    ++count[s];
  }
  for (std::size_t s = 0; s < out.size(); ++s) {
    Shell& shell = out[s];
    shell.mesh.V.resize(static_cast<Eigen::Index>(vertices[s].size()), 3);
    for (std::size_t i = 0; i < vertices[s].size(); ++i) {
      shell.mesh.V.row(static_cast<Eigen::Index>(i)) = m.V.row(vertices[s][i]);
    }
    shell.lo = shell.mesh.V.colwise().minCoeff().transpose();
    shell.hi = shell.mesh.V.colwise().maxCoeff().transpose();
    shell.volume6 = six_volume(shell.mesh, shell.lo.transpose());
  }
  return out;
}

bool boxes_overlap(const Shell& a, const Shell& b) {
  return (a.lo.array() <= b.hi.array()).all() && (b.lo.array() <= a.hi.array()).all();
}

/// The winding number of a closed shell about p, a point off its surface: 1 inside an outward
/// shell, -1 inside an inward one, 0 outside, from the side of its nearest face (an inward
/// shell's faces point in, so from inside it the side says outside).
int winding_number(const MeshQuery& query, const Shell& shell, const Eigen::Vector3d& p) {
  const bool side_inside = query.signed_distance(p) <= 0.0;
  if (shell.volume6 > 0.0) return side_inside ? 1 : 0;
  return side_inside ? 0 : -1;
}

/// Where a closed mesh of several shells does not bound one solid, in words ("" when it
/// does). The solid is where the shells' winding numbers add up to 1 (outside, to 0): so no
/// two shells may cross or touch, an outward shell must lie where the others add up to 0
/// (outside the rest of the solid) and an inward one, a cavity, where they add up to 1.
/// Nested outward shells (a solid inside a solid) bound no solid: point-in-mesh tests by
/// crossing parity then call the inner one a hole, tests by the nearest face's side call it
/// solid.
std::string shell_problem(const std::vector<Shell>& shells) {
  const auto n = static_cast<int>(shells.size());
  // The shells whose boxes overlap each one's, ascending: a sweep over the boxes sorted by
  // their low x (the pairs of a mesh of 2e5 separate cubes took minutes, all n^2 of them).
  std::vector<std::vector<int>> overlapping(static_cast<std::size_t>(n));
  {
    std::vector<int> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      return shells[std::size_t(a)].lo.x() < shells[std::size_t(b)].lo.x() ||
             (shells[std::size_t(a)].lo.x() == shells[std::size_t(b)].lo.x() && a < b);
    });
    for (std::size_t a = 0; a < order.size(); ++a) {
      const int i = order[a];
      for (std::size_t b = a + 1; b < order.size(); ++b) {
        const int j = order[b];
        if (shells[std::size_t(j)].lo.x() > shells[std::size_t(i)].hi.x()) break;
        if (boxes_overlap(shells[std::size_t(i)], shells[std::size_t(j)])) {
          overlapping[std::size_t(i)].push_back(j);
          overlapping[std::size_t(j)].push_back(i);
        }
      }
    }
    for (std::vector<int>& o : overlapping) std::sort(o.begin(), o.end());
  }
  // A query of each shell that another's box overlaps, made when first needed.
  std::vector<std::optional<MeshQuery>> queries(static_cast<std::size_t>(n));
  const auto query = [&](int j) -> const MeshQuery& {
    std::optional<MeshQuery>& q = queries[std::size_t(j)];
    if (!q) q.emplace(shells[std::size_t(j)].mesh, MeshQueryOptions{true, "a shell"});
    return *q;
  };
  const auto name = [&](int i) { return "shell " + std::to_string(i + 1); };
  std::vector<MeshHit> hits;
  for (int i = 0; i < n; ++i) {
    const TriangleMesh& m = shells[i].mesh;
    for (const int j : overlapping[std::size_t(i)]) {
      for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
        for (int k = 0; k < 3; ++k) {
          const int u = m.F(f, k), v = m.F(f, (k + 1) % 3);
          if (u > v) continue;  // each edge once
          if (!query(j).segment_hits(m.V.row(u).transpose(), m.V.row(v).transpose(), hits) ||
              !hits.empty()) {
            return name(std::min(i, j)) + " and " + name(std::max(i, j)) + " of " +
                   std::to_string(n) + " cross or touch";
          }
        }
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = shells[i].mesh.V.row(0).transpose();
    int around = 0;  // the other shells' winding numbers about shell i (0 where boxes do not
                     // overlap); p is off shell j: the shells neither cross nor touch
    for (const int j : overlapping[std::size_t(i)])
      around += winding_number(query(j), shells[j], p);
    const bool outward = shells[i].volume6 > 0.0;
    if (outward && around != 0) {
      return name(i) + " of " + std::to_string(n) +
             " lies inside another and faces outward too (a solid inside a solid); a shell "
             "inside the solid faces inward, as a cavity's does";
    }
    if (!outward && around != 1) {
      return name(i) + " of " + std::to_string(n) +
             " faces inward but is no cavity (it does not lie inside the rest of the solid)";
    }
  }
  return "";
}

}  // namespace

double volume(const TriangleMesh& mesh) {
  // About a corner of the bounding box, not the frame's origin: the divergence theorem's
  // terms are then as small as the mesh, where about the origin they cancel (a 0.165 m hull
  // 1e5 m from the origin came out 0.469 m^3, 7,000 times its volume; -14 m^3 at 1e6).
  const Eigen::RowVector3d corner = mesh.V.rows() > 0
                                        ? Eigen::RowVector3d(mesh.V.colwise().minCoeff())
                                        : Eigen::RowVector3d::Zero();
  return six_volume(mesh, corner) / 6.0;
}

std::vector<EdgeFaces> edge_faces(const Eigen::MatrixX3i& F) {
  const Eigen::Index nf = F.rows();
  EdgeTable index(static_cast<std::size_t>(3 * nf / 2));
  std::vector<EdgeFaces> edges;
  edges.reserve(static_cast<std::size_t>(3 * nf / 2));
  for (Eigen::Index f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      int id = 0;
      if (index.try_emplace(edge_key(F(f, k), F(f, (k + 1) % 3)), static_cast<int>(edges.size()),
                            &id)) {
        edges.emplace_back();
      }
      EdgeFaces& e = edges[static_cast<std::size_t>(id)];
      const int side = static_cast<int>(3 * f + k);
      if (e.count == 0) {
        e.first = side;
      } else if (e.count == 1) {
        e.second = side;
      }
      ++e.count;
    }
  }
  return edges;
}

MeshCheck check_mesh(const TriangleMesh& mesh) {
  MeshCheck c;
  const Eigen::Index nf = mesh.F.rows();
  const Eigen::Index nv = mesh.V.rows();
  if (nv > 0 && mesh.V.allFinite())
    c.extent = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).stableNorm();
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

  int open_edges = 0, crowded_edges = 0, misoriented_edges = 0;
  UnionFind faces(static_cast<std::size_t>(nf));
  // Face corners (3 f + k) around each vertex, joined across shared edges: a manifold vertex
  // ends with one group (one fan of faces).
  UnionFind corners(static_cast<std::size_t>(3 * nf));
  const auto corner_of = [&](int f, int vertex) {
    for (int k = 0; k < 3; ++k) {
      if (mesh.F(f, k) == vertex) return 3 * f + k;
    }
    return -1;
  };
  // Whether face side 3 f + k runs from the lower vertex index to the higher.
  const auto forward = [&](int side) {
    const int f = side / 3, k = side % 3;
    return mesh.F(f, k) < mesh.F(f, (k + 1) % 3);
  };
  for (const EdgeFaces& e : edge_faces(mesh.F)) {
    if (e.count == 1) ++open_edges;
    if (e.count > 2) ++crowded_edges;
    if (e.count == 2) {
      const int s = e.first / 3, t = e.second / 3;
      if (forward(e.first) == forward(e.second)) ++misoriented_edges;
      faces.unite(s, t);
      const int u = mesh.F(s, e.first % 3), v = mesh.F(s, (e.first % 3 + 1) % 3);
      for (const int vertex : {std::min(u, v), std::max(u, v)}) {
        const int cs = corner_of(s, vertex), ct = corner_of(t, vertex);
        if (cs >= 0 && ct >= 0) corners.unite(cs, ct);
      }
    }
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
  double v = volume(mesh);
  // The volume over the cube of the extent (the box's diagonal), from v.
  double per_extent3 = c.extent > 0.0 ? 1.0 / (c.extent * c.extent * c.extent) : 0.0;
  if (c.oriented && !(std::isfinite(v) && v != 0.0) && mesh.V.allFinite()) {
    // Coordinates of 1e300 overflow the triple products, of 1e-300 underflow them: the sign is
    // taken from the mesh scaled to unit size instead ("oriented inward" was said of both).
    const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff();
    const double extent = (mesh.V.colwise().maxCoeff() - lo).maxCoeff();
    if (extent > 0.0 && std::isfinite(extent)) {
      const TriangleMesh unit{(mesh.V.rowwise() - lo) / extent, mesh.F};
      v = six_volume(unit, Eigen::RowVector3d::Zero()) / 6.0;
      const double ratio = extent / c.extent;  // the unit mesh's diagonal is 1 / ratio
      per_extent3 = ratio * ratio * ratio;
    }
  }
  c.outward = c.oriented && v > 0.0;
  if (c.outward && std::isfinite(v * per_extent3)) c.relative_volume = v * per_extent3;
  std::string shells;  // what is wrong with the shells of a mesh of several
  if (c.outward && c.manifold && c.components > 1 && mesh.V.allFinite()) {
    std::vector<int> face_shell(static_cast<std::size_t>(nf));
    {
      std::vector<int> shell_of_root(static_cast<std::size_t>(nf), -1);
      int next = 0;
      for (Eigen::Index f = 0; f < nf; ++f) {  // shells numbered by their first face
        int& s = shell_of_root[static_cast<std::size_t>(faces.find(static_cast<int>(f)))];
        if (s < 0) s = next++;
        face_shell[static_cast<std::size_t>(f)] = s;
      }
    }
    const std::vector<Shell> split = split_shells(mesh, face_shell, c.components);
    shells = shell_problem(split);
    c.shells_bound_a_solid = shells.empty();
    if (c.shells_bound_a_solid) {
      double solid6 = 0.0, cavity6 = 0.0;
      for (const Shell& s : split) {
        ++(s.volume6 > 0.0 ? c.solids : c.cavities);
        (s.volume6 > 0.0 ? solid6 : cavity6) += std::abs(s.volume6);
      }
      c.cavity_volume = cavity6 / solid6;
    }
  } else if (c.outward && c.manifold && c.components == 1) {
    c.solids = 1;
  }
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
  } else if (!c.outward && v == 0.0) {
    c.message = "encloses no volume (flat or collapsed)";
  } else if (!c.outward) {
    c.message = "oriented inward (negative volume); flip the faces";
  } else if (!c.shells_bound_a_solid) {
    c.message = "its shells bound no single solid: " + shells;
  } else if (c.degenerate_faces > 0) {
    c.message = std::to_string(c.degenerate_faces) + " degenerate faces (a vertex repeated)";
  } else {
    c.message = "ok";
  }
  return c;
}

namespace {

// Six times a volume at most this times the cube of the bounding box's diagonal: flat.
constexpr double kFlatVolume = 1e-9;

void require_valid(const MeshCheck& c, const std::string& what) {
  // The sizes the boundary methods take of demonstrations (boundary/boundary.cpp): a mesh of
  // 1e200 m gave landmark rays from 'inf m' inside it, and a region mesh as large a
  // demonstration that every boundary method refuses, each with exit 0.
  if (c.extent > 0.0 && !(c.extent >= kMinBoundaryExtent && c.extent <= kMaxBoundaryExtent)) {
    throw InputError(what + " spans " + format_g(c.extent) +
                     " m (its bounding box's diagonal); a boundary is " +
                     format_g(kMinBoundaryExtent) + " to " + format_g(kMaxBoundaryExtent) +
                     " m across: give the coordinates in metres");
  }
  if (!c.ok()) {
    throw InputError(what + " is not a valid boundary (" + c.message + "); recompute it with " +
                     param("boundary.method") + " alpha-wrap or convex");
  }
}

}  // namespace

MeshCheck require_closed(const TriangleMesh& mesh, const std::string& what) {
  MeshCheck c = check_mesh(mesh);
  require_valid(c, what);
  return c;
}

void require_single_solid(const TriangleMesh& mesh, const std::string& what) {
  require_single_solid(check_mesh(mesh), what);
}

void require_single_solid(const MeshCheck& c, const std::string& what, const std::string& fix) {
  require_valid(c, what);
  const bool cavities = c.cavities > 0 && c.cavity_volume > kNegligibleCavity;
  if (c.solids == 1 && !cavities) {
    // As require_enclosing_boundary: a closed, outward shell a trillionth of a metre thick was
    // accepted as a workspace (landmarks on it, exit 0), where map --slave-boundary refused it.
    if (!(6.0 * c.relative_volume > kFlatVolume)) {
      throw InputError(what + " encloses no volume (it is flat or collapsed: its volume is " +
                       format_g(c.relative_volume) +
                       " times the cube of its size); give a closed boundary around the workspace");
    }
    return;
  }
  const std::string holes =
      std::to_string(c.cavities) + (c.cavities == 1 ? " cavity" : " cavities");
  std::string is, edit;
  if (c.solids > 1) {
    is = std::to_string(c.solids) + " separate solids (closed shells apart from each other)";
    if (cavities) is += " with " + holes + " among them";
    edit =
        "keep the shell of the one solid that is the workspace and delete the others, or give "
        "one closed boundary around them all (their convex hull, say)";
  } else {
    is = "a solid with " + holes +
         (c.cavities == 1 ? " (an inward-facing shell inside it, "
                          : " (inward-facing shells inside it, ") +
         format_g(100.0 * c.cavity_volume) + " % of its volume)";
  }
  if (cavities) {
    edit += std::string(edit.empty() ? "" : "; and ") + "fill the " +
            (c.cavities == 1 ? "cavity: delete its inward-facing shell"
                             : "cavities: delete their inward-facing shells");
  }
  throw InputError(what + " is " + is +
                   "; a workspace is one solid without cavities (a mapping between several "
                   "solids, or around a cavity, misses or folds): " +
                   (fix.empty() ? edit : fix));
}

void require_enclosing_boundary(const TriangleMesh& boundary, const MeshCheck* check) {
  // Closed and manifold is not enough: clamping relies on outward faces around a volume (a
  // flat, collapsed or inside-out mesh clamped 1,994 of 2,000 points, or none, without a
  // word).
  const Eigen::Index nf = boundary.F.rows(), nv = boundary.V.rows();
  if (nf == 0 || nv == 0 || !boundary.V.allFinite() || boundary.F.minCoeff() < 0 ||
      boundary.F.maxCoeff() >= nv) {
    return;  // BoundaryClamp names these
  }
  const Eigen::RowVector3d lo = boundary.V.colwise().minCoeff();
  const double size = (boundary.V.colwise().maxCoeff() - lo).norm();
  // The range of sizes the boundary methods take of demonstrations (boundary/boundary.cpp):
  // beyond it volumes over- or underflow (a mesh of 1e300 m was "flat or collapsed").
  const double span = (boundary.V.colwise().maxCoeff() - lo).stableNorm();  // no overflow
  if (span > 0.0 && !(span >= kMinBoundaryExtent && span <= kMaxBoundaryExtent)) {
    throw InputError("the slave boundary mesh spans " + format_g(span) +
                     " m (its bounding box's diagonal); a boundary is " +
                     format_g(kMinBoundaryExtent) + " to " + format_g(kMaxBoundaryExtent) +
                     " m across: give the coordinates in metres");
  }
  const double volume6 = six_volume(boundary, lo);
  if (!(std::abs(volume6) > kFlatVolume * size * size * size)) {
    throw InputError(
        "the slave boundary mesh encloses no volume (it is flat or collapsed); give a closed "
        "boundary around the slave workspace");
  }
  if (volume6 < 0.0) {
    throw InputError(
        "the slave boundary mesh is inside out (its faces point inward, volume " +
        std::to_string(volume6 / 6.0) +
        " m^3); reverse the order of every face's vertices, or compute the boundary again");
  }
  // One face turned the other way leaves the volume positive but sends the clamp the wrong way
  // near it: the whole check too (closed, manifold, consistently oriented).
  const MeshCheck c = check ? *check : check_mesh(boundary);
  if (!c.ok()) {
    throw InputError("the slave boundary mesh is not a valid boundary (" + c.message +
                     "); give a closed, consistently outward-oriented boundary (e.g. " +
                     param("boundary.method") + " alpha-wrap or convex)");
  }
}

}  // namespace workspan
