// SPDX-License-Identifier: GPL-3.0-or-later
#include "landmarks/ray_cast.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "common/error.h"
#include "mesh/exact/exact_crossings.h"
#include "mesh/query.h"

namespace workspan {

namespace {

// The point of triangle (a, b, c) closest to p (Ericson, Real-Time Collision Detection,
// 5.1.5: Voronoi regions of the corners, then the edges, then the face).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Maximise c . x subject to A x <= b, x >= 0, where b >= 0 (so x = 0 is feasible) and the
// problem is bounded: the simplex method on the condensed (Tucker) tableau, x_B = b - A x_N,
// with Bland's rule, which cannot cycle on the ties a symmetric boundary produces. Every
// iterate is feasible, so stopping at `max_pivots` still returns a feasible x.
Eigen::VectorXd simplex_maximise(Eigen::MatrixXd A, Eigen::VectorXd b, Eigen::VectorXd c,
                                 int max_pivots) {
  const Eigen::Index m = A.rows(), n = A.cols();
  std::vector<Eigen::Index> basic(static_cast<std::size_t>(m));
  std::vector<Eigen::Index> nonbasic(static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j) nonbasic[static_cast<std::size_t>(j)] = j;
  for (Eigen::Index i = 0; i < m; ++i) basic[static_cast<std::size_t>(i)] = n + i;
  constexpr double eps = 1e-13;
  for (int pivot = 0; pivot < max_pivots; ++pivot) {
    Eigen::Index e = -1;  // entering: the lowest-numbered variable that raises the objective
    for (Eigen::Index j = 0; j < n; ++j) {
      if (c(j) > eps && (e < 0 || nonbasic[static_cast<std::size_t>(j)] <
                                      nonbasic[static_cast<std::size_t>(e)])) {
        e = j;
      }
    }
    if (e < 0) break;     // optimal
    Eigen::Index r = -1;  // leaving: smallest ratio, ties to the lowest-numbered variable
    double best = 0.0;
    for (Eigen::Index i = 0; i < m; ++i) {
      if (!(A(i, e) > eps)) continue;
      const double ratio = b(i) / A(i, e);
      if (r < 0 || ratio < best ||
          (ratio == best &&
           basic[static_cast<std::size_t>(i)] < basic[static_cast<std::size_t>(r)])) {
        r = i;
        best = ratio;
      }
    }
    if (r < 0) break;  // unbounded: not for the bounded problems of this file
    const double p = A(r, e);
    A.row(r) /= p;
    A(r, e) = 1.0 / p;
    b(r) /= p;
    for (Eigen::Index i = 0; i < m; ++i) {
      const double f = A(i, e);
      if (i == r || f == 0.0) continue;
      A.row(i) -= f * A.row(r);
      A(i, e) = -f * A(r, e);
      b(i) = std::max(b(i) - f * b(r), 0.0);  // feasibility, against rounding
    }
    const double f = c(e);
    c -= f * A.row(r).transpose();
    c(e) = -f * A(r, e);
    std::swap(basic[static_cast<std::size_t>(r)], nonbasic[static_cast<std::size_t>(e)]);
  }
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 0; i < m; ++i) {
    if (basic[static_cast<std::size_t>(i)] < n) x(basic[static_cast<std::size_t>(i)]) = b(i);
  }
  return x;
}

// The triangles of a boundary as plain arrays, for deepest_point(): corners, unit normals
// (outward when the mesh is consistently outward or inward oriented), and a bounding ball
// (centroid, radius) per triangle to skip far ones cheaply.
struct TriangleArrays {
  Eigen::MatrixX3d a, b, c, normal, centroid;
  Eigen::VectorXd reach;
};

}  // namespace

struct BoundaryRayCaster::Impl {
  explicit Impl(MeshQuery q) : query(std::move(q)), exact(query.mesh()) {}
  // Segment crossings: decided in double precision where that is certain (mesh/query.h),
  // and every distance; exact predicates (mesh/exact/exact_crossings.h) answer only the
  // undecided crossings.
  MeshQuery query;
  ExactCrossings exact;
  double size = 1.0;  // bounding-box diagonal, for tolerances and the inside rays
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  // bounding box
  TriangleArrays arrays;

  // Sorted distances along origin + t u, t in [0, length], of the distinct crossings.
  std::vector<double> crossings(const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                                double length) const;
};

namespace {
const MeshQueryOptions kCasterQuery{false, "the boundary mesh"};  // any mesh: no check here
}  // namespace

BoundaryRayCaster::BoundaryRayCaster(const TriangleMesh& boundary)
    : BoundaryRayCaster(MeshQuery(boundary, kCasterQuery)) {}

BoundaryRayCaster::BoundaryRayCaster(const MeshQuery& world, const Eigen::Vector3d& centre,
                                     const Eigen::Vector3d& scale)
    : BoundaryRayCaster(world.in_frame(centre, scale, kCasterQuery)) {}

BoundaryRayCaster::BoundaryRayCaster(MeshQuery query) : impl_(new Impl(std::move(query))) {
  const TriangleMesh& boundary = impl_->query.mesh();
  const std::vector<Eigen::Index>& faces = impl_->exact.faces();  // of non-zero area
  impl_->lo = boundary.V.colwise().minCoeff();
  impl_->hi = boundary.V.colwise().maxCoeff();
  impl_->size = (impl_->hi - impl_->lo).norm();
  const auto n = static_cast<Eigen::Index>(faces.size());
  TriangleArrays& t = impl_->arrays;
  t.a.resize(n, 3);
  t.b.resize(n, 3);
  t.c.resize(n, 3);
  t.normal.resize(n, 3);
  double volume6 = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index f = faces[static_cast<std::size_t>(i)];
    const Eigen::Vector3d a = boundary.V.row(boundary.F(f, 0)).transpose(),
                          b = boundary.V.row(boundary.F(f, 1)).transpose(),
                          c = boundary.V.row(boundary.F(f, 2)).transpose();
    t.a.row(i) = a.transpose();
    t.b.row(i) = b.transpose();
    t.c.row(i) = c.transpose();
    t.normal.row(i) = (b - a).cross(c - a).normalized().transpose();
    volume6 += (a - impl_->lo).dot((b - impl_->lo).cross(c - impl_->lo));
  }
  if (volume6 < 0.0) t.normal = -t.normal;  // an inward-oriented mesh
  t.centroid = (t.a + t.b + t.c) / 3.0;
  t.reach = (t.a - t.centroid)
                .rowwise()
                .norm()
                .cwiseMax((t.b - t.centroid).rowwise().norm())
                .cwiseMax((t.c - t.centroid).rowwise().norm());
}

BoundaryRayCaster::~BoundaryRayCaster() = default;
BoundaryRayCaster::BoundaryRayCaster(BoundaryRayCaster&&) noexcept = default;
BoundaryRayCaster& BoundaryRayCaster::operator=(BoundaryRayCaster&&) noexcept = default;

std::vector<double> BoundaryRayCaster::Impl::crossings(const Eigen::Vector3d& origin,
                                                       const Eigen::Vector3d& u,
                                                       double length) const {
  const Eigen::Vector3d end = origin + length * u;
  std::vector<double> t;
  std::vector<MeshHit> decided;
  if (query.segment_hits(origin, end, decided)) {
    // The same crossings and points as CGAL's (mesh/query.h); a degenerate face is never one.
    t.reserve(decided.size());
    for (const MeshHit& h : decided) t.push_back((h.point - origin).dot(u));
  } else {
    exact.crossing_distances(origin, u, length, t);  // a stretch in a face's plane: its far end
  }
  std::sort(t.begin(), t.end());
  // A crossing through an edge or a vertex is reported by every triangle there: count
  // crossings closer than a tiny fraction of the boundary's size as one (each keeps the
  // farthest of its distances).
  const double merge = 1e-9 * size;
  std::vector<double> distinct;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (i == 0 || t[i] - t[i - 1] > merge) {
      distinct.push_back(t[i]);
    } else {
      distinct.back() = t[i];
    }
  }
  return distinct;
}

RayHit BoundaryRayCaster::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                               double length) const {
  const std::vector<double> t = impl_->crossings(origin, u, length);
  RayHit result;
  if (t.empty()) return result;
  result.crossings = static_cast<int>(t.size());
  result.hit = true;
  result.point = origin + t.back() * u;
  return result;
}

bool BoundaryRayCaster::contains(const Eigen::Vector3d& p) const {
  // Three directions with irrational-looking components: no axis, no diagonal.
  static const Eigen::Vector3d directions[3] = {
      Eigen::Vector3d(0.5773502691896258, 0.6172133998483676, 0.5345224838248488).normalized(),
      Eigen::Vector3d(-0.7071067811865476, 0.2672612419124244, 0.6546536707079771).normalized(),
      Eigen::Vector3d(0.1961161351381840, -0.9128709291752768, -0.3577708763999664).normalized()};
  const double length = 4.0 * impl_->size + 1.0;
  int votes = 0;
  for (const Eigen::Vector3d& u : directions) {
    const RayHit h = cast(p, u, length);
    if (h.crossings % 2 == 1) ++votes;
  }
  return votes >= 2;
}

double BoundaryRayCaster::squared_distance(const Eigen::Vector3d& p) const {
  return impl_->query.squared_distance(p);
}

Eigen::Vector3d BoundaryRayCaster::closest_point(const Eigen::Vector3d& p) const {
  return impl_->query.closest_point(p);
}

RayCast cast_rays(const BoundaryRayCaster& caster, const Eigen::Vector3d& origin,
                  const Eigen::MatrixX3d& D, double length) {
  RayCast r;
  r.points.resize(D.rows(), 3);
  r.crossings.resize(static_cast<std::size_t>(D.rows()));
  for (Eigen::Index j = 0; j < D.rows(); ++j) {
    const RayHit h = caster.cast(origin, D.row(j).transpose(), length);
    r.points.row(j) = h.hit ? h.point.transpose() : origin.transpose();
    r.crossings[static_cast<std::size_t>(j)] = h.crossings;
    if (!h.hit) r.misses.push_back(static_cast<int>(j));
  }
  return r;
}

InteriorOrigin interior_origin(const BoundaryRayCaster& caster, const Eigen::MatrixX3d& V,
                               const Eigen::Vector3d& preferred, int grid) {
  InteriorOrigin o;
  const Eigen::Vector3d lo = V.colwise().minCoeff();
  const Eigen::Vector3d hi = V.colwise().maxCoeff();
  // Inside and off the surface: a median on a face or an edge (a box with one face finely
  // split) counts as inside, but rays cast from it start on the boundary.
  const double clearance = 1e-9 * (hi - lo).norm();
  if (caster.contains(preferred) && caster.squared_distance(preferred) > clearance * clearance) {
    o.point = preferred;
    return o;
  }
  o.moved = true;
  double best = -1.0;
  for (int i = 0; i < grid; ++i) {
    for (int j = 0; j < grid; ++j) {
      for (int k = 0; k < grid; ++k) {
        // Cell centres, so no candidate sits on the bounding box (or on a box-shaped
        // boundary's faces).
        const Eigen::Vector3d f((i + 0.5) / grid, (j + 0.5) / grid, (k + 0.5) / grid);
        const Eigen::Vector3d c = lo + f.cwiseProduct(hi - lo);
        if (!caster.contains(c)) continue;
        ++o.candidates_inside;
        const double d2 = caster.squared_distance(c);
        if (d2 > best) {
          best = d2;
          o.point = c;
        }
      }
    }
  }
  if (o.candidates_inside == 0) {
    throw ComputeError(
        "no interior point found for the landmark rays: the boundary is thinner than a " +
        std::to_string(grid) + "^3 grid over its bounding box; check that it is a closed solid");
  }
  return o;
}

namespace {

// One seed of deepest_point() refined by sequential linear programming (see ray_cast.h).
struct Refined {
  Eigen::Vector3d point;
  double radius;
  int iterations;
};

// A lower bound of the distance to one triangle near p, linear in the step s:
// d_t(p + s) >= value + gradient . s.
struct LinearBound {
  Eigen::Vector3d gradient;
  double value;
};

// The step s, |s_i| <= trust, that maximises min over the bounds (the model's optimum), and
// the model's value there. Variables s+ (3), s- (3) and rho, all >= 0, s = s+ - s-:
// maximise rho subject to rho - g . s <= value for every bound and s+_i, s-_i <= trust.
std::pair<Eigen::Vector3d, double> model_step(const std::vector<LinearBound>& bounds,
                                              double trust) {
  // Constraint generation: most bounds never bind, so solve with the lowest ones at p, add
  // those the solution violates, and solve again. The final solution satisfies every bound
  // and is optimal for a subset of them, hence optimal.
  const std::size_t m = bounds.size();
  std::vector<std::size_t> order(m);
  for (std::size_t k = 0; k < m; ++k) order[k] = k;
  const std::size_t first = std::min<std::size_t>(m, 24);
  std::partial_sort(
      order.begin(), order.begin() + static_cast<std::ptrdiff_t>(first), order.end(),
      [&](std::size_t x, std::size_t y) { return bounds[x].value < bounds[y].value; });
  std::vector<std::size_t> active(order.begin(),
                                  order.begin() + static_cast<std::ptrdiff_t>(first));
  std::vector<char> used(m, 0);
  for (std::size_t k : active) used[k] = 1;
  Eigen::VectorXd objective = Eigen::VectorXd::Zero(7);
  objective(6) = 1.0;
  std::vector<std::pair<double, std::size_t>> violated;
  while (true) {
    const auto rows = static_cast<Eigen::Index>(active.size());
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows + 6, 7);
    Eigen::VectorXd rhs(rows + 6);
    for (Eigen::Index k = 0; k < rows; ++k) {
      const LinearBound& b = bounds[active[static_cast<std::size_t>(k)]];
      A.block<1, 3>(k, 0) = -b.gradient.transpose();
      A.block<1, 3>(k, 3) = b.gradient.transpose();
      A(k, 6) = 1.0;
      rhs(k) = b.value;
    }
    for (int i = 0; i < 6; ++i) {
      A(rows + i, i) = 1.0;
      rhs(rows + i) = trust;
    }
    const Eigen::VectorXd x =
        simplex_maximise(std::move(A), std::move(rhs), objective, 50 * static_cast<int>(rows + 13));
    const Eigen::Vector3d step = x.head<3>() - x.segment<3>(3);
    const double rho = x(6);
    violated.clear();
    for (std::size_t k = 0; k < m; ++k) {
      if (used[k]) continue;
      const double slack = bounds[k].value + bounds[k].gradient.dot(step) - rho;
      if (slack < -1e-15 * (1.0 + std::abs(rho))) violated.emplace_back(slack, k);
    }
    if (violated.empty()) return {step, rho};
    const std::size_t add = std::min<std::size_t>(violated.size(), 16);
    std::partial_sort(violated.begin(), violated.begin() + static_cast<std::ptrdiff_t>(add),
                      violated.end());
    for (std::size_t i = 0; i < add; ++i) {
      used[violated[i].second] = 1;
      active.push_back(violated[i].second);
    }
  }
}

Refined refine_deepest(const BoundaryRayCaster& caster, const TriangleArrays& tri,
                       const Eigen::Vector3d& seed, double trust, double gain_tolerance,
                       int max_iterations) {
  Refined out{seed, std::sqrt(caster.squared_distance(seed)), 0};
  const double sqrt3 = std::sqrt(3.0);
  // Two lower bounds per triangle, both valid everywhere: the tangent d + g . s of the
  // convex d_t (g the unit vector from t's closest point q to p), tight at p; and the
  // signed distance to t's plane, n . (a - p) - n . s (never more than d_t). The tangent
  // of a triangle whose closest point lies on an edge tilts, and on a convex boundary
  // (a hull: many thin triangles) its steps zigzag, while the planes make the model exact
  // there. The mixed model takes a triangle's plane when it is no nearer than r at p (so
  // the model stays tight at p) and its tangent otherwise; but a plane can also block a
  // free direction of a non-convex boundary, so the tangent model is solved as well and
  // the step that goes deeper in truth is taken. The refinement stops when neither gains,
  // i.e. where the tangent model (exact to first order) says p is a local maximum.
  std::vector<LinearBound> tangents, mixed;
  // The true depth after a model's step; -1 when the model promises no gain or the step
  // fails (rounding: the bound no longer holds; the model keeps the segment inside, check).
  struct Candidate {
    Eigen::Vector3d step;
    double radius;
  };
  const auto try_step = [&](const std::pair<Eigen::Vector3d, double>& m) {
    Candidate c{m.first, -1.0};
    if (!(m.second - out.radius > gain_tolerance)) return c;
    const Eigen::Vector3d next = out.point + m.first;
    const double radius = std::sqrt(caster.squared_distance(next));
    if (radius > out.radius && caster.contains(next)) c.radius = radius;
    return c;
  };
  while (out.iterations < max_iterations) {
    ++out.iterations;
    const Eigen::Vector3d p = out.point;
    // Only triangles within r + 2 sqrt(3) trust of p can bind inside the trust box: the
    // model cannot rise above r + sqrt(3) trust there, nor a far triangle's bound fall
    // below d_t - sqrt(3) trust.
    const double reach_limit = out.radius + 2.0 * sqrt3 * trust;
    tangents.clear();
    mixed.clear();
    for (Eigen::Index t = 0; t < tri.a.rows(); ++t) {
      if ((tri.centroid.row(t).transpose() - p).norm() - tri.reach(t) > reach_limit) continue;
      const Eigen::Vector3d a = tri.a.row(t).transpose();
      const Eigen::Vector3d q =
          closest_on_triangle(p, a, tri.b.row(t).transpose(), tri.c.row(t).transpose());
      const double d = (p - q).norm();
      if (d > reach_limit) continue;
      const LinearBound tangent{d > 0.0 ? Eigen::Vector3d((p - q) / d) : Eigen::Vector3d::Zero(),
                                d};
      tangents.push_back(tangent);
      const Eigen::Vector3d n = tri.normal.row(t).transpose();
      const double plane = n.dot(a - p);
      mixed.push_back(plane >= out.radius ? LinearBound{-n, plane} : tangent);
    }
    const Candidate c1 = try_step(model_step(mixed, trust));
    const Candidate c2 = try_step(model_step(tangents, trust));
    const Candidate& c = c1.radius >= c2.radius ? c1 : c2;
    if (!(c.radius > out.radius)) break;
    // A step to the trust box's wall may go farther next time.
    if (c.step.cwiseAbs().maxCoeff() >= (1.0 - 1e-9) * trust) trust *= 2.0;
    out.point += c.step;
    out.radius = c.radius;
  }
  return out;
}

}  // namespace

DeepestPoint deepest_point(const BoundaryRayCaster& caster, const DeepestPointOptions& o) {
  if (o.grid < 2) {
    throw InputError("deepest point: grid " + std::to_string(o.grid) + " is too coarse; use >= 2");
  }
  if (o.seeds < 1) {
    throw InputError("deepest point: seeds " + std::to_string(o.seeds) + " must be >= 1");
  }
  if (!(o.tolerance > 0.0) || o.max_iterations < 1) {
    throw InputError("deepest point: tolerance must be > 0 and max_iterations >= 1");
  }
  const BoundaryRayCaster::Impl& im = *caster.impl_;
  const int n = o.grid;
  const Eigen::Vector3d cell = (im.hi - im.lo) / n;
  const double extent = (im.hi - im.lo).maxCoeff();
  const auto index = [n](int i, int j, int k) {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(n) +
            static_cast<std::size_t>(j)) *
               static_cast<std::size_t>(n) +
           static_cast<std::size_t>(i);
  };
  const auto centre = [&](int i, int j, int k) {
    return Eigen::Vector3d(im.lo + Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5).cwiseProduct(cell));
  };
  // 1. Coarse: lines along x, y and z through the cell centres. Along a line the crossings
  //    give each cell's parity (inside or not) and its clearance along the line, the
  //    distance to the nearest crossing either way. A cell is inside when two of its three
  //    lines say so (a line that grazes an edge may get its parity wrong), and its depth
  //    is its smallest clearance: an upper bound of its distance to the surface, concave
  //    inside a convex boundary like the distance itself, and far cheaper to find (3 n^2
  //    ray casts instead of n^3 distance queries). -1 outside.
  const std::size_t cells =
      static_cast<std::size_t>(n) * static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  std::vector<int> votes(cells, 0);
  std::vector<double> depth(cells, std::numeric_limits<double>::infinity());
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, w = (axis + 2) % 3;
    const Eigen::Vector3d direction = Eigen::Vector3d::Unit(axis);
    const double pad = 0.5 * cell(axis) + 1e-3 * extent;  // start and end outside the box
    const double length = (im.hi(axis) - im.lo(axis)) + 2.0 * pad;
    for (int b = 0; b < n; ++b) {
      for (int c = 0; c < n; ++c) {
        std::array<int, 3> at{};
        at[static_cast<std::size_t>(u)] = b;
        at[static_cast<std::size_t>(w)] = c;
        Eigen::Vector3d start = centre(at[0], at[1], at[2]);
        start(axis) = im.lo(axis) - pad;
        const std::vector<double> t = im.crossings(start, direction, length);
        std::size_t passed = 0;
        for (int a = 0; a < n; ++a) {
          at[static_cast<std::size_t>(axis)] = a;
          const double ta = centre(at[0], at[1], at[2])(axis) - start(axis);
          while (passed < t.size() && t[passed] < ta) ++passed;
          if (passed % 2 == 0) continue;
          const std::size_t cell_index = index(at[0], at[1], at[2]);
          ++votes[cell_index];
          const double ahead = passed < t.size() ? t[passed] - ta : length;
          depth[cell_index] = std::min({depth[cell_index], ta - t[passed - 1], ahead});
        }
      }
    }
  }
  for (std::size_t i = 0; i < cells; ++i) {
    if (votes[i] < 2) depth[i] = -1.0;
  }
  // Seeds: inside cells at least as clear as each of their 26 neighbours, clearest first.
  std::vector<std::size_t> seeds;
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const double d = depth[index(i, j, k)];
        if (d < 0.0) continue;
        bool peak = true;
        for (int dk = -1; dk <= 1 && peak; ++dk) {
          for (int dj = -1; dj <= 1 && peak; ++dj) {
            for (int di = -1; di <= 1 && peak; ++di) {
              const int ii = i + di, jj = j + dj, kk = k + dk;
              if (ii < 0 || jj < 0 || kk < 0 || ii >= n || jj >= n || kk >= n) continue;
              if (depth[index(ii, jj, kk)] > d) peak = false;
            }
          }
        }
        if (peak) seeds.push_back(index(i, j, k));
      }
    }
  }
  if (seeds.empty()) {
    throw ComputeError(
        "no interior point found for the deepest point: the boundary is thinner than a " +
        std::to_string(n) + "^3 grid over its bounding box; check that it is a closed solid");
  }
  std::stable_sort(seeds.begin(), seeds.end(),
                   [&](std::size_t x, std::size_t y) { return depth[x] > depth[y]; });

  // A seed is skipped when an earlier maximum is reachable from it without descending:
  // samples along the straight path, closer together than twice the seed's depth d0, all
  // at least d0 from the surface (their balls overlap, so the path stays inside). On a
  // convex boundary the distance is concave, so every seed passes and only one is refined.
  std::vector<Refined> found;
  const auto reaches_found = [&](const Eigen::Vector3d& p, double d0) {
    for (const Refined& f : found) {
      if (f.radius < d0) continue;
      const double length = (f.point - p).norm();
      if (length < f.radius) return true;
      const int steps = static_cast<int>(std::ceil(length / (1.9 * d0)));
      if (steps > 16) continue;
      bool level = true;
      for (int k = 1; k < steps && level; ++k) {
        const Eigen::Vector3d x = p + (static_cast<double>(k) / steps) * (f.point - p);
        level = caster.squared_distance(x) >= d0 * d0 * (1.0 - 1e-9);
      }
      if (level) return true;
    }
    return false;
  };
  DeepestPoint best;
  best.radius = -1.0;
  const double trust = cell.maxCoeff();
  const double gain_tolerance = 1e-3 * o.tolerance * extent;
  for (std::size_t s : seeds) {
    if (best.seeds >= o.seeds) break;
    const int i = static_cast<int>(s % static_cast<std::size_t>(n));
    const int j = static_cast<int>((s / static_cast<std::size_t>(n)) % static_cast<std::size_t>(n));
    const int k = static_cast<int>(s / (static_cast<std::size_t>(n) * static_cast<std::size_t>(n)));
    const Eigen::Vector3d p = centre(i, j, k);
    if (!caster.contains(p)) continue;  // lines that grazed edges
    if (reaches_found(p, std::sqrt(caster.squared_distance(p)))) continue;  // the same basin
    const Refined r = refine_deepest(caster, im.arrays, p, trust, gain_tolerance, o.max_iterations);
    found.push_back(r);
    ++best.seeds;
    best.iterations += r.iterations;
    if (r.radius > best.radius) {
      best.point = r.point;
      best.radius = r.radius;
    }
  }
  if (best.seeds == 0) {
    throw ComputeError(
        "no interior point found for the deepest point: no grid candidate is inside; check "
        "that the boundary is a closed solid");
  }
  return best;
}

double surface_distance(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)).transpose();
    const Eigen::Vector3d b = mesh.V.row(mesh.F(f, 1)).transpose();
    const Eigen::Vector3d c = mesh.V.row(mesh.F(f, 2)).transpose();
    best = std::min(best, (closest_on_triangle(p, a, b, c) - p).squaredNorm());
  }
  return std::sqrt(best);
}

StarShapedCheck check_star_shaped(const BoundaryRayCaster& caster, const Eigen::Vector3d& origin,
                                  const Eigen::MatrixX3d& D, double length) {
  StarShapedCheck s;
  s.origin_inside = caster.contains(origin);
  const RayCast cast = cast_rays(caster, origin, D, length);
  s.crossings = cast.crossings;
  s.misses = cast.misses;
  for (std::size_t j = 0; j < s.crossings.size(); ++j) {
    if (s.crossings[j] > 1) s.multiple.push_back(static_cast<int>(j));
  }
  s.star_shaped = s.origin_inside && s.multiple.empty() && s.misses.empty();
  return s;
}

}  // namespace workspan
