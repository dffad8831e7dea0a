// SPDX-License-Identifier: GPL-3.0-or-later
#include "tps/sparse/wendland_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/format.h"

namespace workspan {
namespace {

// The same tolerances as the dense fit (tps/fit.cpp), so both treat a landmark set alike.
constexpr double kMaxCondition = 1e13;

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
  NormalisedLandmarks normalised = normalise_landmarks(source, target, options.lambda);
  parts.centre = normalised.centre;
  parts.scale = normalised.scale;
  const Eigen::MatrixX3d C = std::move(normalised.C);
  const Eigen::MatrixX3d T = std::move(normalised.T);
  parts.centres = (C * parts.scale).rowwise() + parts.centre.transpose();

  // Solved in the normalised frame, where the kernel values are unchanged (the support scales
  // with the coordinates) and lambda keeps its meaning, so weights need no conversion and the
  // affine part comes out in the normalised frame that SplineParts expects.
  const WendlandSystemSolution sol =
      solve_wendland_system(C, T, options.support / parts.scale, options.lambda, limits);
  const double condition = sol.rcond > 0.0 ? 1.0 / sol.rcond : HUGE_VAL;
  if (!(condition <= kMaxCondition) || !sol.weights.allFinite() || !sol.affine.allFinite()) {
    throw ComputeError(
        "the Wendland system is badly conditioned (condition estimate " + format_g(condition) +
        "); remove nearly coincident landmarks, use a smaller " + param("spline.support") +
        " or smooth with " + param("spline.lambda") + " > 0 (e.g. 1e-6)");
  }
  parts.weights = sol.weights;
  parts.affine = sol.affine;
  parts.condition = condition;
  parts.bending_energy = sol.bending_energy;
  return ThinPlateSpline(std::move(parts));
}

}  // namespace workspan
