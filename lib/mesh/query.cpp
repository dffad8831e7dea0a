// SPDX-License-Identifier: GPL-3.0-or-later
#include "mesh/query.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <system_error>
#include <thread>

#include "common/error.h"
#include "common/parallel.h"
#include "common/threads.h"
#include "mesh/check.h"

namespace workspan {

namespace {

constexpr int kLeafSize = 4;
constexpr int kMaxDepth = 60;  // the traversal stacks below hold 2 entries per level
// From this many faces the hierarchy's subtrees are built on several threads (a thread's start
// is about the cost of splitting a few thousand faces).
constexpr int kParallelBuildFaces = 20000;
// Up to this many faces closest() tests a face's plane before the face (prepare_planes). On a
// hull of a few hundred faces, whose boxes hold much of the inside, it leaves out most faces
// a point inside would look at; on a fine mesh the boxes are tight, the test leaves out few
// and its table no longer stays in the cache (timed on the map's check: a 196-face hull and
// the 70,000-face g(master boundary)).
constexpr std::size_t kPlaneTestFaces = 16384;

double box_distance2(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi) {
  const Eigen::Vector3d d = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  return d.squaredNorm();
}

double corner_angle(const Eigen::Vector3d& at, const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  const Eigen::Vector3d a = u - at, b = v - at;
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

/// The sign of det[q - p, r - p, s - p] (CGAL's orientation(p, q, r, s): +1 when s lies on the
/// side of the plane (p, q, r) from which p, q, r turn counter-clockwise), or 0 when double
/// precision cannot certify it. The bound is Shewchuk's orient3d forward error bound,
/// (7 + 56 eps) eps times the permanent, with a factor of ten to spare; an exact zero (a
/// coplanar configuration) is never certified, nor is anything with a NaN.
int orientation(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& r,
                const Eigen::Vector3d& s) {
  const double ax = q.x() - p.x(), ay = q.y() - p.y(), az = q.z() - p.z();
  const double bx = r.x() - p.x(), by = r.y() - p.y(), bz = r.z() - p.z();
  const double cx = s.x() - p.x(), cy = s.y() - p.y(), cz = s.z() - p.z();
  const double bycz = by * cz, bzcy = bz * cy;
  const double cyaz = cy * az, czay = cz * ay;
  const double aybz = ay * bz, azby = az * by;
  const double det = ax * (bycz - bzcy) + bx * (cyaz - czay) + cx * (aybz - azby);
  const double permanent = (std::abs(bycz) + std::abs(bzcy)) * std::abs(ax) +
                           (std::abs(cyaz) + std::abs(czay)) * std::abs(bx) +
                           (std::abs(aybz) + std::abs(azby)) * std::abs(cx);
  const double bound = 1e-14 * permanent;
  if (det > bound) return 1;
  if (-det > bound) return -1;
  return 0;
}

// How many nodes MeshQuery::build makes for `count` faces at depth `depth0`: it halves a range
// (count / 2 and the rest) until it holds at most kLeafSize faces or is kMaxDepth deep. The ranges
// of one depth differ in size by at most one, so each depth is two sizes and their numbers.
std::size_t node_count(int count, int depth0 = 0) {
  std::size_t nodes = 0;
  std::array<std::pair<int, std::size_t>, 2> level{{{count, 1}, {count + 1, 0}}};
  for (int depth = depth0; level[0].second + level[1].second > 0; ++depth) {
    std::array<std::pair<int, std::size_t>, 2> next{{{level[0].first / 2, 0}, {0, 0}}};
    next[1].first = next[0].first + 1;
    for (const auto& [size, many] : level) {
      if (many == 0) continue;
      nodes += many;
      if (size <= kLeafSize || depth >= kMaxDepth) continue;
      for (const int part : {size / 2, size - size / 2})
        next[std::size_t(part - next[0].first)].second += many;
    }
    level = next;
  }
  return nodes;
}

}  // namespace

MeshQuery::MeshQuery(const TriangleMesh& mesh, const MeshQueryOptions& options)
    : mesh_(mesh), closed_(options.closed) {
  prepare_faces(options.name);
  finite_ = mesh_.V.allFinite();
  const auto nf = static_cast<int>(mesh_.F.rows());
  order_.resize(static_cast<std::size_t>(nf));
  std::iota(order_.begin(), order_.end(), 0);
  // Every node at the place build gives it (the nodes in depth-first order, as they were made
  // one after the other), so that subtrees can be built on threads of their own.
  nodes_.resize(node_count(nf));
  int spare = nf >= kParallelBuildFaces ? thread_count() - 1 : 0;  // threads build may start
  build(0, 0, nf, 0, spare);
  prepare_planes();
}

MeshQuery MeshQuery::in_frame(const Eigen::Vector3d& centre, const Eigen::Vector3d& scale,
                              const MeshQueryOptions& options) const {
  if (!(scale.array() > 0.0).all()) {
    throw ComputeError("mesh query: a frame's scale must be positive on every axis");
  }
  const auto map = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    return (p - centre).cwiseQuotient(scale);
  };
  MeshQuery q;
  q.mesh_.V =
      (mesh_.V.rowwise() - centre.transpose()).array().rowwise() / scale.transpose().array();
  q.mesh_.F = mesh_.F;
  q.closed_ = options.closed;
  q.prepare_faces(options.name);
  q.order_ = order_;
  q.nodes_ = nodes_;
  for (Node& node : q.nodes_) {
    node.lo = map(node.lo);
    node.hi = map(node.hi);
  }
  q.prepare_planes();
  return q;
}

void MeshQuery::prepare_faces(const std::string& name) {
  const Eigen::Index nf = mesh_.F.rows(), nv = mesh_.V.rows();
  if (closed_) {
    if (nf == 0 || nv == 0) {
      throw InputError(name + " is empty; give a closed triangle mesh");
    }
    if (!mesh_.V.allFinite()) throw InputError(name + " has NaN or Inf vertices");
  }
  if (nf > 0 && (mesh_.F.minCoeff() < 0 || mesh_.F.maxCoeff() >= nv)) {
    throw InputError(name + " has a face index outside its vertex list");
  }
  face_normal_.resize(nf);
  centroid_.resize(nf);
  vertex_normal_.assign(nv, Eigen::Vector3d::Zero());
  edge_normal_.resize(3 * nf);
  // Each face's normal, centroid and its corners' angle-weighted normals (in edge_normal_'s
  // places, which get the edges' own below) on all threads; the corners' sums in face order,
  // on this one (the same sums, in the same order, as one loop made them).
  parallel_for_rows(nf, 300.0 * double(nf), [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index f = begin; f < end; ++f) {
      const Eigen::Vector3d a = mesh_.V.row(mesh_.F(f, 0)), b = mesh_.V.row(mesh_.F(f, 1)),
                            c = mesh_.V.row(mesh_.F(f, 2));
      const Eigen::Vector3d n = (b - a).cross(c - a);
      face_normal_[f] = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero();
      centroid_[f] = (a + b + c) / 3.0;
      const std::array<Eigen::Vector3d, 3> p = {a, b, c};
      for (int k = 0; k < 3; ++k)
        edge_normal_[3 * f + k] =
            corner_angle(p[k], p[(k + 1) % 3], p[(k + 2) % 3]) * face_normal_[f];
    }
  });
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) vertex_normal_[mesh_.F(f, k)] += edge_normal_[3 * f + k];
  if (!closed_) std::fill(edge_normal_.begin(), edge_normal_.end(), Eigen::Vector3d::Zero());
  if (closed_) {
    // Edges in the order the faces first name them (mesh/check.h), so that the edge an error
    // names does not depend on a hash order.
    for (const EdgeFaces& e : edge_faces(mesh_.F)) {
      if (e.count != 2) {
        const int fe = e.first, f = fe / 3, k = fe % 3;
        const int i = mesh_.F(f, k), j = mesh_.F(f, (k + 1) % 3);
        throw InputError(name + " is not closed and manifold: edge (" +
                         std::to_string(std::min(i, j)) + ", " + std::to_string(std::max(i, j)) +
                         ") has " + std::to_string(e.count) +
                         " face(s) instead of 2; use a closed boundary mesh");
      }
      const Eigen::Vector3d n = face_normal_[e.first / 3] + face_normal_[e.second / 3];
      edge_normal_[e.first] = n;
      edge_normal_[e.second] = n;
    }
  } else {
    // Sorting keys must be ordered: a face with a non-finite corner sorts as if at the origin.
    for (Eigen::Vector3d& c : centroid_) {
      if (!c.allFinite()) c.setZero();
    }
  }
  double extent = 0.0;
  if (nv > 0 && mesh_.V.allFinite()) extent = mesh_.V.cwiseAbs().maxCoeff();
  margin_ = 1e-9 * extent;
}

void MeshQuery::prepare_planes() {
  // The bound of the plane test in closest(). closest_in_face's point q lies in the plane
  // through a spanned by the rounded edges ab = b - a, ac = c - a, up to its own rounding, so
  // p's distance to that plane, less the roundings, bounds |p - q| from below. Each term below
  // is taken 16 times over (u is the unit roundoff): the unit normal computed from the edges is
  // off that plane's by at most about 10 u |ab| |ac| / |ab x ac| + 3 u radians and the rounded
  // (p - a) . n by 5 u |p - a|_1 more, and q's barycentric weights are rounded by about
  // 4 u l^2 / |ab x ac| (l the longest edge) times |p - a|: the slope, times |p - a|_1; q's
  // sums are rounded by at most about 8 u (|a|_1 + |b|_1 + |c|_1): the slack. A face thinner
  // than 1e-4 l^2 / 2 (its weights ill-conditioned), degenerate, or with a corner that is not
  // finite has no bound (slope infinite): it is never left out.
  constexpr double u = 0.5 * std::numeric_limits<double>::epsilon();
  planes_.clear();
  if (order_.size() > kPlaneTestFaces) return;
  planes_.resize(order_.size());
  parallel_for_rows(
      Eigen::Index(order_.size()), 100.0 * double(order_.size()),
      [&](Eigen::Index begin, Eigen::Index end) {
        for (Eigen::Index i = begin; i < end; ++i) {
          const int f = order_[std::size_t(i)];
          const Eigen::Vector3d a = mesh_.V.row(mesh_.F(f, 0)), b = mesh_.V.row(mesh_.F(f, 1)),
                                c = mesh_.V.row(mesh_.F(f, 2));
          const Eigen::Vector3d ab = b - a, ac = c - a, &n = face_normal_[f];
          const double twice_area = ab.cross(ac).norm();
          const double longest2 =
              std::max({ab.squaredNorm(), ac.squaredNorm(), (c - b).squaredNorm()});
          FacePlane& fp = planes_[std::size_t(i)];
          fp = {a.x(), a.y(), a.z(), n.x(), n.y(), n.z(), std::numeric_limits<double>::infinity(),
                0.0};
          if (!a.allFinite() || !b.allFinite() || !c.allFinite() || !(n.squaredNorm() > 0.0) ||
              !std::isfinite(twice_area) || !(twice_area >= 1e-4 * longest2) || !(twice_area > 0.0))
            continue;
          fp.slope = 16.0 * (10.0 * u * ab.norm() * ac.norm() / twice_area +
                             4.0 * u * longest2 / twice_area + 8.0 * u);
          fp.slack = 16.0 * 8.0 * u * (a.lpNorm<1>() + b.lpNorm<1>() + c.lpNorm<1>());
        }
      });
}

int MeshQuery::build(int index, int first, int count, int depth, int& spare) {
  const bool leaf = count <= kLeafSize || depth >= kMaxDepth;
  // The box of the faces' corners: a leaf's from its faces, an inner node's as the union of
  // its children's when every vertex is finite (the same box: min and max are exact), which
  // spares a pass over the corners of every face at every level.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo, clo = lo, chi = hi;
  for (int i = first; i < first + count; ++i) {
    if (leaf || !finite_) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d v = mesh_.V.row(mesh_.F(order_[i], k));
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
    }
    clo = clo.cwiseMin(centroid_[order_[i]]);
    chi = chi.cwiseMax(centroid_[order_[i]]);
  }
  if (leaf) {
    nodes_[std::size_t(index)] = {lo, hi, first, count, -1, -1};
    return index + 1;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int half = count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + first + half,
                   order_.begin() + first + count,
                   [&](int a, int b) { return centroid_[a][axis] < centroid_[b][axis]; });
  // The children: the left one next, the right one after the left's subtree. The subtrees
  // share nothing (their own nodes and faces), so while `spare` allows, a large right one is
  // built on a thread of its own, at the place the left one's size gives it: the same tree.
  const int left = index + 1;
  int right = -1, end = -1;
  std::thread other;
  if (spare > 0 && count - half >= kParallelBuildFaces / 2) {
    right = left + int(node_count(half, depth + 1));
    int spare_right = (spare - 1) / 2;
    try {
      other = std::thread([this, right, first, half, count, depth, spare_right, &end]() mutable {
        end = build(right, first + half, count - half, depth + 1, spare_right);
      });
      spare -= 1 + spare_right;
    } catch (const std::system_error&) {  // no thread: both here
    }
  }
  const int left_end = build(left, first, half, depth + 1, spare);
  if (other.joinable()) {
    other.join();
  } else {
    right = left_end;
    end = build(right, first + half, count - half, depth + 1, spare);
  }
  if (finite_) {
    lo = nodes_[std::size_t(left)].lo.cwiseMin(nodes_[std::size_t(right)].lo);
    hi = nodes_[std::size_t(left)].hi.cwiseMax(nodes_[std::size_t(right)].hi);
  }
  nodes_[std::size_t(index)] = {lo, hi, first, 0, left, right};
  return end;
}

bool MeshQuery::closest_in_face(int f, const Eigen::Vector3d& p, double& best_d2,
                                Eigen::Vector3d& best_point,
                                const Eigen::Vector3d*& best_normal) const {
  // Closest point on a triangle with the feature it lies on (Ericson, Real-Time Collision
  // Detection, 5.1.5); the feature picks the pseudo-normal.
  const Eigen::Vector3d a = mesh_.V.row(mesh_.F(f, 0)), b = mesh_.V.row(mesh_.F(f, 1)),
                        c = mesh_.V.row(mesh_.F(f, 2));
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  Eigen::Vector3d q;
  const Eigen::Vector3d* n = nullptr;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  const double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
  if (d1 <= 0 && d2 <= 0) {
    q = a;
    n = &vertex_normal_[mesh_.F(f, 0)];
  } else if (d3 >= 0 && d4 <= d3) {
    q = b;
    n = &vertex_normal_[mesh_.F(f, 1)];
  } else if (d6 >= 0 && d5 <= d6) {
    q = c;
    n = &vertex_normal_[mesh_.F(f, 2)];
  } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    q = a + (d1 / (d1 - d3)) * ab;
    n = &edge_normal_[3 * f + 0];
  } else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    q = b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    n = &edge_normal_[3 * f + 1];
  } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    q = a + (d2 / (d2 - d6)) * ac;
    n = &edge_normal_[3 * f + 2];
  } else {
    const double denom = 1.0 / (va + vb + vc);
    q = a + ab * (vb * denom) + ac * (vc * denom);
    n = &face_normal_[f];
  }
  const double d2q = (p - q).squaredNorm();
  if (!(d2q < best_d2)) return false;
  best_d2 = d2q;
  best_point = q;
  best_normal = n;
  return true;
}

double MeshQuery::closest(const Eigen::Vector3d& p, Eigen::Vector3d& best_point,
                          const Eigen::Vector3d*& best_normal, double bound, int* face) const {
  double best_d2 = std::numeric_limits<double>::infinity();
  best_point = Eigen::Vector3d::Zero();
  best_normal = nullptr;
  if (face != nullptr) *face = -1;
  if (order_.empty()) return best_d2;
  // A node beyond the bound holds no face as near as the bound's: left out, as the walk would
  // leave it once it had found that face (nothing nearer is missed, and the faces it does look
  // at, it looks at in the same order).
  const double bound2 = bound * bound;
  const bool planes = !planes_.empty();
  std::array<int, 2 * kMaxDepth + 4> stack;
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    const double box2 = box_distance2(p, node.lo, node.hi);
    if (box2 >= best_d2 || box2 > bound2) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        if (planes) {
          // The face's plane first: where p's distance to it, less its rounding
          // (prepare_planes), is already beyond the best, closest_in_face would find the face
          // no nearer.
          const FacePlane& fp = planes_[std::size_t(i)];
          const double dx = p.x() - fp.ax, dy = p.y() - fp.ay, dz = p.z() - fp.az;
          const double lower = std::abs(dx * fp.nx + dy * fp.ny + dz * fp.nz) -
                               (fp.slope * (std::abs(dx) + std::abs(dy) + std::abs(dz)) + fp.slack);
          if (lower > 0.0 && lower * lower * (1.0 - 1e-12) > best_d2) continue;  // NaN: looked at
        }
        if (closest_in_face(order_[i], p, best_d2, best_point, best_normal) && face != nullptr)
          *face = order_[i];
      }
      continue;
    }
    // Visit the nearer child first: push it last.
    const double dl = box_distance2(p, nodes_[node.left].lo, nodes_[node.left].hi);
    const double dr = box_distance2(p, nodes_[node.right].lo, nodes_[node.right].hi);
    if (dl < dr) {
      stack[top++] = node.right;
      stack[top++] = node.left;
    } else {
      stack[top++] = node.left;
      stack[top++] = node.right;
    }
  }
  return best_d2;
}

bool MeshQuery::far_search_point(const Eigen::Vector3d& p, Eigen::Vector3d& from) const {
  if (nodes_.empty()) return false;
  const Node& root = nodes_[0];
  const double reach = kFarDiagonals * (root.hi - root.lo).norm();
  if (!(box_distance2(p, root.lo, root.hi) > reach * reach)) return false;  // also NaN
  const Eigen::Vector3d centre = 0.5 * (root.lo + root.hi);
  // Scaled first: at 1e160 the squares in norm() overflow (the point went to the centre).
  const Eigen::Vector3d away = p - centre;
  if (!away.allFinite()) return false;  // NaN or infinite: not a point to search from
  from = centre + reach * (away / away.cwiseAbs().maxCoeff()).normalized();
  return true;
}

double MeshQuery::signed_distance(const Eigen::Vector3d& p, Eigen::Vector3d* closest_point) const {
  Eigen::Vector3d best_point;
  const Eigen::Vector3d* best_normal = nullptr;
  if (Eigen::Vector3d from; far_search_point(p, from)) {
    closest(from, best_point, best_normal);
    if (closest_point != nullptr) *closest_point = best_point;
    return (p - best_point).stableNorm();  // outside the box of a closed mesh: outside it
  }
  const double best_d2 = closest(p, best_point, best_normal);
  if (closest_point != nullptr) *closest_point = best_point;
  const double d = std::sqrt(best_d2);
  return best_normal != nullptr && (p - best_point).dot(*best_normal) > 0.0 ? d : -d;
}

double MeshQuery::hint_bound(int f, const Eigen::Vector3d& p) const {
  if (f < 0 || f >= mesh_.F.rows()) return std::numeric_limits<double>::infinity();
  double d2 = std::numeric_limits<double>::infinity();
  Eigen::Vector3d point;
  const Eigen::Vector3d* normal = nullptr;
  closest_in_face(f, p, d2, point, normal);
  // Relative 1e-9 and the walk's margin (1e-9 of the mesh's extent): the roundings of a face's
  // distance and of a box's are about 1e-16 of them.
  return std::sqrt(d2) * (1.0 + 1e-9) + margin_;
}

double MeshQuery::signed_distance(const Eigen::Vector3d& p, int& hint) const {
  Eigen::Vector3d best_point;
  const Eigen::Vector3d* best_normal = nullptr;
  if (Eigen::Vector3d from; far_search_point(p, from)) {
    closest(from, best_point, best_normal, hint_bound(hint, from), &hint);
    return (p - best_point).stableNorm();  // outside the box of a closed mesh: outside it
  }
  const double best_d2 = closest(p, best_point, best_normal, hint_bound(hint, p), &hint);
  const double d = std::sqrt(best_d2);
  return best_normal != nullptr && (p - best_point).dot(*best_normal) > 0.0 ? d : -d;
}

double MeshQuery::squared_distance(const Eigen::Vector3d& p) const {
  Eigen::Vector3d best_point;
  const Eigen::Vector3d* best_normal = nullptr;
  if (Eigen::Vector3d from; far_search_point(p, from)) {
    closest(from, best_point, best_normal);
    return (p - best_point).squaredNorm();
  }
  return closest(p, best_point, best_normal);
}

Eigen::Vector3d MeshQuery::closest_point(const Eigen::Vector3d& p) const {
  Eigen::Vector3d best_point;
  const Eigen::Vector3d* best_normal = nullptr;
  Eigen::Vector3d from = p;
  far_search_point(p, from);
  closest(from, best_point, best_normal);
  return best_point;
}

int MeshQuery::cross_face(int f, const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                          Eigen::Vector3d& point) const {
  // The decisions of CGAL's Segment_3 / Triangle_3 intersection (CGAL 5.5,
  // Intersections_3/internal/Segment_3_Triangle_3_intersection.h) for a segment that crosses
  // the triangle's plane transversally; everything else (an end on the plane, the segment in
  // it, a degenerate triangle) needs an exact zero and is left undecided.
  const Eigen::Vector3d a = mesh_.V.row(mesh_.F(f, 0)), b = mesh_.V.row(mesh_.F(f, 1)),
                        c = mesh_.V.row(mesh_.F(f, 2));
  const int abcp = orientation(a, b, c, p), abcq = orientation(a, b, c, q);
  if (abcp == 0 || abcq == 0) return -1;
  if (abcp == abcq) return 0;  // both ends strictly on one side of the plane
  // The end on the positive side sees the triangle counter-clockwise: the segment crosses it
  // where no edge has the segment's line on its positive side.
  const Eigen::Vector3d& s = abcp > 0 ? p : q;
  const Eigen::Vector3d& t = abcp > 0 ? q : p;
  bool undecided = false;
  const Eigen::Vector3d* corner[4] = {&a, &b, &c, &a};
  for (int k = 0; k < 3; ++k) {
    const int o = orientation(s, t, *corner[k], *corner[k + 1]);
    if (o > 0) return 0;
    if (o == 0) undecided = true;
  }
  if (undecided) return -1;
  // The crossing point as CGAL constructs it: the supporting plane through (a, b, c)
  // (plane_from_pointsC3) met by the line through p with direction q - p
  // (Line_3_Plane_3_intersection.h), operation for operation.
  const double rpx = a.x() - c.x(), rpy = a.y() - c.y(), rpz = a.z() - c.z();
  const double rqx = b.x() - c.x(), rqy = b.y() - c.y(), rqz = b.z() - c.z();
  const double pa = rpy * rqz - rqy * rpz;
  const double pb = rpz * rqx - rqz * rpx;
  const double pc = rpx * rqy - rqx * rpy;
  const double pd = -pa * c.x() - pb * c.y() - pc * c.z();
  const double dx = q.x() - p.x(), dy = q.y() - p.y(), dz = q.z() - p.z();
  const double num = pa * p.x() + pb * p.y() + pc * p.z() + pd;
  const double den = pa * dx + pb * dy + pc * dz;
  if (den == 0.0) return -1;
  const double x = den * p.x() - num * dx, y = den * p.y() - num * dy, z = den * p.z() - num * dz;
  point = den != 1.0 ? Eigen::Vector3d(x / den, y / den, z / den) : Eigen::Vector3d(x, y, z);
  return 1;
}

template <typename Visit>
bool MeshQuery::walk_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             Visit&& visit) const {
  if (order_.empty()) return true;
  const Eigen::Vector3d d = b - a;
  // Boxes are widened by far more than the rounding of the slab test, so no face the segment
  // meets is skipped; a NaN anywhere skips nothing.
  const double margin =
      std::max(margin_, 1e-9 * std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()));
  const Eigen::Vector3d inverse = d.cwiseInverse();  // multiplications in the slab test below
  const auto meets = [&](const Node& node) {
    double t0 = 0.0, t1 = 1.0;
    for (int k = 0; k < 3; ++k) {
      const double lo = node.lo[k] - margin, hi = node.hi[k] + margin;
      if (d[k] == 0.0) {
        if (a[k] < lo || a[k] > hi) return false;
        continue;
      }
      double ta = (lo - a[k]) * inverse[k], tb = (hi - a[k]) * inverse[k];
      if (ta > tb) std::swap(ta, tb);
      if (ta > t0) t0 = ta;
      if (tb < t1) t1 = tb;
      if (t0 > t1 + 1e-12) return false;
    }
    return true;
  };
  std::array<int, 2 * kMaxDepth + 4> stack;
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!meets(node)) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        if (!visit(order_[i])) return false;
      }
      continue;
    }
    stack[top++] = node.right;
    stack[top++] = node.left;
  }
  return true;
}

bool MeshQuery::segment_hits(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             std::vector<MeshHit>& hits) const {
  hits.clear();
  const Eigen::Vector3d d = b - a;
  const double dd = d.squaredNorm();
  const bool decided = walk_segment(a, b, [&](int f) {
    Eigen::Vector3d point;
    const int crossed = cross_face(f, a, b, point);
    if (crossed < 0) return false;
    if (crossed > 0) hits.push_back({point, dd > 0.0 ? (point - a).dot(d) / dd : 0.0, f});
    return true;
  });
  if (!decided) {
    hits.clear();
    return false;
  }
  std::sort(hits.begin(), hits.end(), [](const MeshHit& x, const MeshHit& y) {
    return x.t < y.t || (x.t == y.t && x.face < y.face);
  });
  return true;
}

void MeshQuery::segment_faces(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              std::vector<int>& faces) const {
  faces.clear();
  walk_segment(a, b, [&](int f) {
    faces.push_back(f);
    return true;
  });
}

bool MeshQuery::first_hit(const Eigen::Vector3d& a, const Eigen::Vector3d& b, MeshHit& hit,
                          bool& found) const {
  const Eigen::Vector3d d = b - a;
  const double dd = d.squaredNorm();
  found = false;
  return walk_segment(a, b, [&](int f) {
    Eigen::Vector3d point;
    const int crossed = cross_face(f, a, b, point);
    if (crossed < 0) {
      found = false;
      return false;
    }
    if (crossed > 0) {
      const double t = dd > 0.0 ? (point - a).dot(d) / dd : 0.0;
      if (!found || t < hit.t || (t == hit.t && f < hit.face)) hit = {point, t, f};
      found = true;
    }
    return true;
  });
}

}  // namespace workspan
