// SPDX-License-Identifier: GPL-3.0-or-later
// Fixed-radius neighbour search on a uniform grid, for compactly supported kernels.
//
// A Wendland kernel of support R couples only landmarks closer than R, so both the sparse
// fit (which assembles K) and the batch evaluation of a Wendland spline need "every point
// within R of x". A uniform grid of cells no smaller than R answers that by visiting the
// cells the ball around x overlaps (27 when the cell edge equals R). Eigen only.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace workspan {

/// The points bucketed by cell, cells in x-fastest order; points inside one cell keep their
/// input order. Built once, queried any number of times from any number of threads.
class NeighbourGrid {
 public:
  NeighbourGrid() = default;

  /// @param[in] P       #P by 3 point positions (finite)
  /// @param[in] radius  query radius the grid is tuned for (> 0); the cell edge is at least
  ///                    this, more when the box would otherwise need more than ~8 #P cells
  NeighbourGrid(const Eigen::MatrixX3d& P, double radius);

  /// Number of points.
  Eigen::Index size() const { return static_cast<Eigen::Index>(order_.size()); }
  /// Cell edge length (same unit as the points).
  double cell() const { return cell_; }
  /// order()[k] = input row of the k-th point in cell order.
  const std::vector<Eigen::Index>& order() const { return order_; }
  /// The points in cell order: #P by 3 (row k is input row order()[k]).
  const Eigen::MatrixX3d& sorted_points() const { return sorted_; }

  /// Call f(k, squared_distance) for every point (k indexes cell order) with
  /// ||P_k - x|| < radius. `radius` may differ from the construction radius.
  template <class F>
  void for_each_within(const Eigen::Vector3d& x, double radius, F&& f) const {
    if (order_.empty()) return;
    int lo[3];
    int hi[3];
    for (int a = 0; a < 3; ++a) {
      const double l = std::floor((x[a] - radius - origin_[a]) / cell_);
      const double h = std::floor((x[a] + radius - origin_[a]) / cell_);
      if (!(h >= 0.0) || !(l < dims_[a])) return;  // ball misses the grid (or x is NaN)
      lo[a] = l < 0.0 ? 0 : static_cast<int>(l);
      hi[a] = h >= dims_[a] ? dims_[a] - 1 : static_cast<int>(h);
    }
    const double r2 = radius * radius;
    for (int iz = lo[2]; iz <= hi[2]; ++iz) {
      for (int iy = lo[1]; iy <= hi[1]; ++iy) {
        const std::int64_t row = (static_cast<std::int64_t>(iz) * dims_[1] + iy) * dims_[0];
        // Cells of one x-run are contiguous in cell order: one range for the whole run.
        const std::int64_t begin = start_[row + lo[0]];
        const std::int64_t end = start_[row + hi[0] + 1];
        for (std::int64_t k = begin; k < end; ++k) {
          const double dx = sorted_(k, 0) - x[0];
          const double dy = sorted_(k, 1) - x[1];
          const double dz = sorted_(k, 2) - x[2];
          const double d2 = dx * dx + dy * dy + dz * dz;
          if (d2 < r2) f(static_cast<Eigen::Index>(k), d2);
        }
      }
    }
  }

 private:
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double cell_ = 1.0;
  int dims_[3] = {0, 0, 0};
  std::vector<std::int64_t> start_;  // (#cells + 1) offsets into cell order
  std::vector<Eigen::Index> order_;  // cell order -> input row
  Eigen::MatrixX3d sorted_;          // points in cell order
};

}  // namespace workspan
