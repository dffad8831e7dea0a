// SPDX-License-Identifier: GPL-3.0-or-later
#include "preprocess/kdtree.h"

#include <algorithm>
#include <limits>
#include <numeric>

#include "common/error.h"

namespace workspan {

namespace {
constexpr std::int32_t kLeafSize = 12;
}

KdTree3::KdTree3(const Eigen::Ref<const Eigen::MatrixX3d>& P) {
  if (P.rows() >= std::numeric_limits<std::int32_t>::max() / 2) {
    throw InputError("a cloud of " + std::to_string(P.rows()) +
                     " points is too large for the neighbour search; down-sample it first");
  }
  const auto n = static_cast<std::int32_t>(P.rows());
  order_.resize(static_cast<std::size_t>(n));
  std::iota(order_.begin(), order_.end(), Eigen::Index{0});
  points_.resize(static_cast<std::size_t>(n));
  for (std::int32_t i = 0; i < n; ++i) points_[static_cast<std::size_t>(i)] = P.row(i).transpose();
  nodes_.reserve(static_cast<std::size_t>(2 * (n / kLeafSize + 1)));
  if (n > 0) build(0, n);
  // Store positions in tree order so that leaves are contiguous in memory.
  std::vector<Eigen::Vector3d> ordered(points_.size());
  for (std::size_t i = 0; i < order_.size(); ++i) ordered[i] = P.row(order_[i]).transpose();
  points_.swap(ordered);
}

std::int32_t KdTree3::build(std::int32_t begin, std::int32_t end) {
  const auto id = static_cast<std::int32_t>(nodes_.size());
  nodes_.push_back({begin, end, -1, -1, 0, 0.0});
  if (end - begin <= kLeafSize) return id;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::int32_t i = begin; i < end; ++i) {
    const Eigen::Vector3d& p =
        points_[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])];
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  if (hi[axis] <= lo[axis]) return id;  // all points identical: one leaf, whatever its size
  const std::int32_t mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](Eigen::Index a, Eigen::Index b) {
                     return points_[static_cast<std::size_t>(a)][axis] <
                            points_[static_cast<std::size_t>(b)][axis];
                   });
  const double split =
      points_[static_cast<std::size_t>(order_[static_cast<std::size_t>(mid)])][axis];
  const std::int32_t left = build(begin, mid);
  const std::int32_t right = build(mid, end);
  Node& node = nodes_[static_cast<std::size_t>(id)];
  node.left = left;
  node.right = right;
  node.axis = axis;
  node.split = split;
  return id;
}

int KdTree3::nearest(const Eigen::Vector3d& q, int k, Eigen::Index* index,
                     double* squared_distance) const {
  if (nodes_.empty() || k <= 0) return 0;
  // A sorted list of the best k so far; k is small (tens), so insertion is cheapest.
  int found = 0;
  double worst = std::numeric_limits<double>::infinity();
  std::int32_t stack[128];
  double stack_gap[128];
  int top = 0;
  stack[top] = 0;
  stack_gap[top++] = 0.0;
  while (top > 0) {
    --top;
    const std::int32_t id = stack[top];
    const double gap = stack_gap[top];  // a lower bound of the squared distance to the node
    if (found == k && gap >= worst) continue;
    const Node& node = nodes_[static_cast<std::size_t>(id)];
    if (node.left < 0) {
      for (std::int32_t i = node.begin; i < node.end; ++i) {
        const double d = (points_[static_cast<std::size_t>(i)] - q).squaredNorm();
        if (found == k && d >= worst) continue;
        int j = found < k ? found++ : k - 1;
        while (j > 0 && squared_distance[j - 1] > d) {
          squared_distance[j] = squared_distance[j - 1];
          index[j] = index[j - 1];
          --j;
        }
        squared_distance[j] = d;
        index[j] = order_[static_cast<std::size_t>(i)];
        if (found == k) worst = squared_distance[k - 1];
      }
      continue;
    }
    const double diff = q[node.axis] - node.split;
    // Push the far side first so that the near side is searched first.
    stack[top] = diff < 0 ? node.right : node.left;
    stack_gap[top++] = std::max(gap, diff * diff);
    stack[top] = diff < 0 ? node.left : node.right;
    stack_gap[top++] = gap;
  }
  return found;
}

Eigen::Index KdTree3::count_within(const Eigen::Vector3d& q, double radius,
                                   Eigen::Index stop_at) const {
  if (nodes_.empty()) return 0;
  const double r2 = radius * radius;
  Eigen::Index count = 0;
  std::int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
    if (node.left < 0) {
      for (std::int32_t i = node.begin; i < node.end; ++i) {
        if ((points_[static_cast<std::size_t>(i)] - q).squaredNorm() <= r2) {
          if (++count >= stop_at) return count;
        }
      }
      continue;
    }
    const double diff = q[node.axis] - node.split;
    if (diff - radius <= 0) stack[top++] = node.left;   // ball reaches below the split
    if (diff + radius >= 0) stack[top++] = node.right;  // ball reaches above it
  }
  return count;
}

}  // namespace workspan
