// SPDX-License-Identifier: GPL-3.0-or-later
// Evaluation of a fitted spline (eq. 2): one point, batches, Jacobians, diagnostics.
#include "tps/spline.h"

#include "common/memory.h"
#include "common/parallel.h"
#include "tps/simd.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <thread>

namespace workspan {

// The evaluation loops are in tps/simd.cpp, compiled for every instruction set and chosen
// at run time; this wraps the spline's layout and Eigen's storage into raw pointers.
struct SplineEval {
  static simd::Centres centres(const ThinPlateSpline& s) {
    const SplineParts& p = s.parts_;
    return simd::Centres{s.cx_.data(), s.cy_.data(),
                         s.cz_.data(), s.wx_.data(),
                         s.wy_.data(), s.wz_.data(),
                         s.cx_.size(), p.kernel,
                         s.support_n_, {p.centre.x(), p.centre.y(), p.centre.z()},
                         s.inv_scale_, p.affine.data()};
  }
};

ThinPlateSpline::ThinPlateSpline(SplineParts parts) : parts_(std::move(parts)) {
  assert(parts_.centres.rows() == parts_.weights.rows());
  assert(parts_.source.rows() == parts_.target.rows());
  assert(parts_.scale > 0.0);
  simd::select_target_from_environment();
  inv_scale_ = 1.0 / parts_.scale;
  support_n_ = parts_.support * inv_scale_;
  const std::size_t n = std::size_t(parts_.centres.rows());
  const std::size_t padded = (n + simd::kCentreBlock - 1) / simd::kCentreBlock * simd::kCentreBlock;
  // Padding centres sit at the origin with zero weight: they add exactly 0.
  for (auto* v : {&cx_, &cy_, &cz_, &wx_, &wy_, &wz_}) v->assign(padded, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d c =
        (parts_.centres.row(Eigen::Index(i)).transpose() - parts_.centre) * inv_scale_;
    cx_[i] = c.x();
    cy_[i] = c.y();
    cz_[i] = c.z();
    wx_[i] = parts_.weights(Eigen::Index(i), 0);
    wy_[i] = parts_.weights(Eigen::Index(i), 1);
    wz_[i] = parts_.weights(Eigen::Index(i), 2);
  }
}

Eigen::Vector3d ThinPlateSpline::operator()(const Eigen::Vector3d& x) const {
  const simd::Centres c = SplineEval::centres(*this);
  Eigen::Vector3d g;
  const double* in[3] = {x.data(), x.data() + 1, x.data() + 2};
  double* out[3] = {g.data(), g.data() + 1, g.data() + 2};
  simd::evaluate(c, in, 1, out);
  return g;
}

Eigen::Matrix3d ThinPlateSpline::jacobian(const Eigen::Vector3d& x) const {
  const simd::Centres c = SplineEval::centres(*this);
  Eigen::Matrix3d J;
  const double* in[3] = {x.data(), x.data() + 1, x.data() + 2};
  double* out[9];
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) out[3 * r + col] = &J(r, col);
  simd::jacobian(c, in, 1, out);
  return J;
}

Eigen::MatrixX3d ThinPlateSpline::evaluate(const Eigen::MatrixX3d& X) const {
  const Eigen::Index m = X.rows();
  Eigen::MatrixX3d out(m, 3);
  advise_huge_pages(out.data(), std::size_t(out.size()) * sizeof(double));  // before first touch
  const simd::Centres c = SplineEval::centres(*this);
  parallel_for_rows(
      m, double(m) * double(std::max<Eigen::Index>(centre_count(), 1)),
      [&](Eigen::Index begin, Eigen::Index end) {
        const double* in[3] = {X.data() + begin, X.data() + m + begin, X.data() + 2 * m + begin};
        double* o[3] = {out.data() + begin, out.data() + m + begin, out.data() + 2 * m + begin};
        simd::evaluate(c, in, std::size_t(end - begin), o);
      });
  return out;
}

Eigen::MatrixXd ThinPlateSpline::evaluate_jacobians(const Eigen::MatrixX3d& X) const {
  const Eigen::Index m = X.rows();
  Eigen::MatrixXd out(m, 9);
  advise_huge_pages(out.data(), std::size_t(out.size()) * sizeof(double));
  const simd::Centres c = SplineEval::centres(*this);
  parallel_for_rows(
      m, double(m) * double(std::max<Eigen::Index>(3 * centre_count(), 1)),
      [&](Eigen::Index begin, Eigen::Index end) {
        const double* in[3] = {X.data() + begin, X.data() + m + begin, X.data() + 2 * m + begin};
        double* o[9];
        for (int k = 0; k < 9; ++k) o[k] = out.data() + k * m + begin;
        simd::jacobian(c, in, std::size_t(end - begin), o);
      });
  return out;
}

double ThinPlateSpline::bending_energy() const {
  if (std::isfinite(parts_.bending_energy)) return parts_.bending_energy;
  // sum_k w_k^T K w_k in the normalised frame, then back to the original units (see fit_tps:
  // U scales by scale^2 for Paper, by scale for Biharmonic and not at all for Wendland, and
  // the weights by the inverse).
  const Eigen::Index n = parts_.centres.rows();
  double e = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const double r =
          std::sqrt((cx_[i] - cx_[j]) * (cx_[i] - cx_[j]) + (cy_[i] - cy_[j]) * (cy_[i] - cy_[j]) +
                    (cz_[i] - cz_[j]) * (cz_[i] - cz_[j]));
      const double u = kernel_value(parts_.kernel, r, support_n_);
      if (u != 0.0) e += 2.0 * u * parts_.weights.row(i).dot(parts_.weights.row(j));
    }
    e += kernel_value(parts_.kernel, 0.0, support_n_) * parts_.weights.row(i).squaredNorm();
  }
  const double s = parts_.scale;
  const double unit = parts_.kernel == Kernel::Paper        ? 1.0 / (s * s)
                      : parts_.kernel == Kernel::Biharmonic ? 1.0 / s
                                                            : 1.0;
  return kernel_sign(parts_.kernel) * e * unit;
}

Eigen::MatrixX3d ThinPlateSpline::landmark_residuals() const {
  return evaluate(parts_.source) - parts_.target;
}

bool ThinPlateSpline::is_affine(double tol) const {
  const double w = parts_.weights.size() ? parts_.weights.cwiseAbs().maxCoeff() : 0.0;
  return w <= tol * (1.0 + parts_.affine.cwiseAbs().maxCoeff());
}

}  // namespace workspan
