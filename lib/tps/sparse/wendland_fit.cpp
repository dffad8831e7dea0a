// SPDX-License-Identifier: GPL-3.0-or-later
#include "tps/sparse/wendland_fit.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "common/error.h"

namespace workspan {
namespace {

// The same tolerances as the dense fit (tps/fit.cpp), so both treat a landmark set alike.
constexpr double kMaxCondition = 1e13;
constexpr double kDuplicateTolerance = 1e-12;  // normalised units

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

ThinPlateSpline fit_wendland_sparse(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target,
                                    const FitOptions& options, const SparseFitLimits& limits) {
  if (options.kernel != Kernel::Wendland) {
    throw InputError(std::string("the sparse fit needs the wendland kernel, got ") +
                     kernel_name(options.kernel) + "; use fit_tps for the dense kernels");
  }
  check_fit_input(source, target, options);

  SplineParts parts;
  parts.kernel = Kernel::Wendland;
  parts.support = options.support;
  parts.lambda = options.lambda;
  parts.source = source;
  parts.target = target;
  parts.centre = source.colwise().mean().transpose();
  Eigen::MatrixX3d C = source.rowwise() - parts.centre.transpose();
  parts.scale = C.rowwise().norm().maxCoeff();
  if (!(parts.scale > 0.0)) {
    throw InputError(
        "all source landmarks are the same point; the spline needs at least 4 "
        "landmarks that are not coplanar");
  }
  C /= parts.scale;
  {
    const Eigen::JacobiSVD<Eigen::MatrixX3d> svd(C);
    const Eigen::Vector3d sv = svd.singularValues();
    if (sv(2) <= 1e-9 * sv(0)) {
      throw InputError(
          "the source landmarks are coplanar (or collinear), so the affine part of "
          "the spline is undetermined; use landmarks that span 3D");
    }
  }

  // Identical pairs are merged and one source with two targets is refused at lambda = 0, as
  // in fit_tps; at lambda > 0 duplicates stay (K + lambda I is regular).
  Eigen::MatrixX3d T = target;
  if (options.lambda == 0.0) {
    std::vector<Eigen::Index> order(static_cast<std::size_t>(C.rows()));
    std::iota(order.begin(), order.end(), Eigen::Index{0});
    std::sort(order.begin(), order.end(), [&C](Eigen::Index a, Eigen::Index b) {
      for (int d = 0; d < 3; ++d)
        if (C(a, d) != C(b, d)) return C(a, d) < C(b, d);
      return a < b;
    });
    const double tscale = 1.0 + target.cwiseAbs().maxCoeff();
    std::vector<char> keep(order.size(), 1);
    bool merged = false;
    for (std::size_t k = 1; k < order.size(); ++k) {
      const Eigen::Index a = order[k - 1], b = order[k];
      if ((C.row(a) - C.row(b)).cwiseAbs().maxCoeff() > kDuplicateTolerance) continue;
      if ((target.row(a) - target.row(b)).cwiseAbs().maxCoeff() > kDuplicateTolerance * tscale) {
        throw InputError("source landmarks " + std::to_string(std::min(a, b) + 1) + " and " +
                         std::to_string(std::max(a, b) + 1) +
                         " are the same point but have different targets; remove one of the "
                         "pairs, or smooth with lambda > 0 (--lambda)");
      }
      keep[static_cast<std::size_t>(std::max(a, b))] = 0;
      merged = true;
    }
    if (merged) {
      Eigen::Index m = 0;
      for (Eigen::Index i = 0; i < C.rows(); ++i) {
        if (!keep[static_cast<std::size_t>(i)]) continue;
        C.row(m) = C.row(i);
        T.row(m) = T.row(i);
        ++m;
      }
      C.conservativeResize(m, 3);
      T.conservativeResize(m, 3);
      if (m < 4) {
        throw InputError("only " + std::to_string(m) +
                         " distinct landmark pairs; the affine part needs at least 4");
      }
    }
  }
  parts.centres = (C * parts.scale).rowwise() + parts.centre.transpose();

  // Solved in the normalised frame, where the kernel values are unchanged (the support scales
  // with the coordinates) and lambda keeps its meaning, so weights need no conversion and the
  // affine part comes out in the normalised frame that SplineParts expects.
  const WendlandSystemSolution sol =
      solve_wendland_system(C, T, options.support / parts.scale, options.lambda, limits);
  const double condition = sol.rcond > 0.0 ? 1.0 / sol.rcond : HUGE_VAL;
  if (!(condition <= kMaxCondition) || !sol.weights.allFinite() || !sol.affine.allFinite()) {
    throw ComputeError("the Wendland system is badly conditioned (condition estimate " +
                       num(condition) +
                       "); remove nearly coincident landmarks, use a smaller --support or smooth "
                       "with lambda > 0 (--lambda, e.g. 1e-6)");
  }
  parts.weights = sol.weights;
  parts.affine = sol.affine;
  parts.condition = condition;
  parts.bending_energy = sol.bending_energy;
  return ThinPlateSpline(std::move(parts));
}

}  // namespace workspan
