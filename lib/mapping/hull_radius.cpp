// SPDX-License-Identifier: GPL-3.0-or-later
#include "mapping/hull_radius.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "common/error.h"

namespace workspan {
namespace {

constexpr int kCells = 16;        // cells per cube-map face edge
constexpr double kWindow = 45.0;  // beta (M - a.u) beyond this: exp < 3e-20, skipped
constexpr int kBlock = 4;
using Block = Eigen::Array<double, kBlock, 1>;
using ConstBlockMap = Eigen::Map<const Block>;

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

int SmoothHullRadius::cell_of(const Eigen::Vector3d& u) const {
  const Eigen::Vector3d a = u.cwiseAbs();
  int axis = 0;
  if (a(1) > a(axis)) axis = 1;
  if (a(2) > a(axis)) axis = 2;
  const int face = 2 * axis + (u(axis) < 0.0 ? 1 : 0);
  const double inv = 1.0 / a(axis);
  const auto index = [&](double c) {
    const int i = int((c * inv + 1.0) * 0.5 * kCells);
    return std::clamp(i, 0, kCells - 1);
  };
  return (face * kCells + index(u((axis + 1) % 3))) * kCells + index(u((axis + 2) % 3));
}

SmoothHullRadius::SmoothHullRadius(Eigen::MatrixX3d planes, double sharpness, SmoothSide side)
    : planes_(std::move(planes)), beta_(sharpness), side_(side) {
  if (!(beta_ > 0.0) || !std::isfinite(beta_) || planes_.rows() == 0 || !planes_.allFinite()) {
    throw InputError(
        "smooth hull radius: needs at least one finite facet plane and a finite "
        "sharpness > 0");
  }
  const Eigen::Index F = planes_.rows();
  const Eigen::VectorXd norms = planes_.rowwise().norm();
  const int cells = 6 * kCells * kCells;
  first_.resize(std::size_t(cells));
  count_.resize(std::size_t(cells));
  // Every cell's centre direction and chord radius (about its corners and edge midpoints,
  // with a margin), then a_f . c for every facet and cell in one product.
  Eigen::Matrix3Xd centres(3, cells);
  Eigen::VectorXd delta(cells);
  for (int face = 0; face < 6; ++face) {
    for (int i = 0; i < kCells; ++i) {
      for (int j = 0; j < kCells; ++j) {
        const double s0 = -1.0 + 2.0 * i / kCells, s1 = -1.0 + 2.0 * (i + 1) / kCells;
        const double t0 = -1.0 + 2.0 * j / kCells, t1 = -1.0 + 2.0 * (j + 1) / kCells;
        const int cell = (face * kCells + i) * kCells + j;
        const Eigen::Vector3d c = face_direction(face, 0.5 * (s0 + s1), 0.5 * (t0 + t1));
        double d = 0.0;
        for (double x : {s0, 0.5 * (s0 + s1), s1})
          for (double y : {t0, 0.5 * (t0 + t1), t1})
            d = std::max(d, (face_direction(face, x, y) - c).norm());
        centres.col(cell) = c;
        delta(cell) = 1.05 * d;
      }
    }
  }
  const Eigen::MatrixXd dots = planes_ * centres;  // F by cells
  std::vector<int> candidates;
  for (int cell = 0; cell < cells; ++cell) {
    // Facet f matters at u only if a_f.u >= max_g a_g.u - window / beta, so only if
    // (a_f - a_best).u >= -window / beta for the cell centre's best facet; over the cell
    // (|u - c| <= delta) that needs (a_f - a_best).c >= -window / beta - |a_f - a_best| delta.
    // |a_f - a_best| <= |a_f| + |a_best| gives a cheap first test.
    Eigen::Index best = 0;
    const double M = dots.col(cell).maxCoeff(&best);
    const double window = kWindow / beta_;
    const Eigen::RowVector3d a_best = planes_.row(best);
    candidates.clear();
    for (Eigen::Index f = 0; f < F; ++f) {
      const double gap = M - dots(f, cell);  // >= 0
      if (gap > window + (norms(f) + norms(best)) * delta(cell)) continue;
      if (gap <= window + (planes_.row(f) - a_best).norm() * delta(cell))
        candidates.push_back(int(f));
    }
    first_[std::size_t(cell)] = int(ax_.size());
    const std::size_t padded = (candidates.size() + kBlock - 1) / kBlock * kBlock;
    count_[std::size_t(cell)] = int(padded);
    for (std::size_t k = 0; k < padded; ++k) {
      const bool live = k < candidates.size();
      const int f = live ? candidates[k] : candidates[0];
      ax_.push_back(planes_(f, 0));
      ay_.push_back(planes_(f, 1));
      az_.push_back(planes_(f, 2));
      live_.push_back(live ? 1.0 : 0.0);
    }
  }
}

double SmoothHullRadius::inverse_radius(const Eigen::Vector3d& u, Eigen::Vector3d* grad) const {
  const int cell = cell_of(u);
  const std::size_t first = std::size_t(first_[std::size_t(cell)]);
  const std::size_t end = first + std::size_t(count_[std::size_t(cell)]);
  // Padding repeats a live facet, so it never raises the max.
  Block m = Block::Constant(-std::numeric_limits<double>::infinity());
  for (std::size_t k = first; k < end; k += kBlock) {
    const Block d = u.x() * ConstBlockMap(ax_.data() + k) + u.y() * ConstBlockMap(ay_.data() + k) +
                    u.z() * ConstBlockMap(az_.data() + k);
    m = m.max(d);
  }
  const double M = m.maxCoeff();
  Block S = Block::Zero(), gx = Block::Zero(), gy = Block::Zero(), gz = Block::Zero();
  Block T = Block::Zero(), tx = Block::Zero(), ty = Block::Zero(), tz = Block::Zero();
  const bool outer = side_ == SmoothSide::Outer;
  for (std::size_t k = first; k < end; k += kBlock) {
    const Block x = ConstBlockMap(ax_.data() + k), y = ConstBlockMap(ay_.data() + k),
                z = ConstBlockMap(az_.data() + k);
    const Block d = u.x() * x + u.y() * y + u.z() * z - M;  // a_f . u - M <= 0
    const Block w = ConstBlockMap(live_.data() + k) * (beta_ * d).exp();
    S += w;
    gx += w * x;
    gy += w * y;
    gz += w * z;
    if (outer) {  // sum w d and sum w d a, for the Boltzmann average and its gradient
      const Block wd = w * d;
      T += wd;
      tx += wd * x;
      ty += wd * y;
      tz += wd * z;
    }
  }
  const double sum = S.sum();
  const Eigen::Vector3d mean_a = Eigen::Vector3d(gx.sum(), gy.sum(), gz.sum()) / sum;
  if (!outer) {
    if (grad) *grad = mean_a;
    return M + std::log(sum) / beta_;
  }
  // B = M + sum w d / sum w; with p = w / sum w and e = d - mean d:
  // dB/du = sum p a (1 + beta e) = mean_a + beta (sum p d a - mean_d mean_a).
  const double mean_d = T.sum() / sum;
  if (grad) {
    const Eigen::Vector3d mean_da = Eigen::Vector3d(tx.sum(), ty.sum(), tz.sum()) / sum;
    *grad = mean_a + beta_ * (mean_da - mean_d * mean_a);
  }
  return M + mean_d;
}

Eigen::MatrixX3d hull_planes(const TriangleMesh& boundary, const Eigen::Vector3d& origin,
                             const Eigen::Vector3d& scale, double tolerance) {
  const Eigen::MatrixX3d Q =
      (boundary.V.rowwise() - origin.transpose()).array().rowwise() / scale.transpose().array();
  Eigen::MatrixX3d planes(boundary.F.rows(), 3);
  Eigen::Index kept = 0;
  for (Eigen::Index f = 0; f < boundary.F.rows(); ++f) {
    const Eigen::Vector3d a = Q.row(boundary.F(f, 0)), b = Q.row(boundary.F(f, 1)),
                          c = Q.row(boundary.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (!(n.norm() > 1e-14)) continue;  // a degenerate triangle has no plane
    const Eigen::Vector3d unit = n.normalized();
    const double d = unit.dot(a);
    if (!(d > tolerance)) {
      throw InputError("the boundary is not convex about its ray origin: face " +
                       std::to_string(f) +
                       " faces the origin or passes through it; the hull variant of the radial "
                       "model needs a convex boundary (--boundary convex)");
    }
    const Eigen::Vector3d p = unit / d;
    bool seen = false;
    for (Eigen::Index k = 0; k < kept && !seen; ++k)
      seen = (planes.row(k).transpose() - p).norm() <= 1e-11 * p.norm();
    if (!seen) planes.row(kept++) = p.transpose();
  }
  planes.conservativeResize(kept, 3);
  if (kept < 4)
    throw InputError("the boundary has fewer than 4 facet planes; it encloses no volume");
  // Convex: every vertex on the inner side of every plane (a_f . q <= 1).
  const Eigen::MatrixXd side = Q * planes.transpose();
  Eigen::Index v = 0, f = 0;
  const double worst = side.maxCoeff(&v, &f);
  if (worst > 1.0 + 1e3 * tolerance) {
    throw InputError("the boundary is not convex: vertex " + std::to_string(v) +
                     " lies outside the plane of one of its facets; the hull variant of the "
                     "radial model needs a convex boundary (--boundary convex)");
  }
  return planes;
}

}  // namespace workspan
