// SPDX-License-Identifier: GPL-3.0-or-later
#include "mapping/inverse.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>

#include "common/error.h"

namespace workspan {

namespace {

// Armijo constant of the line search on f = |g(x) - y|^2 / 2.
constexpr double kSufficientDecrease = 1e-4;
// Halvings of the step before a direction is given up (t down to 2^-30, about 1e-9).
constexpr int kMaxHalvings = 30;
// An iteration that lowers f by less than this fraction has stalled (rounding level: at a
// local minimum of |g - y| the steps go on shrinking without changing it).
constexpr double kStagnation = 1e-13;
// Levenberg-Marquardt damping, relative to trace(J^T J) / 3, tried in turn after the Newton
// step: nearly Newton, then nearly steepest descent.
constexpr double kDampings[] = {1e-3, 1.0};

void check_options(const InverseOptions& o) {
  if (!(o.tolerance > 0.0) || !std::isfinite(o.tolerance)) {
    throw InputError(
        "invert: tolerance " + std::to_string(o.tolerance) +
        " is not a finite number > 0; give the largest acceptable |g(x) - y| in metres");
  }
  if (o.max_iterations < 1) {
    throw InputError("invert: max_iterations " + std::to_string(o.max_iterations) +
                     " is below 1; allow at least one Newton iteration");
  }
  if (!(o.max_step_fraction > 0.0) || !std::isfinite(o.max_step_fraction)) {
    throw InputError("invert: max_step_fraction " + std::to_string(o.max_step_fraction) +
                     " is not a finite number > 0; 1 (the radius of the landmarks' cloud) is the "
                     "default");
  }
}

std::string vector_text(const Eigen::Vector3d& v) {
  return "(" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) +
         ")";
}

double master_scale(const ThinPlateSpline& g) {
  return g.parts().scale;
}
double master_scale(const Mapping& g) {
  return g.master_scale();
}

// The solver proper; inputs already checked. Allocates nothing.
template <typename G>
InverseResult solve(const G& g, const Eigen::Vector3d& y, const Eigen::Vector3d& x0,
                    const InverseOptions& o) {
  const double max_step = o.max_step_fraction * master_scale(g);
  InverseResult out;
  Eigen::Vector3d x = x0;
  Eigen::Vector3d r = g(x) - y;
  double f = 0.5 * r.squaredNorm();  // NaN or Inf when g overflows at x0: no step then
  out.status = InverseStatus::MaxIterations;
  int it = 0;
  for (; it < o.max_iterations; ++it) {
    if (std::sqrt(2.0 * f) <= o.tolerance) {
      out.status = InverseStatus::Converged;
      break;
    }
    if (!std::isfinite(f)) {
      out.status = InverseStatus::Stalled;
      break;
    }
    const Eigen::Matrix3d J = g.jacobian(x);
    const Eigen::Vector3d grad = J.transpose() * r;  // gradient of f
    const Eigen::Matrix3d JtJ = J.transpose() * J;
    const double jscale = JtJ.trace() / 3.0;
    bool stepped = false;
    const double f_before = f;
    // Direction 0: Newton, when J is safely invertible (|det| not negligible against the
    // product of its column norms); then the damped steps.
    for (int attempt = 0; attempt < 1 + int(std::size(kDampings)) && !stepped; ++attempt) {
      Eigen::Vector3d d;
      if (attempt == 0) {
        const double det = J.determinant();
        const double cols = J.col(0).norm() * J.col(1).norm() * J.col(2).norm();
        if (!(std::abs(det) > 1e-12 * cols)) continue;
        d = J.partialPivLu().solve(-r);
      } else {
        const double mu = kDampings[attempt - 1] * std::max(jscale, 1e-300);
        d = (JtJ + mu * Eigen::Matrix3d::Identity()).ldlt().solve(-grad);
      }
      if (!d.allFinite()) continue;
      const double length = d.norm();
      if (length > max_step) d *= max_step / length;
      const double slope = grad.dot(d);  // df/dt at t = 0
      if (!(slope < 0.0)) continue;
      double t = 1.0;
      for (int h = 0; h <= kMaxHalvings; ++h, t *= 0.5) {
        const Eigen::Vector3d xn = x + t * d;
        const Eigen::Vector3d rn = g(xn) - y;
        const double fn = 0.5 * rn.squaredNorm();
        if (fn < f && fn <= f + kSufficientDecrease * t * slope) {
          stepped = xn != x;  // a step below the spacing of doubles is no step
          if (stepped) {
            x = xn;
            r = rn;
            f = fn;
          }
          break;
        }
      }
    }
    // No step, or one that lowered |g - y| only at the level of rounding: a local minimum.
    if (!stepped || f > f_before * (1.0 - kStagnation)) {
      if (stepped) ++it;
      out.status =
          std::sqrt(2.0 * f) <= o.tolerance ? InverseStatus::Converged : InverseStatus::Stalled;
      break;
    }
  }
  if (it == o.max_iterations && std::sqrt(2.0 * f) <= o.tolerance) {
    out.status = InverseStatus::Converged;
  }
  out.x = x;
  out.iterations = it;
  out.residual = std::sqrt(2.0 * f);
  out.converged = out.status == InverseStatus::Converged;
  out.determinant = g.jacobian(x).determinant();
  return out;
}

template <typename G>
InverseResult checked_invert(const G& g, const Eigen::Vector3d& y, const Eigen::Vector3d& x0,
                             const InverseOptions& options) {
  check_options(options);
  if (!y.allFinite()) {
    throw InputError("invert: the slave position " + vector_text(y) +
                     " is not finite; give a position in metres");
  }
  if (!x0.allFinite()) {
    throw InputError("invert: the start " + vector_text(x0) +
                     " is not finite; start from the previous solution or inverse_start(g, y)");
  }
  return solve(g, y, x0, options);
}

// The master landmark whose slave landmark is nearest y (there is at least one).
Eigen::Vector3d nearest_landmark_start(const Eigen::MatrixX3d& source,
                                       const Eigen::MatrixX3d& target, const Eigen::Vector3d& y) {
  Eigen::Index best = 0;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < target.rows(); ++i) {
    const double d2 = (target.row(i).transpose() - y).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  return source.row(best).transpose();
}

template <typename G>
InversePath checked_invert_path(const G& g, const Eigen::MatrixX3d& Y, const Eigen::Vector3d& x0,
                                const InverseOptions& options);

}  // namespace

const char* inverse_status_name(InverseStatus status) {
  switch (status) {
    case InverseStatus::Converged:
      return "converged";
    case InverseStatus::Stalled:
      return "stalled";
    case InverseStatus::MaxIterations:
      return "max-iterations";
  }
  return "unknown";
}

InverseResult invert(const ThinPlateSpline& g, const Eigen::Vector3d& y, const Eigen::Vector3d& x0,
                     const InverseOptions& options) {
  return checked_invert(g, y, x0, options);
}

InverseResult invert(const Mapping& g, const Eigen::Vector3d& y, const Eigen::Vector3d& x0,
                     const InverseOptions& options) {
  return checked_invert(g, y, x0, options);
}

Eigen::Vector3d inverse_start(const Mapping& g, const Eigen::Vector3d& y) {
  if (const ThinPlateSpline* t = g.tps()) return inverse_start(*t, y);
  // The radial model keeps directions and grows along them: its inverse is exact.
  if (const RadialMap* r = g.radial(); r != nullptr && y.allFinite()) return r->inverse(y);
  if (g.source().rows() > 0) return nearest_landmark_start(g.source(), g.target(), y);
  return g.master_centre();
}

Eigen::Vector3d inverse_start(const ThinPlateSpline& g, const Eigen::Vector3d& y) {
  const SplineParts& p = g.parts();
  if (p.source.rows() > 0) return nearest_landmark_start(p.source, p.target, y);
  // Affine part in the normalised frame: g(x) ~ b0 + B^T (x - centre) / scale.
  const Eigen::Matrix3d Bt = p.affine.bottomRows<3>().transpose();
  const Eigen::PartialPivLU<Eigen::Matrix3d> lu(Bt);
  const double cols = Bt.col(0).norm() * Bt.col(1).norm() * Bt.col(2).norm();
  if (!(std::abs(Bt.determinant()) > 1e-12 * cols)) return p.centre;
  const Eigen::Vector3d xn = lu.solve(y - p.affine.row(0).transpose());
  return xn.allFinite() ? Eigen::Vector3d(p.centre + p.scale * xn) : p.centre;
}

InversePath invert_path(const ThinPlateSpline& g, const Eigen::MatrixX3d& Y,
                        const Eigen::Vector3d& x0, const InverseOptions& options) {
  return checked_invert_path(g, Y, x0, options);
}

InversePath invert_path(const Mapping& g, const Eigen::MatrixX3d& Y, const Eigen::Vector3d& x0,
                        const InverseOptions& options) {
  return checked_invert_path(g, Y, x0, options);
}

namespace {

template <typename G>
InversePath checked_invert_path(const G& g, const Eigen::MatrixX3d& Y, const Eigen::Vector3d& x0,
                                const InverseOptions& options) {
  check_options(options);
  if (!x0.allFinite()) {
    throw InputError("invert_path: the start " + vector_text(x0) +
                     " is not finite; start from inverse_start(g, first row)");
  }
  for (Eigen::Index i = 0; i < Y.rows(); ++i) {
    if (!Y.row(i).allFinite()) {
      throw InputError("invert_path: row " + std::to_string(i) + " of the slave path, " +
                       vector_text(Y.row(i).transpose()) +
                       ", is not finite; give positions in metres");
    }
  }
  InversePath path;
  path.X.resize(Y.rows(), 3);
  path.points.resize(std::size_t(Y.rows()));
  Eigen::Vector3d start = x0;
  for (Eigen::Index i = 0; i < Y.rows(); ++i) {
    const InverseResult r = solve(g, Y.row(i).transpose(), start, options);
    path.X.row(i) = r.x.transpose();
    path.points[std::size_t(i)] = r;
    path.max_residual = std::max(path.max_residual, r.residual);
    path.max_iterations = std::max(path.max_iterations, r.iterations);
    if (r.converged) {
      ++path.converged;
      if (r.determinant <= 0.0) ++path.folded;
      start = r.x;
    }
  }
  return path;
}

}  // namespace

}  // namespace workspan
