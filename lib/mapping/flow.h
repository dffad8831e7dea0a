// SPDX-License-Identifier: GPL-3.0-or-later
// The flow model: a thin plate spline composed of K small steps (docs/mapping.md, "Mapping
// models").
//
// The landmarks walk along straight paths p_i(t) = r_i + t (t_i - r_i), t in [0, 1]. Step k
// is the spline g_k through p_i((k-1)/K) -> p_i(k/K), and
//
//   g = g_K o ... o g_2 o g_1,   dg/dx = J_K ... J_2 J_1   (chain rule)
//
// Each g_k moves the landmarks by 1/K of their paths, so for K large enough it is close to the
// identity: where |J_k - I|_2 < 1, J_k is invertible with det J_k > 0 (the segment from I to
// J_k holds no singular matrix), and so is their product. fit_flow doubles K until that holds
// for every step at every check point (the master samples and a grid inside the master
// boundary, each carried forward through the steps before), so the flow is fold-free wherever
// it was checked; unlike the radial model it needs no star-shaped boundary.
//
// Every step interpolates its landmarks (lambda = 0), so g(r_i) = t_i up to rounding. Two
// landmark paths that meet (p_i(t) = p_j(t) for some t) cannot be separated by any map, and
// are refused.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "tps/spline.h"

namespace workspan {

struct FlowOptions {
  /// Kernel (and support, lambda) of every step's spline, passed to fit_tps as given. The
  /// default is Biharmonic, the minimiser of the bending energy in 3D. lambda > 0 smooths
  /// every step, and the composition then no longer interpolates the landmarks.
  FitOptions fit{Kernel::Biharmonic};
  int min_steps = 2;    ///< K starts here (>= 1) and doubles
  int max_steps = 256;  ///< the last K tried (>= min_steps); more is a ComputeError
  double margin = 0.9;  ///< accept when every step has |J_k - I|_2 <= margin (in (0, 1))
};

/// A composed flow of splines. Cheap to copy; evaluation is const and thread-safe. A
/// default-constructed FlowMap (no steps) is the identity.
class FlowMap {
 public:
  FlowMap() = default;
  /// @param[in] steps   g_1 ... g_K in the order they are applied
  /// @param[in] source  #n by 3 master landmarks (metres)
  /// @param[in] target  #n by 3 slave landmarks
  FlowMap(std::vector<ThinPlateSpline> steps, Eigen::MatrixX3d source, Eigen::MatrixX3d target);

  Eigen::Vector3d operator()(const Eigen::Vector3d& x) const;  ///< allocates nothing
  Eigen::Matrix3d jacobian(const Eigen::Vector3d& x) const;    ///< allocates nothing
  /// y = g(x) and J = dg/dx in one pass over the steps (jacobian() costs the same).
  /// Allocates nothing.
  void evaluate(const Eigen::Vector3d& x, Eigen::Vector3d& y, Eigen::Matrix3d& J) const;

  /// g at every row of X, #X by 3 -> #X by 3. Uses all hardware threads for large batches.
  Eigen::MatrixX3d evaluate(const Eigen::MatrixX3d& X) const;
  /// dg/dx at every row of X: #X by 9, row-major j11, j12, j13, j21, ..., j33.
  Eigen::MatrixXd evaluate_jacobians(const Eigen::MatrixX3d& X) const;

  const std::vector<ThinPlateSpline>& steps() const { return steps_; }
  const Eigen::MatrixX3d& source() const { return source_; }
  const Eigen::MatrixX3d& target() const { return target_; }

 private:
  std::vector<ThinPlateSpline> steps_;
  Eigen::MatrixX3d source_, target_;
};

/// What fit_flow did.
struct FlowReport {
  int steps = 0;                    ///< K
  int attempts = 0;                 ///< values of K tried (min_steps, 2 min_steps, ..., K)
  double max_step_deviation = 0.0;  ///< largest |J_k - I|_2 over steps and check points
  int worst_step = 0;               ///< the step k (1-based) where it was reached
  Eigen::Vector3d worst_point = Eigen::Vector3d::Zero();  ///< ... at this master point (metres)
};

/// Fit the flow through the pairs.
/// @param[in] source  #n by 3 master landmarks (metres)
/// @param[in] target  #n by 3 slave landmarks
/// @param[in] check   #c by 3 master points where every step must be near the identity
///                    (the master samples and a grid inside the master boundary); the
///                    landmarks are always checked as well, so #c may be 0
/// Throws InputError for bad landmarks (as fit_tps), non-finite check points or bad options,
/// and ComputeError when max_steps steps are not enough (naming the worst check point) or two
/// landmark paths meet (naming both pairs).
FlowMap fit_flow(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target,
                 const Eigen::MatrixX3d& check, const FlowOptions& options = {},
                 FlowReport* report = nullptr);

}  // namespace workspan
