// SPDX-License-Identifier: GPL-3.0-or-later
#include "mapping/hull_radius.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "common/error.h"
#include "common/format.h"
#include "mapping/hull_simd.h"
#include "mesh/check.h"

namespace workspan {
SmoothHullRadius::SmoothHullRadius(Eigen::MatrixX3d planes, double sharpness, SmoothSide side,
                                   double window, int cells_per_edge)
    : planes_(std::move(planes)),
      beta_(sharpness),
      window_(window),
      cells_per_edge_(cells_per_edge),
      side_(side) {
  if (!(beta_ > 0.0) || !std::isfinite(beta_) || planes_.rows() == 0 || !planes_.allFinite()) {
    throw InputError(
        "smooth hull radius: needs at least one finite facet plane and a finite "
        "sharpness > 0");
  }
  if (cells_per_edge_ != 4 && cells_per_edge_ != 8 && cells_per_edge_ != DirectionCells::kCells)
    throw InputError("smooth hull radius: cells per edge must be 4, 8 or 16");
  if (!(window_ >= 10.0 && window_ <= 50.0)) {
    throw InputError("smooth hull radius: the window " + std::to_string(window_) +
                     " must lie in [10, 50]");
  }
  // Facet f matters at u only if a_f.u >= max_g a_g.u - window / beta, so only if
  // (a_f - a_best).u >= -window / beta for the best facet at a cell's centre c; over the cell
  // (|u - c| <= delta) that needs gap = (a_best - a_f).c <= window / beta + |a_f - a_best| delta.
  // Coarse maps first, the coarsest over every facet; then each finer cell over the list of the
  // coarser cell that holds it (whatever can matter in a cell can in every cell holding it).
  const double span = window_ / beta_;
  const Eigen::Index F = planes_.rows();
  const std::size_t nf = std::size_t(F);
  std::vector<double> px(nf), py(nf), pz(nf), n2(nf);
  for (Eigen::Index f = 0; f < F; ++f) {
    px[std::size_t(f)] = planes_(f, 0);
    py[std::size_t(f)] = planes_(f, 1);
    pz[std::size_t(f)] = planes_(f, 2);
    n2[std::size_t(f)] = planes_.row(f).squaredNorm();
  }
  std::vector<double> dots;
  std::vector<std::pair<double, int>> kept;
  const auto select = [&](const std::vector<int>& pool, const Eigen::Vector3d& c, double delta,
                          bool sorted, std::vector<int>& out) {
    dots.resize(pool.size());
    double M = -std::numeric_limits<double>::infinity();
    std::size_t best = 0;
    for (std::size_t k = 0; k < pool.size(); ++k) {
      const std::size_t f = std::size_t(pool[k]);
      dots[k] = px[f] * c.x() + py[f] * c.y() + pz[f] * c.z();
      if (dots[k] > M) M = dots[k], best = f;
    }
    const double bx = px[best], by = py[best], bz = pz[best], b2 = n2[best], d2 = delta * delta;
    kept.clear();
    for (std::size_t k = 0; k < pool.size(); ++k) {
      const std::size_t f = std::size_t(pool[k]);
      const double over = M - dots[k] - span;
      if (over > 0.0 &&
          over * over > (n2[f] + b2 - 2.0 * (px[f] * bx + py[f] * by + pz[f] * bz)) * d2)
        continue;
      kept.emplace_back(M - dots[k], int(f));
    }
    if (sorted) std::sort(kept.begin(), kept.end());  // nearest first
    out.resize(kept.size());
    for (std::size_t k = 0; k < kept.size(); ++k) out[k] = kept[k].second;
  };
  // Coarse maps of 4 and 8 cells per face edge narrow the pool for the finer ones; the last
  // level (cells_per_edge) keeps its lists, sorted.
  static const DirectionCells coarse4 = DirectionCells::build(4),
                              coarse8 = DirectionCells::build(8);
  const DirectionCells& fine = DirectionCells::get();
  const DirectionCells* levels[3] = {&coarse4, &coarse8, &fine};
  const int per_edge[3] = {4, 8, DirectionCells::kCells};
  std::vector<std::vector<int>> pools(1), candidates;
  pools[0].resize(std::size_t(planes_.rows()));
  for (std::size_t f = 0; f < pools[0].size(); ++f) pools[0][f] = int(f);
  for (int level = 0; level < 3; ++level) {
    const DirectionCells& map = *levels[level];
    const bool last = per_edge[level] == cells_per_edge_;
    candidates.assign(std::size_t(map.radius.size()), {});
    for (Eigen::Index cell = 0; cell < map.radius.size(); ++cell) {
      const Eigen::Vector3d c = map.centres.col(cell);
      const std::size_t parent =
          level == 0 ? 0 : std::size_t(DirectionCells::cell_of(c, per_edge[level - 1]));
      select(pools[parent], c, map.radius(cell), last, candidates[std::size_t(cell)]);
    }
    if (last) break;
    pools.swap(candidates);
  }
  cells_ = CellLists(planes_, candidates);
}

double SmoothHullRadius::inverse_radius(const Eigen::Vector3d& u, Eigen::Vector3d* grad) const {
  const std::size_t cell = std::size_t(DirectionCells::cell_of(u, cells_per_edge_));
  const std::size_t first = std::size_t(cells_.first[cell]);
  const std::size_t count = std::size_t(cells_.count[cell]);
  const bool outer = side_ == SmoothSide::Outer;
  const double direction[3] = {u.x(), u.y(), u.z()};
  double sums[8];
  // M, and the sums of w = exp(beta (a.u - M)) (and of w (a.u - M)) over the cell's facets.
  const double M = simd::hull_sums(cells_.x.data() + first, cells_.y.data() + first,
                                   cells_.z.data() + first, count, std::size_t(cells_.live[cell]),
                                   direction, beta_, window_, outer, sums);
  const double sum = sums[0];
  const Eigen::Vector3d mean_a = Eigen::Vector3d(sums[1], sums[2], sums[3]) / sum;
  if (!outer) {
    if (grad) *grad = mean_a;
    return M + std::log(sum) / beta_;
  }
  // B = M + sum w d / sum w; with p = w / sum w and e = d - mean d:
  // dB/du = sum p a (1 + beta e) = mean_a + beta (sum p d a - mean_d mean_a).
  const double mean_d = sums[4] / sum;
  if (grad) {
    const Eigen::Vector3d mean_da = Eigen::Vector3d(sums[5], sums[6], sums[7]) / sum;
    *grad = mean_a + beta_ * (mean_da - mean_d * mean_a);
  }
  return M + mean_d;
}

namespace {

// Plane-vertex pairs up to which hull_planes also tests every vertex against every plane
// (about 0.1 s); above it, the edges and the solid angle alone.
constexpr double kGlobalConvexityPairs = 2e8;

}  // namespace

Eigen::MatrixX3d face_planes(const Eigen::MatrixX3d& Q, const Eigen::MatrixX3i& F,
                             Eigen::VectorXd& offsets) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  Eigen::MatrixX3d planes(F.rows(), 3);
  offsets.resize(F.rows());
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = Q.row(F(f, 0)), b = Q.row(F(f, 1)), c = Q.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (!(n.norm() > 1e-14)) {  // a degenerate triangle has no plane
      planes.row(f).setConstant(nan);
      offsets(f) = nan;
      continue;
    }
    const Eigen::Vector3d unit = n.normalized();
    offsets(f) = unit.dot(a);
    planes.row(f) = (unit / offsets(f)).transpose();
  }
  return planes;
}

Eigen::MatrixX3d hull_planes(const TriangleMesh& boundary, const Eigen::Vector3d& origin,
                             const Eigen::Vector3d& scale, double tolerance) {
  const Eigen::MatrixX3d Q =
      (boundary.V.rowwise() - origin.transpose()).array().rowwise() / scale.transpose().array();
  const Eigen::Index F = boundary.F.rows();
  Eigen::VectorXd offsets;
  const Eigen::MatrixX3d all = face_planes(Q, boundary.F, offsets);
  std::vector<Eigen::Index> faces;  // the faces with a plane
  faces.reserve(std::size_t(F));
  std::vector<bool> has_plane(std::size_t(F), false);
  for (Eigen::Index f = 0; f < F; ++f) {
    const double d = offsets(f);
    if (std::isnan(d)) continue;  // a degenerate triangle has no plane
    if (!(d > tolerance)) {
      throw InputError("the boundary is not convex about its ray origin: face " +
                       std::to_string(f) +
                       " faces the origin or passes through it; the hull variant of the "
                       "radial model needs a convex boundary (" +
                       param("boundary.method") + " convex)");
    }
    faces.push_back(f);
    has_plane[std::size_t(f)] = true;
  }
  // Coplanar triangles give the same plane (to rounding): keep each plane once, at its first
  // face. Sorted by the first coordinate, equal planes lie within the tolerance of each other.
  constexpr double kSame = 1e-11;  // relative
  double largest = 0.0;
  for (Eigen::Index f : faces) largest = std::max(largest, all.row(f).norm());
  std::vector<Eigen::Index> order = faces;
  std::sort(order.begin(), order.end(),
            [&](Eigen::Index i, Eigen::Index j) { return all(i, 0) < all(j, 0); });
  // Union-find over equal planes; each set's root is its first face.
  std::vector<Eigen::Index> root(static_cast<std::size_t>(F));
  for (Eigen::Index f = 0; f < F; ++f) root[std::size_t(f)] = f;
  const auto find = [&](Eigen::Index f) {
    while (root[std::size_t(f)] != f)
      f = root[std::size_t(f)] = root[std::size_t(root[std::size_t(f)])];
    return f;
  };
  for (std::size_t k = 0; k < order.size(); ++k) {
    const Eigen::Index f = order[k];
    for (std::size_t j = k; j-- > 0;) {
      const Eigen::Index g = order[j];
      if (all(f, 0) - all(g, 0) > kSame * largest) break;
      if ((all.row(f) - all.row(g)).norm() <= kSame * all.row(f).norm()) {
        const Eigen::Index a = find(f), b = find(g);
        root[std::size_t(std::max(a, b))] = std::min(a, b);
      }
    }
  }
  Eigen::MatrixX3d planes(Eigen::Index(faces.size()), 3);
  Eigen::Index kept = 0;
  for (Eigen::Index f : faces)
    if (find(f) == f) planes.row(kept++) = all.row(f);
  planes.conservativeResize(kept, 3);
  if (kept < 4)
    throw InputError("the boundary has fewer than 4 facet planes; it encloses no volume");
  const double outside = 1.0 + 1e3 * tolerance;  // a_f . q above this: outside plane f
  const auto not_convex = [&](const std::string& where) {
    return InputError("the boundary is not convex: " + where +
                      "; the hull variant of the radial model needs a convex boundary (" +
                      param("boundary.method") + " convex)");
  };
  // Convex, edge by edge: at every edge the far vertex of each face lies on the inner side of
  // the other face's plane. With every face facing away from the origin (above) and the faces
  // seen from it covering the sphere of directions once (below), that makes the gauge
  // |q| / rho(q / |q|), linear on each face's cone, convex across every wall between two cones,
  // so convex: the boundary is convex (up to the tolerance at each edge).
  for (const EdgeFaces& e : edge_faces(boundary.F)) {
    if (e.count != 2) {
      throw not_convex("an edge has " + std::to_string(e.count) +
                       " faces (the boundary must be closed and manifold)");
    }
    for (const auto& [a, b] : {std::pair{e.first, e.second}, std::pair{e.second, e.first}}) {
      const Eigen::Index f = a / 3, g = b / 3;
      const Eigen::Index far = boundary.F(g, (b % 3 + 2) % 3);  // g's vertex off the edge
      if (has_plane[std::size_t(f)] && all.row(f).dot(Q.row(far)) > outside) {
        throw not_convex("vertex " + std::to_string(far) + " of face " + std::to_string(g) +
                         " lies outside the plane of its neighbour, face " + std::to_string(f));
      }
    }
  }
  // The faces seen from the origin cover the sphere of directions once: their solid angles
  // (Van Oosterom and Strackee) add up to 4 pi, not a multiple (a second shell about the
  // origin, a surface wound twice).
  double solid = 0.0;
  for (Eigen::Index f = 0; f < F; ++f) {
    const Eigen::Vector3d a = Q.row(boundary.F(f, 0)), b = Q.row(boundary.F(f, 1)),
                          c = Q.row(boundary.F(f, 2));
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    solid += 2.0 * std::atan2(a.dot(b.cross(c)),
                              la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la);
  }
  if (!(std::abs(solid / (4.0 * std::numbers::pi) - 1.0) < 1e-6)) {
    throw not_convex("seen from its ray origin it covers the directions " +
                     format_g(solid / (4.0 * std::numbers::pi)) + " times, not once");
  }
  // Every vertex on the inner side of every plane, where that is cheap: what the edges above
  // imply, without their tolerance adding up over many small faces. Plane by plane, not as one
  // #V by #F product (megabytes of fresh pages for a dense hull).
  if (double(kept) * double(Q.rows()) <= kGlobalConvexityPairs) {
    Eigen::Index v = 0;
    double worst = -std::numeric_limits<double>::infinity();
    for (Eigen::Index f = 0; f < kept; ++f) {
      const double ax = planes(f, 0), ay = planes(f, 1), az = planes(f, 2);
      for (Eigen::Index i = 0; i < Q.rows(); ++i) {
        const double side = ax * Q(i, 0) + ay * Q(i, 1) + az * Q(i, 2);
        if (side > worst) worst = side, v = i;
      }
    }
    if (worst > outside) {
      throw not_convex("vertex " + std::to_string(v) +
                       " lies outside the plane of one of its facets");
    }
  }
  return planes;
}

}  // namespace workspan
