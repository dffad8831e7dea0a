// SPDX-License-Identifier: GPL-3.0-or-later
// Fast evaluation of a Wendland spline: only the centres within the support of a point.
//
// ThinPlateSpline::evaluate visits every centre for every point, which is right for the
// global kernels (every U(r) is non-zero) but wastes O(n) work per point for Wendland, where
// only the centres closer than R contribute: for n = 100,000 landmarks, the landmark
// residuals alone would take ~10^10 kernel evaluations. This evaluator buckets the centres in
// a NeighbourGrid of cell R once and then visits the few cells around each point.
#pragma once

#include <Eigen/Core>

#include "tps/sparse/neighbour_grid.h"
#include "tps/spline.h"

namespace workspan {

/// Evaluates a fitted Wendland spline (any fit: fit_tps, fit_wendland_sparse, a mapping
/// file) with the same values as the spline itself, up to rounding. Const and thread-safe.
class SparseSplineEvaluator {
 public:
  /// Throws InputError when `spline` does not use Kernel::Wendland.
  explicit SparseSplineEvaluator(const ThinPlateSpline& spline);

  /// g(x), metres. Allocates nothing on the heap.
  Eigen::Vector3d operator()(const Eigen::Vector3d& x) const;
  /// dg/dx at x, row i = gradient of output coordinate i. Allocates nothing on the heap.
  Eigen::Matrix3d jacobian(const Eigen::Vector3d& x) const;
  /// g at every row of X: #X by 3 -> #X by 3, on all hardware threads for large batches.
  Eigen::MatrixX3d evaluate(const Eigen::MatrixX3d& X) const;
  /// dg/dx at every row of X: #X by 9, row-major j11, j12, j13, j21, ..., j33.
  Eigen::MatrixXd evaluate_jacobians(const Eigen::MatrixX3d& X) const;

 private:
  NeighbourGrid grid_;        // normalised centres
  Eigen::MatrixX3d weights_;  // #c by 3, in grid order
  Eigen::Matrix<double, 4, 3> affine_;
  Eigen::Vector3d centre_;
  double inv_scale_ = 1.0;
  double support_n_ = 1.0;  // support in normalised units
};

}  // namespace workspan
