// SPDX-License-Identifier: GPL-3.0-or-later
// The 1-norm of the inverse of a symmetric matrix, estimated from a few solves the caller
// makes (for the condition estimate of the dense fit's float factor, tps/system.cpp).
#pragma once

#include <Eigen/Core>
#include <algorithm>

namespace workspan {

/// ||A^-1||_1 of a symmetric (positive definite) A, estimated as LAPACK's xLACN2 does (Hager's
/// method with Higham's safeguards: at most 5 iterations, and the alternating-sign vector's
/// estimate at the end), from solves the caller makes: vector() is the next right-hand side,
/// take(y) hands back y = A^-1 vector(), until done(). About five solves; with the same solves
/// it gives what xPOCON gives (tests/tps/test_inverse_norm.cpp). The dense fit's mixed path
/// (tps/system.cpp) makes them as a fourth column of its refinement's solves, a column that
/// costs OpenBLAS's triangular solve nothing, where spocon's own solves took 12 % of a
/// 1,000-landmark fit.
class InverseNormEstimate {
 public:
  explicit InverseNormEstimate(Eigen::Index m)
      : x_(Eigen::VectorXd::Constant(m, 1.0 / double(std::max<Eigen::Index>(m, 1)))),
        xi_(Eigen::VectorXd::Ones(m)) {}
  bool done() const { return stage_ == Stage::Done; }
  const Eigen::VectorXd& vector() const { return x_; }
  /// The estimate, once done() (a lower bound of ||A^-1||_1, usually within a factor of 3).
  double value() const { return est_; }
  /// The largest ||A^-1 x||_1 / ||x||_1 of the solves so far: a lower bound of ||A^-1||_1 at
  /// any time, by which a refinement can stop early.
  double lower_bound() const { return bound_; }

  void take(const Eigen::VectorXd& y) {
    const Eigen::Index m = y.size();
    bound_ = std::max(bound_, y.lpNorm<1>() / x_.lpNorm<1>());
    const auto signs = [](const Eigen::VectorXd& v) {
      return v.unaryExpr([](double t) { return t >= 0.0 ? 1.0 : -1.0; }).eval();
    };
    const auto unit = [&](Eigen::Index j) {
      x_.setZero();
      x_(j) = 1.0;
    };
    Eigen::Index j = 0;
    switch (stage_) {
      case Stage::First:  // y = A^-1 (1/m)
        est_ = y.lpNorm<1>();
        if (m == 1) {
          stage_ = Stage::Done;
          return;
        }
        xi_ = signs(y);
        x_ = xi_;
        stage_ = Stage::Sign;
        return;
      case Stage::Sign:  // y = A^-1 sign
        y.cwiseAbs().maxCoeff(&j_);
        iter_ = 2;
        unit(j_);
        stage_ = Stage::Unit;
        return;
      case Stage::Unit: {  // y = A^-1 e_j
        const double old = est_;
        est_ = y.lpNorm<1>();
        const Eigen::VectorXd s = signs(y);
        if (s == xi_ || est_ <= old) {
          final_vector();
          return;
        }
        xi_ = s;
        x_ = xi_;
        stage_ = Stage::UnitSign;
        return;
      }
      case Stage::UnitSign: {  // y = A^-1 sign
        const Eigen::Index last = j_;
        const double top = y.cwiseAbs().maxCoeff(&j);
        j_ = j;
        if (y(last) != top && iter_ < 5) {
          ++iter_;
          unit(j_);
          stage_ = Stage::Unit;
        } else {
          final_vector();
        }
        return;
      }
      case Stage::Final:  // y = A^-1 (alternating signs)
        est_ = std::max(est_, 2.0 * y.lpNorm<1>() / (3.0 * double(m)));
        stage_ = Stage::Done;
        return;
      case Stage::Done:
        return;
    }
  }

 private:
  enum class Stage { First, Sign, Unit, UnitSign, Final, Done };
  void final_vector() {
    const Eigen::Index m = x_.size();
    for (Eigen::Index i = 0; i < m; ++i)
      x_(i) = (i % 2 == 0 ? 1.0 : -1.0) * (1.0 + double(i) / double(m - 1));
    stage_ = Stage::Final;
  }
  Eigen::VectorXd x_;
  Eigen::VectorXd xi_;
  Stage stage_ = Stage::First;
  double est_ = 0.0;
  double bound_ = 0.0;
  Eigen::Index j_ = 0;
  int iter_ = 0;
};

}  // namespace workspan
