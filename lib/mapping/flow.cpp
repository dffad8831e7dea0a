// SPDX-License-Identifier: GPL-3.0-or-later
// The flow model (mapping/flow.h): fitting K steps, doubling K until each is near the identity
// on the check points, and composing them.
#include "mapping/flow.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <exception>
#include <limits>
#include <string>
#include <utility>

#include "common/error.h"
#include "common/format.h"
#include "common/parallel.h"

namespace workspan {
namespace {

// Two landmark paths closer than this, relative to the landmarks' extent, meet: the steps'
// splines would have to separate two (nearly) coincident landmarks, which fit_tps refuses
// (coincident) or which needs an unbounded number of steps (nearly so).
constexpr double kPathsMeet = 1e-6;
// Master landmarks closer than this, relative to the extent, are the same point: fit_tps merges
// such pairs (same target) or refuses them (two targets), so the path check leaves them alone.
constexpr double kSameLandmark = 1e-12;
// Paths that come this close (relative to the extent) are named in the message when max_steps
// is not enough: they are the likely reason.
constexpr double kPathsClose = 0.02;

std::string point_text(const Eigen::Vector3d& p) {
  return "(" + format_g(p.x(), 4) + ", " + format_g(p.y(), 4) + ", " + format_g(p.z(), 4) + ") m";
}

void check_options(const FlowOptions& o) {
  if (o.min_steps < 1) {
    throw InputError("flow: min_steps = " + std::to_string(o.min_steps) +
                     " is below 1; start with at least one step (2 is the default)");
  }
  if (o.max_steps < o.min_steps) {
    throw InputError("flow: max_steps = " + std::to_string(o.max_steps) + " is below min_steps = " +
                     std::to_string(o.min_steps) + "; raise max_steps (256 is the default)");
  }
  if (!(o.margin > 0.0 && o.margin < 1.0)) {
    throw InputError("flow: margin = " + format_g(o.margin) +
                     " is not in (0, 1); |J_k - I|_2 < 1 is what keeps every step fold-free "
                     "(0.9 is the default)");
  }
}

// Largest singular value of a 3 by 3 matrix: sqrt of the largest eigenvalue of A^T A.
double spectral_norm(const Eigen::Matrix3d& A) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(A.transpose() * A, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, es.eigenvalues()(2)));
}

// The closest approach of two landmark paths p_i(t) = r_i + t (t_i - r_i), t in [0, 1].
struct PathApproach {
  Eigen::Index i = -1, j = -1;  // 0-based rows, i < j; -1 when there is no pair
  double t = 0.0;
  double distance = std::numeric_limits<double>::infinity();  // metres
};

// Over all pairs of paths whose master landmarks differ (O(n^2): n is in the hundreds).
// |p_i(t) - p_j(t)| = |d0 + t e| with d0 = r_i - r_j, e = (t_i - t_j) - d0, smallest at
// t = -d0.e / e.e clamped to [0, 1].
PathApproach closest_paths(const Eigen::MatrixX3d& S, const Eigen::MatrixX3d& T, double same) {
  PathApproach best;
  for (Eigen::Index i = 0; i < S.rows(); ++i) {
    for (Eigen::Index j = i + 1; j < S.rows(); ++j) {
      const Eigen::RowVector3d d0 = S.row(i) - S.row(j);
      if (d0.norm() <= same) continue;
      const Eigen::RowVector3d e = T.row(i) - T.row(j) - d0;
      const double ee = e.squaredNorm();
      const double t = ee > 0.0 ? std::clamp(-d0.dot(e) / ee, 0.0, 1.0) : 0.0;
      const double d = (d0 + t * e).norm();
      if (d < best.distance) best = {i, j, t, d};
    }
  }
  return best;
}

// A length of the problem: the larger bounding-box diagonal of the two landmark sets.
double landmark_extent(const Eigen::MatrixX3d& S, const Eigen::MatrixX3d& T) {
  const auto diag = [](const Eigen::MatrixX3d& M) {
    return (M.colwise().maxCoeff() - M.colwise().minCoeff()).norm();
  };
  return std::max(diag(S), diag(T));
}

std::string paths_text(const PathApproach& a) {
  if (a.i < 0) return "no two landmark paths differ";
  return "landmark paths " + std::to_string(a.i + 1) + " and " + std::to_string(a.j + 1) +
         " come within " + format_g(a.distance) + " m of each other at t = " + format_g(a.t);
}

// Moves every row of X through g (X <- g(X)) and writes |dg/dx - I|_2 at the old position into
// deviation; a non-finite Jacobian counts as an infinite deviation.
void advance(const ThinPlateSpline& g, Eigen::MatrixX3d& X, Eigen::VectorXd& deviation) {
  const double work = double(X.rows()) * double(std::max<Eigen::Index>(g.centre_count(), 1)) * 4;
  parallel_for_rows(X.rows(), work, [&](Eigen::Index begin, Eigen::Index end) {
    for (Eigen::Index r = begin; r < end; ++r) {
      const Eigen::Vector3d x = X.row(r).transpose();
      const Eigen::Matrix3d J = g.jacobian(x);
      const double d = spectral_norm(J - Eigen::Matrix3d::Identity());
      deviation(r) = std::isfinite(d) ? d : std::numeric_limits<double>::infinity();
      X.row(r) = g(x).transpose();
    }
  });
}

}  // namespace

FlowMap::FlowMap(std::vector<ThinPlateSpline> steps, Eigen::MatrixX3d source,
                 Eigen::MatrixX3d target)
    : steps_(std::move(steps)), source_(std::move(source)), target_(std::move(target)) {
  assert(source_.rows() == target_.rows());
}

Eigen::Vector3d FlowMap::operator()(const Eigen::Vector3d& x) const {
  Eigen::Vector3d y = x;
  for (const ThinPlateSpline& g : steps_) y = g(y);
  return y;
}

Eigen::Matrix3d FlowMap::jacobian(const Eigen::Vector3d& x) const {
  // The chain rule needs every intermediate point, so the values cost nothing extra.
  Eigen::Vector3d y;
  Eigen::Matrix3d J;
  evaluate(x, y, J);
  return J;
}

void FlowMap::evaluate(const Eigen::Vector3d& x, Eigen::Vector3d& y, Eigen::Matrix3d& J) const {
  y = x;
  J.setIdentity();
  for (const ThinPlateSpline& g : steps_) {
    const Eigen::Matrix3d Jk = g.jacobian(y);  // at x_{k-1}, before y moves on
    J = (Jk * J).eval();
    y = g(y);
  }
}

Eigen::MatrixX3d FlowMap::evaluate(const Eigen::MatrixX3d& X) const {
  Eigen::MatrixX3d out(X.rows(), 3);
  Eigen::Index centres = 0;
  for (const ThinPlateSpline& g : steps_) centres += g.centre_count();
  parallel_for_rows(X.rows(), double(X.rows()) * double(std::max<Eigen::Index>(centres, 1)),
                    [&](Eigen::Index begin, Eigen::Index end) {
                      for (Eigen::Index i = begin; i < end; ++i)
                        out.row(i) = (*this)(X.row(i).transpose()).transpose();
                    });
  return out;
}

Eigen::MatrixXd FlowMap::evaluate_jacobians(const Eigen::MatrixX3d& X) const {
  Eigen::MatrixXd out(X.rows(), 9);
  Eigen::Index centres = 0;
  for (const ThinPlateSpline& g : steps_) centres += g.centre_count();
  parallel_for_rows(X.rows(), double(X.rows()) * double(std::max<Eigen::Index>(4 * centres, 1)),
                    [&](Eigen::Index begin, Eigen::Index end) {
                      Eigen::Vector3d y;
                      Eigen::Matrix3d J;
                      for (Eigen::Index i = begin; i < end; ++i) {
                        evaluate(X.row(i).transpose(), y, J);
                        for (int r = 0; r < 3; ++r)
                          for (int c = 0; c < 3; ++c) out(i, 3 * r + c) = J(r, c);
                      }
                    });
  return out;
}

FlowMap fit_flow(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target,
                 const Eigen::MatrixX3d& check, const FlowOptions& options, FlowReport* report) {
  check_options(options);
  // The user's landmarks are checked as fit_tps checks them (InputError); what fails later,
  // on intermediate landmarks, is the flow's own trouble (ComputeError).
  check_fit_input(source, target, options.fit);
  normalise_landmarks(source, target, options.fit.lambda);
  for (Eigen::Index i = 0; i < check.rows(); ++i) {
    if (!check.row(i).allFinite()) {
      throw InputError("flow: check point " + std::to_string(i + 1) +
                       " is not finite (NaN or Inf); fix or remove it");
    }
  }

  const double extent = landmark_extent(source, target);
  const PathApproach closest = closest_paths(source, target, kSameLandmark * extent);
  if (closest.distance <= kPathsMeet * extent) {
    const Eigen::Vector3d where =
        (source.row(closest.i) + closest.t * (target.row(closest.i) - source.row(closest.i)))
            .transpose();
    const std::string pairs =
        std::to_string(closest.i + 1) + " and " + std::to_string(closest.j + 1);
    if (closest.t >= 1.0) {
      throw ComputeError("flow: landmark pairs " + pairs + " have the same slave landmark " +
                         point_text(where) +
                         "; a fold-free map cannot send two master points to one: remove one "
                         "of the pairs");
    }
    throw ComputeError("flow: the paths of landmark pairs " + pairs +
                       " meet at t = " + format_g(closest.t) + ", at " + point_text(where) +
                       ", so the intermediate landmarks coincide there and no step can separate "
                       "them: re-pair or remove one of the pairs");
  }

  // Row r < n of the check set is landmark r; the rest are the caller's check points.
  const Eigen::Index n = source.rows();
  Eigen::MatrixX3d points(n + check.rows(), 3);
  points.topRows(n) = source;
  points.bottomRows(check.rows()) = check;
  const Eigen::MatrixX3d path = target - source;
  Eigen::VectorXd deviation(points.rows());

  struct Worst {
    double deviation = -1.0;
    int step = 0;
    Eigen::Index row = 0;
  };
  int K = options.min_steps;
  for (int attempt = 1;; ++attempt) {
    // The last K is searched to the end for the worst point; smaller ones stop at the first
    // step that fails, as K doubles anyway.
    const bool last = K >= options.max_steps;
    std::vector<ThinPlateSpline> steps;
    steps.reserve(std::size_t(K));
    Eigen::MatrixX3d X = points;
    Eigen::MatrixX3d from = source;
    Worst worst;
    bool accepted = true;
    for (int k = 1; k <= K; ++k) {
      // The same expression gives step k's targets and step k+1's sources, bit for bit, and
      // the ends are the landmarks themselves, so the composition interpolates.
      Eigen::MatrixX3d to = k == K ? target : Eigen::MatrixX3d(source + (double(k) / K) * path);
      try {
        steps.push_back(fit_tps(from, to, options.fit));
      } catch (const std::exception& e) {
        throw ComputeError("flow: step " + std::to_string(k) + " of " + std::to_string(K) +
                           " (t = " + format_g(double(k - 1) / K) + " to " +
                           format_g(double(k) / K) + ") cannot be fitted: " + raw_message(e) +
                           "; " + paths_text(closest) + ": re-pair or remove one of those pairs");
      }
      advance(steps.back(), X, deviation);
      Eigen::Index row = 0;
      const double d = deviation.maxCoeff(&row);  // finite or +inf, never NaN (advance)
      if (d > worst.deviation) worst = {d, k, row};
      if (!(d <= options.margin)) {
        accepted = false;
        if (!last) break;
      }
      from = std::move(to);
    }
    if (accepted) {
      if (report) {
        report->steps = K;
        report->attempts = attempt;
        report->max_step_deviation = worst.deviation;
        report->worst_step = worst.step;
        report->worst_point = points.row(worst.row).transpose();
      }
      return FlowMap(std::move(steps), source, target);
    }
    if (last) {
      const std::string which = worst.row < n ? "landmark " + std::to_string(worst.row + 1)
                                              : "check point " + std::to_string(worst.row - n + 1);
      const std::string hint =
          closest.distance <= kPathsClose * extent ? " (" + paths_text(closest) + ")" : "";
      throw ComputeError(
          "flow: " + std::to_string(K) + " steps are not enough: at " + which + " " +
          point_text(points.row(worst.row).transpose()) + " step " + std::to_string(worst.step) +
          " has |J_k - I|_2 = " + format_g(worst.deviation) + " > margin " +
          format_g(options.margin) + "; raise max_steps, or check the landmark pairing" + hint);
    }
    K = int(std::min<long>(2L * K, options.max_steps));
  }
}

}  // namespace workspan
