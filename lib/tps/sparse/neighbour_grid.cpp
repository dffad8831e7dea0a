// SPDX-License-Identifier: GPL-3.0-or-later
#include "tps/sparse/neighbour_grid.h"

#include <cassert>
#include <numeric>

#include "common/error.h"

namespace workspan {

NeighbourGrid::NeighbourGrid(const Eigen::MatrixX3d& P, double radius) {
  assert(radius > 0.0 && std::isfinite(radius));
  const Eigen::Index n = P.rows();
  if (n == 0) return;
  origin_ = P.colwise().minCoeff().transpose();
  const Eigen::Vector3d extent = P.colwise().maxCoeff().transpose() - origin_;
  // A NaN or Inf coordinate, or a span past the largest double, has no grid (the loop below
  // would never end).
  if (!P.allFinite() || !extent.allFinite()) {
    throw InputError(
        "neighbour grid: the points span a box that is not finite (a NaN or Inf coordinate, or "
        "coordinates too far apart for a double); remove those points");
  }

  // Cells no smaller than the radius; grow them when a tiny radius over a large box would
  // need far more cells than points (memory), since a bigger cell only costs extra distance
  // tests, never a missed neighbour.
  const double max_cells = 8.0 * static_cast<double>(n) + 64.0;
  cell_ = radius;
  for (;;) {
    double cells = 1.0;
    for (int a = 0; a < 3; ++a) cells *= std::floor(extent[a] / cell_) + 1.0;
    if (cells <= max_cells) break;
    cell_ *= 1.25;
  }
  for (int a = 0; a < 3; ++a) dims_[a] = static_cast<int>(std::floor(extent[a] / cell_)) + 1;
  const std::int64_t n_cells = static_cast<std::int64_t>(dims_[0]) * dims_[1] * dims_[2];

  std::vector<std::int64_t> cell_of(static_cast<std::size_t>(n));
  start_.assign(static_cast<std::size_t>(n_cells + 1), 0);
  for (Eigen::Index i = 0; i < n; ++i) {
    std::int64_t c[3];
    for (int a = 0; a < 3; ++a) {
      c[a] = static_cast<std::int64_t>(std::floor((P(i, a) - origin_[a]) / cell_));
      c[a] = std::clamp<std::int64_t>(c[a], 0, dims_[a] - 1);
    }
    cell_of[i] = (c[2] * dims_[1] + c[1]) * dims_[0] + c[0];
    ++start_[cell_of[i] + 1];
  }
  std::partial_sum(start_.begin(), start_.end(), start_.begin());

  // Counting sort: stable, so points of one cell keep their input order.
  std::vector<std::int64_t> fill(start_.begin(), start_.end() - 1);
  order_.resize(static_cast<std::size_t>(n));
  sorted_.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::int64_t k = fill[cell_of[i]]++;
    order_[k] = i;
    sorted_.row(k) = P.row(i);
  }
}

}  // namespace workspan
