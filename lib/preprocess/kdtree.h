// SPDX-License-Identifier: GPL-3.0-or-later
// A static 3D k-d tree for the outlier filters' neighbour queries (k nearest, count in radius).
//
// PCL's filters search through FLANN, which is slow on the many (near-)duplicate samples a
// 1 kHz demonstration holds wherever the hand rests; this tree splits ranges by count (median
// of the widest axis), so duplicates cost nothing special. Queries are const and thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace workspan {

class KdTree3 {
 public:
  /// Build over the rows of P (copied).
  /// @param[in] P  #P by 3 positions
  explicit KdTree3(const Eigen::Ref<const Eigen::MatrixX3d>& P);

  /// The k nearest points to q (q itself included when it is a point of the tree), nearest
  /// first. Writes min(k, #P) entries.
  /// @param[out] index  indices into P's rows
  /// @param[out] squared_distance  their squared distances to q
  /// @return number of entries written
  int nearest(const Eigen::Vector3d& q, int k, Eigen::Index* index, double* squared_distance) const;

  /// Number of points p with |p - q| <= radius (q itself included when in the tree), counting
  /// stops once it reaches `stop_at` (a filter only needs to know "at least m").
  Eigen::Index count_within(const Eigen::Vector3d& q, double radius, Eigen::Index stop_at) const;

  Eigen::Index size() const { return static_cast<Eigen::Index>(order_.size()); }

 private:
  struct Node {
    std::int32_t begin, end;   // range in order_/points_
    std::int32_t left, right;  // children, -1 for a leaf
    std::int32_t axis;
    double split;
  };
  std::int32_t build(std::int32_t begin, std::int32_t end);

  std::vector<Node> nodes_;
  std::vector<Eigen::Index> order_;      // tree order -> row of P
  std::vector<Eigen::Vector3d> points_;  // positions in tree order
};

}  // namespace workspan
