// SPDX-License-Identifier: GPL-3.0-or-later
// Evaluation of a fitted spline (eq. 2): one point, batches, Jacobians, diagnostics.
#include "tps/spline.h"

#include "common/parallel.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <thread>

namespace workspan {
namespace {

// Centres are processed in fixed blocks of this many: the block's arithmetic, including the
// logarithm of the Paper kernel, is vectorised by Eigen on fixed-size arrays on the stack.
constexpr int kBlock = 8;
using Block = Eigen::Array<double, kBlock, 1>;
using ConstBlockMap = Eigen::Map<const Block>;

// U(r) for a block of squared distances r2 (normalised units).
template <Kernel K>
inline Block kernel_of_r2(const Block& r2, double support) {
  if constexpr (K == Kernel::Paper) {
    // r^2 ln r^2, and 0 at r = 0 (eq. 3): r2 = 0 times a finite log is exactly 0.
#ifdef __AVX2__
    return r2 * r2.max(std::numeric_limits<double>::min()).log();
#else
    // Without AVX2, Eigen's packet log emulates 64-bit integer lanes and is slower than
    // glibc's scalar log (measured: about 1.4 times).
    Block u;
    for (int i = 0; i < kBlock; ++i) u[i] = r2[i] > 0.0 ? r2[i] * std::log(r2[i]) : 0.0;
    return u;
#endif
  } else if constexpr (K == Kernel::Biharmonic) {
    return r2.sqrt();
  } else {
    const Block q = r2.sqrt() / support;
    const Block a = (1.0 - q).max(0.0);
    const Block a2 = a * a;
    return a2 * a2 * (4.0 * q + 1.0);
  }
}

// (dU/dr)/r for a block of squared distances (see kernel_derivative_over_r).
template <Kernel K>
inline Block derivative_over_r_of_r2(const Block& r2, double support) {
  if constexpr (K == Kernel::Paper) {
    Block f;
    for (int i = 0; i < kBlock; ++i) f[i] = r2[i] > 0.0 ? 2.0 * (std::log(r2[i]) + 1.0) : 0.0;
    return f;
  } else if constexpr (K == Kernel::Biharmonic) {
    return (r2 > 0.0).select(r2.max(std::numeric_limits<double>::min()).rsqrt(), 0.0);
  } else {
    const Block a = (1.0 - r2.sqrt() / support).max(0.0);
    return (-20.0 / (support * support)) * a * a * a;
  }
}

}  // namespace

// The evaluation loops, one instantiation per kernel so the kernel switch is outside them.
struct SplineEval {
  template <Kernel K>
  static Eigen::Vector3d value(const ThinPlateSpline& s, const Eigen::Vector3d& x) {
    const Eigen::Vector3d p = (x - s.parts_.centre) * s.inv_scale_;
    Block ax = Block::Zero(), ay = Block::Zero(), az = Block::Zero();
    const std::size_t n = s.cx_.size();
    for (std::size_t k = 0; k < n; k += kBlock) {
      const Block dx = ConstBlockMap(s.cx_.data() + k) - p.x();
      const Block dy = ConstBlockMap(s.cy_.data() + k) - p.y();
      const Block dz = ConstBlockMap(s.cz_.data() + k) - p.z();
      const Block u = kernel_of_r2<K>(dx * dx + dy * dy + dz * dz, s.support_n_);
      ax += ConstBlockMap(s.wx_.data() + k) * u;
      ay += ConstBlockMap(s.wy_.data() + k) * u;
      az += ConstBlockMap(s.wz_.data() + k) * u;
    }
    const auto& A = s.parts_.affine;
    Eigen::Vector3d g = A.row(0).transpose() + A.bottomRows<3>().transpose() * p;
    g += Eigen::Vector3d(ax.sum(), ay.sum(), az.sum());
    return g;
  }

  template <Kernel K>
  static Eigen::Matrix3d jacobian(const ThinPlateSpline& s, const Eigen::Vector3d& x) {
    const Eigen::Vector3d p = (x - s.parts_.centre) * s.inv_scale_;
    // j[3 * k + j] accumulates d g_k / d x^_j over the centres.
    Block j[9];
    for (Block& b : j) b.setZero();
    const std::size_t n = s.cx_.size();
    for (std::size_t k = 0; k < n; k += kBlock) {
      // d = x^ - c^_i; grad_x^ U(||d||) = (U'/r) d.
      const Block dx = p.x() - ConstBlockMap(s.cx_.data() + k);
      const Block dy = p.y() - ConstBlockMap(s.cy_.data() + k);
      const Block dz = p.z() - ConstBlockMap(s.cz_.data() + k);
      const Block f = derivative_over_r_of_r2<K>(dx * dx + dy * dy + dz * dz, s.support_n_);
      const Block fw[3] = {f * ConstBlockMap(s.wx_.data() + k), f * ConstBlockMap(s.wy_.data() + k),
                           f * ConstBlockMap(s.wz_.data() + k)};
      for (int c = 0; c < 3; ++c) {
        j[3 * c + 0] += fw[c] * dx;
        j[3 * c + 1] += fw[c] * dy;
        j[3 * c + 2] += fw[c] * dz;
      }
    }
    Eigen::Matrix3d J = s.parts_.affine.bottomRows<3>().transpose();  // J(k, j) = b_{j+1, k}
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 3; ++d) J(c, d) += j[3 * c + d].sum();
    return J * s.inv_scale_;  // chain rule through x^ = (x - centre) / scale
  }
};

ThinPlateSpline::ThinPlateSpline(SplineParts parts) : parts_(std::move(parts)) {
  assert(parts_.centres.rows() == parts_.weights.rows());
  assert(parts_.source.rows() == parts_.target.rows());
  assert(parts_.scale > 0.0);
  inv_scale_ = 1.0 / parts_.scale;
  support_n_ = parts_.support * inv_scale_;
  const std::size_t n = std::size_t(parts_.centres.rows());
  const std::size_t padded = (n + kBlock - 1) / kBlock * kBlock;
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
  switch (parts_.kernel) {
    case Kernel::Paper:
      return SplineEval::value<Kernel::Paper>(*this, x);
    case Kernel::Biharmonic:
      return SplineEval::value<Kernel::Biharmonic>(*this, x);
    case Kernel::Wendland:
      return SplineEval::value<Kernel::Wendland>(*this, x);
  }
  return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
}

Eigen::Matrix3d ThinPlateSpline::jacobian(const Eigen::Vector3d& x) const {
  switch (parts_.kernel) {
    case Kernel::Paper:
      return SplineEval::jacobian<Kernel::Paper>(*this, x);
    case Kernel::Biharmonic:
      return SplineEval::jacobian<Kernel::Biharmonic>(*this, x);
    case Kernel::Wendland:
      return SplineEval::jacobian<Kernel::Wendland>(*this, x);
  }
  return Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
}

namespace {
template <Kernel K>
void evaluate_rows(const ThinPlateSpline& s, const Eigen::MatrixX3d& X, Eigen::MatrixX3d& out) {
  parallel_for_rows(X.rows(),
                    double(X.rows()) * double(std::max<Eigen::Index>(s.centre_count(), 1)),
                    [&](Eigen::Index begin, Eigen::Index end) {
                      for (Eigen::Index i = begin; i < end; ++i)
                        out.row(i) = SplineEval::value<K>(s, X.row(i).transpose()).transpose();
                    });
}
template <Kernel K>
void jacobian_rows(const ThinPlateSpline& s, const Eigen::MatrixX3d& X, Eigen::MatrixXd& out) {
  parallel_for_rows(X.rows(),
                    double(X.rows()) * double(std::max<Eigen::Index>(3 * s.centre_count(), 1)),
                    [&](Eigen::Index begin, Eigen::Index end) {
                      for (Eigen::Index i = begin; i < end; ++i) {
                        const Eigen::Matrix3d J = SplineEval::jacobian<K>(s, X.row(i).transpose());
                        for (int r = 0; r < 3; ++r)
                          for (int c = 0; c < 3; ++c) out(i, 3 * r + c) = J(r, c);
                      }
                    });
}
}  // namespace

Eigen::MatrixX3d ThinPlateSpline::evaluate(const Eigen::MatrixX3d& X) const {
  Eigen::MatrixX3d out(X.rows(), 3);
  switch (parts_.kernel) {
    case Kernel::Paper:
      evaluate_rows<Kernel::Paper>(*this, X, out);
      break;
    case Kernel::Biharmonic:
      evaluate_rows<Kernel::Biharmonic>(*this, X, out);
      break;
    case Kernel::Wendland:
      evaluate_rows<Kernel::Wendland>(*this, X, out);
      break;
  }
  return out;
}

Eigen::MatrixXd ThinPlateSpline::evaluate_jacobians(const Eigen::MatrixX3d& X) const {
  Eigen::MatrixXd out(X.rows(), 9);
  switch (parts_.kernel) {
    case Kernel::Paper:
      jacobian_rows<Kernel::Paper>(*this, X, out);
      break;
    case Kernel::Biharmonic:
      jacobian_rows<Kernel::Biharmonic>(*this, X, out);
      break;
    case Kernel::Wendland:
      jacobian_rows<Kernel::Wendland>(*this, X, out);
      break;
  }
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
