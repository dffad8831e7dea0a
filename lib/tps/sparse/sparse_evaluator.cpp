// SPDX-License-Identifier: GPL-3.0-or-later
#include "tps/sparse/sparse_evaluator.h"

#include "common/parallel.h"

#include <algorithm>
#include <string>
#include <thread>
#include <vector>

#include "common/error.h"

namespace workspan {

SparseSplineEvaluator::SparseSplineEvaluator(const ThinPlateSpline& spline) {
  const SplineParts& p = spline.parts();
  if (p.kernel != Kernel::Wendland) {
    throw InputError(std::string("SparseSplineEvaluator needs a wendland spline, got kernel ") +
                     kernel_name(p.kernel));
  }
  centre_ = p.centre;
  inv_scale_ = 1.0 / p.scale;
  support_n_ = p.support * inv_scale_;
  affine_ = p.affine;
  const Eigen::MatrixX3d C = (p.centres.rowwise() - p.centre.transpose()) * inv_scale_;
  grid_ = NeighbourGrid(C, support_n_);
  weights_.resize(p.weights.rows(), 3);
  for (Eigen::Index k = 0; k < weights_.rows(); ++k)
    weights_.row(k) = p.weights.row(grid_.order()[k]);
}

Eigen::Vector3d SparseSplineEvaluator::operator()(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d q = (x - centre_) * inv_scale_;
  Eigen::Vector3d g = affine_.row(0).transpose() + affine_.bottomRows<3>().transpose() * q;
  const double inv_r = 1.0 / support_n_;
  grid_.for_each_within(q, support_n_, [&](Eigen::Index k, double d2) {
    // Wendland C2, (1 - r/R)^4 (4 r/R + 1): the kernel of tps/kernel.h, inlined.
    const double s = std::sqrt(d2) * inv_r;
    const double a = 1.0 - s;
    const double a2 = a * a;
    g += (a2 * a2 * (4.0 * s + 1.0)) * weights_.row(k).transpose();
  });
  return g;
}

Eigen::Matrix3d SparseSplineEvaluator::jacobian(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d q = (x - centre_) * inv_scale_;
  Eigen::Matrix3d J = affine_.bottomRows<3>().transpose();
  const double inv_r = 1.0 / support_n_;
  const double c = -20.0 * inv_r * inv_r;
  grid_.for_each_within(q, support_n_, [&](Eigen::Index k, double d2) {
    // grad U(||d||) = (U'(r) / r) d with U'(r) / r = -20 / R^2 (1 - r/R)^3 (kernel.h).
    const double a = 1.0 - std::sqrt(d2) * inv_r;
    const Eigen::Vector3d d = q - grid_.sorted_points().row(k).transpose();
    J.noalias() += (c * a * a * a) * weights_.row(k).transpose() * d.transpose();
  });
  return J * inv_scale_;  // chain rule through q = (x - centre) / scale
}

Eigen::MatrixX3d SparseSplineEvaluator::evaluate(const Eigen::MatrixX3d& X) const {
  Eigen::MatrixX3d out(X.rows(), 3);
  parallel_for_rows(X.rows(), double(X.rows()) * 50.0, [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index i = begin; i < end; ++i)
      out.row(i) = (*this)(X.row(i).transpose()).transpose();
  });
  return out;
}

Eigen::MatrixXd SparseSplineEvaluator::evaluate_jacobians(const Eigen::MatrixX3d& X) const {
  Eigen::MatrixXd out(X.rows(), 9);
  parallel_for_rows(X.rows(), double(X.rows()) * 100.0, [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index i = begin; i < end; ++i) {
      const Eigen::Matrix3d J = jacobian(X.row(i).transpose());
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) out(i, 3 * r + c) = J(r, c);
    }
  });
  return out;
}

}  // namespace workspan
