// SPDX-License-Identifier: GPL-3.0-or-later
// The measures that search a mesh: inside tests, closest points, Hausdorff distance, on the
// prepared mesh query (mesh/query.h; queries run in parallel, common/parallel.h, the query
// being read-only once built).
//
// inside() is the parity of the crossings of a segment from the point out of the mesh's box,
// found by MeshQuery::segment_hits, which finds exactly the faces exact predicates find
// wherever it decides: the answer is then CGAL's Side_of_triangle_mesh's, for any closed mesh
// (inward or self-intersecting ones too, which a pseudo-normal sign would get wrong). A point
// no segment decides lies on the surface or within rounding of it (a sample on the flat side of
// a hull, on or a rounding off it): a vertex of the mesh is on it (inside); any other is decided
// by the same parity with CGAL's exact predicates, face by face over the faces whose boxes the
// segment meets (a hull of a 45 s recording leaves hundreds of such samples). Only a
// point whose three segments all run through an edge, a vertex or a face's plane would go to
// CGAL's Side_of_triangle_mesh.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <utility>

#include "common/error.h"
#include "common/parallel.h"
#include "mesh/exact/measures.h"

namespace workspan {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

/// `mesh` as a CGAL Surface_mesh. Throws ComputeError when a face cannot be added (an edge
/// or vertex that is not manifold), since Side_of_triangle_mesh needs a proper surface.
Mesh to_surface_mesh(const TriangleMesh& mesh) {
  Mesh sm;
  sm.reserve(static_cast<Mesh::size_type>(mesh.V.rows()), 0,
             static_cast<Mesh::size_type>(mesh.F.rows()));
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    sm.add_vertex(Point(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)));
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const auto v = [&](int k) {
      return Mesh::Vertex_index(static_cast<Mesh::size_type>(mesh.F(f, k)));
    };
    if (sm.add_face(v(0), v(1), v(2)) == Mesh::null_face()) {
      throw ComputeError("mesh face " + std::to_string(f) +
                         " makes the surface non-manifold or inconsistently oriented; use a "
                         "closed manifold boundary (e.g. " +
                         param("boundary.method") + " alpha-wrap)");
    }
  }
  return sm;
}

/// body(i) for every i in [0, n), on the threads of common/threads.h (a tree query is
/// thousands of operations).
template <typename Body>
void parallel_rows(Eigen::Index n, const Body& body) {
  parallel_for_rows(n, 2000.0 * double(n), [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index i = begin; i < end; ++i) body(i);
  });
}

/// Three directions with irrational-looking components (no axis, no diagonal): a segment
/// that one leaves undecided (through an edge or a vertex) the next rarely is.
const std::array<Eigen::Vector3d, 3>& parity_directions() {
  static const std::array<Eigen::Vector3d, 3> d = {
      Eigen::Vector3d(0.5773502691896258, 0.6172133998483676, 0.5345224838248488).normalized(),
      Eigen::Vector3d(-0.7071067811865476, 0.2672612419124244, 0.6546536707079771).normalized(),
      Eigen::Vector3d(0.1961161351381840, -0.9128709291752768, -0.3577708763999664).normalized()};
  return d;
}

enum Side : char { kOutside = 0, kInside = 1, kUndecided = 2 };

/// From this many points (and twice as many as the mesh has faces) inside() decides the points
/// in free cells of a grid (FreeCells) by their cell's set.
constexpr Eigen::Index kFreeCellsPoints = 4096;

/// The side of p by the parity of the crossings of the segment p -> t with the faces of a
/// closed mesh, every predicate exact (CGAL's filtered kernel), face by face: kInside when p
/// lies in a face (on the surface) or the crossings are odd, kOutside when they are even,
/// kUndecided when the segment runs through an edge, a vertex or a face's plane, or t lies in
/// one. Degenerate (collinear) faces are left out: in a closed mesh their points lie on the
/// edges of the faces around them. Only the faces that the segment may touch are looked at
/// (MeshQuery::segment_faces of `query`, prepared on the mesh: `faces` is its buffer); the
/// others cannot change the parity, nor hold p or t.
Side exact_parity(const MeshQuery& query, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                  std::vector<int>& faces) {
  const TriangleMesh& mesh = query.mesh();
  const Point p(from.x(), from.y(), from.z()), t(to.x(), to.y(), to.z());
  const auto corner = [&](Eigen::Index f, int k) {
    const Eigen::Index v = mesh.F(f, k);
    return Point(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2));
  };
  query.segment_faces(from, to, faces);
  int crossings = 0;
  for (const int f : faces) {
    const Point a = corner(f, 0), b = corner(f, 1), c = corner(f, 2);
    if (CGAL::collinear(a, b, c)) continue;
    const CGAL::Orientation op = CGAL::orientation(a, b, c, p), ot = CGAL::orientation(a, b, c, t);
    if (ot == CGAL::COPLANAR) return kUndecided;
    if (op == CGAL::COPLANAR) {
      if (Kernel::Triangle_3(a, b, c).has_on(p)) return kInside;  // on the surface
      continue;  // in the face's plane, outside it: the segment leaves the plane at once
    }
    if (op == ot) continue;  // both ends on one side of the plane
    // The segment crosses the plane: inside the face when the line sees the three edges
    // turn the same way, on an edge or a vertex when one of them is coplanar.
    const CGAL::Orientation e[3] = {CGAL::orientation(p, t, a, b), CGAL::orientation(p, t, b, c),
                                    CGAL::orientation(p, t, c, a)};
    const bool positive =
        e[0] != CGAL::NEGATIVE && e[1] != CGAL::NEGATIVE && e[2] != CGAL::NEGATIVE;
    const bool negative =
        e[0] != CGAL::POSITIVE && e[1] != CGAL::POSITIVE && e[2] != CGAL::POSITIVE;
    if (!positive && !negative) continue;  // the line passes beside the face
    if (e[0] == CGAL::COPLANAR || e[1] == CGAL::COPLANAR || e[2] == CGAL::COPLANAR) {
      return kUndecided;  // through an edge or a vertex
    }
    ++crossings;
  }
  return crossings % 2 == 1 ? kInside : kOutside;
}

/// The vertices the faces use, sorted, for an exact "is p a vertex of the surface" test.
std::vector<std::array<double, 3>> face_vertices(const TriangleMesh& mesh) {
  std::vector<std::array<double, 3>> v;
  v.reserve(static_cast<std::size_t>(3 * mesh.F.rows()));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Index i = mesh.F(f, k);
      v.push_back({mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)});
    }
  }
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

/// The cells of an n x n x n grid over a closed mesh's box that no face meets, in connected
/// sets: a set holds no point of the surface and is connected (its cells share faces), so every
/// point in it has the side of any other, and one point's exact side decides them all. A cell
/// is found by the rounded index floor((x - lo) / h) per axis, which never decreases as x
/// grows, so the points that land in one cell make a box, next to its neighbours' boxes. A
/// face is taken to meet every cell of its corners' box of cells, one more each side, unless
/// the cell's box (grown by far more than the rounding of where its walls lie) lies strictly
/// on one side of the face's plane: the face is the hull of its corners, so their projections
/// on the normal (to their rounding, far less than the margin kept) hold its own.
class FreeCells {
 public:
  FreeCells(const TriangleMesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int n)
      : lo_(lo), n_(n) {
    const Eigen::Vector3d h = (hi - lo) / double(n);
    inv_h_ = h.cwiseInverse();
    if (!(h.minCoeff() > 0.0) || !inv_h_.allFinite()) return;  // flat: no grid
    const std::size_t cells = std::size_t(n) * std::size_t(n) * std::size_t(n);
    std::vector<char> met(cells, 0);
    const double scale = lo.cwiseAbs().cwiseMax(hi.cwiseAbs()).maxCoeff() + h.maxCoeff();
    const Eigen::Vector3d grown = 0.5 * h + Eigen::Vector3d::Constant(1e-9 * scale);
    for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
      const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)),
                            c = mesh.V.row(mesh.F(f, 2));
      const Eigen::Vector3d w = (b - a).cross(c - a);
      const double wa = w.dot(a), wb = w.dot(b), wc = w.dot(c);
      const double tol = 1e-12 * w.lpNorm<1>() * scale;
      const double below = std::min({wa, wb, wc}) - tol, above = std::max({wa, wb, wc}) + tol;
      const bool plane = std::isfinite(below) && std::isfinite(above) && w.squaredNorm() > 0.0;
      int first[3], last[3];
      for (int k = 0; k < 3; ++k) {
        first[k] = std::max(0, index(std::min({a[k], b[k], c[k]}), k) - 1);
        last[k] = std::min(n - 1, index(std::max({a[k], b[k], c[k]}), k) + 1);
      }
      for (int z = first[2]; z <= last[2]; ++z)
        for (int y = first[1]; y <= last[1]; ++y)
          for (int x = first[0]; x <= last[0]; ++x) {
            char& m = met[cell(x, y, z)];
            if (m) continue;
            if (plane) {
              const Eigen::Vector3d centre =
                  lo + Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5).cwiseProduct(h);
              const double at = w.dot(centre), reach = w.cwiseAbs().dot(grown);
              if (at + reach < below || at - reach > above) continue;  // one side of the plane
            }
            m = 1;
          }
    }
    // Connected sets of the free cells (sharing a face), by a flood from each unlabelled one.
    set_.assign(cells, -1);
    std::vector<std::size_t> todo;
    for (std::size_t start = 0; start < cells; ++start) {
      if (met[start] || set_[start] >= 0) continue;
      const int label = sets_++;
      set_[start] = label;
      todo.assign(1, start);
      while (!todo.empty()) {
        const std::size_t c = todo.back();
        todo.pop_back();
        const int x = int(c % std::size_t(n)), y = int(c / std::size_t(n) % std::size_t(n)),
                  z = int(c / (std::size_t(n) * std::size_t(n)));
        const auto visit = [&](int i, int j, int k) {
          if (i < 0 || j < 0 || k < 0 || i >= n || j >= n || k >= n) return;
          const std::size_t d = cell(i, j, k);
          if (met[d] || set_[d] >= 0) return;
          set_[d] = label;
          todo.push_back(d);
        };
        visit(x - 1, y, z);
        visit(x + 1, y, z);
        visit(x, y - 1, z);
        visit(x, y + 1, z);
        visit(x, y, z - 1);
        visit(x, y, z + 1);
      }
    }
  }
  /// The set of the cell that holds p (a finite point in the box), or -1 where a face may
  /// meet that cell (or there is no grid).
  int set_of(const Eigen::Vector3d& p) const {
    if (set_.empty()) return -1;
    return set_[cell(index(p.x(), 0), index(p.y(), 1), index(p.z(), 2))];
  }
  int sets() const { return sets_; }

 private:
  int index(double x, int axis) const {
    const double t = std::floor((x - lo_[axis]) * inv_h_[axis]);
    if (!(t >= 0.0)) return 0;  // NaN too (never asked: the points and corners are finite)
    return t >= double(n_) ? n_ - 1 : int(t);
  }
  std::size_t cell(int x, int y, int z) const {
    return (std::size_t(z) * std::size_t(n_) + std::size_t(y)) * std::size_t(n_) + std::size_t(x);
  }
  Eigen::Vector3d lo_, inv_h_;
  int n_ = 0, sets_ = 0;
  std::vector<int> set_;  // per cell: its set, or -1 where a face may meet it
};

double one_sided(const TriangleMesh& A, const MeshQuery& b, int samples) {
  const Eigen::MatrixX3d S = surface_samples(A, samples);
  std::vector<double> d2(static_cast<std::size_t>(S.rows()));
  parallel_rows(S.rows(), [&](Eigen::Index i) {
    d2[static_cast<std::size_t>(i)] = b.squared_distance(S.row(i).transpose());
  });
  return d2.empty() ? 0.0 : std::sqrt(*std::max_element(d2.begin(), d2.end()));
}

MeshQuery open_query(const TriangleMesh& mesh) {
  return MeshQuery(mesh, MeshQueryOptions{false, "the mesh"});
}

}  // namespace

Eigen::MatrixX3d surface_samples(const TriangleMesh& mesh, int count) {
  const Eigen::Index nf = mesh.F.rows();
  std::vector<double> cumulative(static_cast<std::size_t>(nf));
  double total = 0.0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0));
    const Eigen::Vector3d b = mesh.V.row(mesh.F(f, 1));
    const Eigen::Vector3d c = mesh.V.row(mesh.F(f, 2));
    total += (b - a).cross(c - a).norm();
    cumulative[static_cast<std::size_t>(f)] = total;
  }
  Eigen::MatrixX3d S(mesh.V.rows() + (total > 0.0 ? count : 0), 3);
  S.topRows(mesh.V.rows()) = mesh.V;
  if (total <= 0.0) return S;
  std::mt19937_64 rng(20260101);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int s = 0; s < count; ++s) {
    const double pick = unit(rng) * total;
    const auto f = static_cast<Eigen::Index>(std::min<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin(),
        cumulative.size() - 1));
    double u = unit(rng), v = unit(rng);
    if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;  // fold the square onto the triangle
    const Eigen::RowVector3d a = mesh.V.row(mesh.F(f, 0));
    S.row(mesh.V.rows() + s) =
        a + u * (mesh.V.row(mesh.F(f, 1)) - a) + v * (mesh.V.row(mesh.F(f, 2)) - a);
  }
  return S;
}

std::vector<bool> inside(const MeshQuery& query, const Eigen::MatrixX3d& P) {
  if (!query.closed()) {
    throw InputError("inside: the mesh's query was prepared for an open mesh; prepare it closed");
  }
  const TriangleMesh& mesh = query.mesh();
  const Eigen::Vector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double diagonal = (hi - lo).norm();
  const double pad = 0.01 * diagonal + 1e-300;  // beyond the box by that much
  std::vector<char> side(static_cast<std::size_t>(P.rows()), kOutside);
  std::atomic<bool> any_undecided{false};
  // Many points against few faces: the free cells of a grid over the box decide most points by
  // one exact side per connected set (FreeCells), found for the first point that lands in it.
  std::optional<FreeCells> free;
  if (P.rows() >= kFreeCellsPoints && P.rows() >= 2 * mesh.F.rows()) {
    // 32 cells a side at most: for a 45 s recording against its hull a finer grid takes longer
    // to build than it saves.
    const int n = std::clamp(int(std::cbrt(double(P.rows()))), 8, 32);
    free.emplace(mesh, lo, hi, n);
  }
  parallel_for_rows(P.rows(), 2000.0 * double(P.rows()), [&](Eigen::Index begin, Eigen::Index end) {
    std::vector<MeshHit> hits;
    bool undecided = false;
    // The last point of this chunk whose side a segment decided (or that lies outside the box),
    // off the surface: the side of the next point is its side, changed by each crossing of the
    // segment between them (the parity of a closed mesh's crossings changes by one at each,
    // whatever the path), and where the points follow a recording that segment is much
    // shorter than any out of the box.
    bool have_last = false;
    Eigen::Vector3d last;
    char last_side = kOutside;
    // The side of each free set, once a point of this chunk in it was decided.
    std::vector<char> set_side(free ? std::size_t(free->sets()) : 0, kUndecided);
    for (Eigen::Index i = begin; i < end; ++i) {
      const Eigen::Vector3d p = P.row(i).transpose();
      if (!p.allFinite()) continue;  // nowhere, so outside
      // Outside the box that holds the surface: outside.
      if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) {
        have_last = true;
        last = p;
        last_side = kOutside;
        continue;
      }
      const int set = free ? free->set_of(p) : -1;
      if (set >= 0 && set_side[std::size_t(set)] != kUndecided) {
        side[static_cast<std::size_t>(i)] = set_side[std::size_t(set)];
        have_last = true;
        last = p;
        last_side = set_side[std::size_t(set)];
        continue;
      }
      // The six directions +-u, shortest way out of the box first (a shorter segment meets
      // fewer boxes of the hierarchy), each segment ending past the box.
      std::array<std::pair<double, Eigen::Vector3d>, 6> ways;
      for (std::size_t j = 0; j < ways.size(); ++j) {
        const Eigen::Vector3d u = (j % 2 == 0 ? 1.0 : -1.0) * parity_directions()[j / 2];
        double exit = std::numeric_limits<double>::infinity();
        for (int k = 0; k < 3; ++k)
          exit = std::min(exit, ((u[k] > 0 ? hi[k] : lo[k]) - p[k]) / u[k]);
        ways[j] = {exit, u};
      }
      std::sort(ways.begin(), ways.end(),
                [](const auto& x, const auto& y) { return x.first < y.first; });
      char s = kUndecided;
      // From the last point, when that segment is no longer than the shortest way out.
      if (have_last && (p - last).norm() <= ways[0].first + pad &&
          query.segment_hits(last, p, hits)) {
        s = hits.size() % 2 == 1 ? char(kInside + kOutside - last_side) : last_side;
      }
      for (std::size_t j = 0; j < ways.size() && s == kUndecided; ++j) {
        const auto& [exit, u] = ways[j];
        if (query.segment_hits(p, Eigen::Vector3d(p + (exit + pad) * u), hits))
          s = hits.size() % 2 == 1 ? kInside : kOutside;
      }
      side[static_cast<std::size_t>(i)] = s;
      undecided = undecided || s == kUndecided;
      if (s != kUndecided) {
        have_last = true;
        last = p;
        last_side = s;
        if (set >= 0) set_side[std::size_t(set)] = s;
      }
    }
    if (undecided) any_undecided = true;
  });
  if (any_undecided) {
    // On the surface or within rounding of it. A vertex of a face is on the surface, which
    // counts as inside; the others are decided by exact predicates, face by face along the
    // segment.
    const std::vector<std::array<double, 3>> vertices = face_vertices(mesh);
    std::vector<Eigen::Index> exact;
    std::vector<int> faces;
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      char& s = side[static_cast<std::size_t>(i)];
      if (s != kUndecided) continue;
      const std::array<double, 3> a = {P(i, 0), P(i, 1), P(i, 2)};
      if (std::binary_search(vertices.begin(), vertices.end(), a)) {
        s = kInside;
        continue;
      }
      const Eigen::Vector3d p = P.row(i).transpose();
      const double length = 2.0 * ((p - centre).norm() + diagonal) + 1.0;
      for (const Eigen::Vector3d& u : parity_directions()) {
        s = exact_parity(query, p, Eigen::Vector3d(p + length * u), faces);
        if (s != kUndecided) break;
      }
      if (s == kUndecided) exact.push_back(i);
    }
    if (!exact.empty()) {
      const Mesh sm = to_surface_mesh(mesh);
      const CGAL::Side_of_triangle_mesh<Mesh, Kernel> cgal_side(sm);
      for (const Eigen::Index i : exact) {
        side[static_cast<std::size_t>(i)] =
            cgal_side(Point(P(i, 0), P(i, 1), P(i, 2))) != CGAL::ON_UNBOUNDED_SIDE ? kInside
                                                                                   : kOutside;
      }
    }
  }
  std::vector<bool> in(side.size());
  for (std::size_t i = 0; i < side.size(); ++i) in[i] = side[i] == kInside;
  return in;
}

std::vector<bool> inside(const TriangleMesh& mesh, const Eigen::MatrixX3d& P) {
  return inside(MeshQuery(mesh), P);
}

double fraction_inside(const MeshQuery& query, const Eigen::MatrixX3d& P) {
  if (P.rows() == 0) return 0.0;
  const std::vector<bool> in = inside(query, P);
  return static_cast<double>(std::count(in.begin(), in.end(), true)) /
         static_cast<double>(P.rows());
}

double fraction_inside(const TriangleMesh& mesh, const Eigen::MatrixX3d& P) {
  if (P.rows() == 0) return 0.0;
  return fraction_inside(MeshQuery(mesh), P);
}

Eigen::MatrixX3d closest_points(const MeshQuery& query, const Eigen::MatrixX3d& P) {
  Eigen::MatrixX3d C(P.rows(), 3);
  parallel_rows(P.rows(), [&](Eigen::Index i) {
    C.row(i) = query.closest_point(P.row(i).transpose()).transpose();
  });
  return C;
}

Eigen::MatrixX3d closest_points(const TriangleMesh& mesh, const Eigen::MatrixX3d& P) {
  return closest_points(open_query(mesh), P);
}

double hausdorff_distance(const MeshQuery& A, const MeshQuery& B, int samples_per_mesh) {
  return std::max(one_sided(A.mesh(), B, samples_per_mesh),
                  one_sided(B.mesh(), A, samples_per_mesh));
}

double hausdorff_distance(const TriangleMesh& A, const TriangleMesh& B, int samples_per_mesh) {
  return hausdorff_distance(open_query(A), open_query(B), samples_per_mesh);
}

}  // namespace workspan
