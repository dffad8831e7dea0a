// SPDX-License-Identifier: GPL-3.0-or-later
// The dense spline system of one set of sources, assembled and factored once.
//
// The matrix L of eq. 6 depends on the master landmarks r_i alone; the slave landmarks t_i
// only enter the right-hand side Q of eq. 7. A TpsSystem keeps the factorisation of L for
// the sources given to its constructor, and `solve(target)` then fits the spline through any
// number of target sets at the cost of two triangular solves each (O(n^2) instead of the
// O(n^3) factorisation):
//
//   TpsSystem system(source);
//   if (system.info() != Eigen::Success) ...;        // system.message() says why
//   ThinPlateSpline g = system.solve(target);        // == fit_tps(source, target), bit for bit
//   double e = system.bending_energy(other_target);  // without building a spline
//
// Under Precision::Auto (FitOptions) a system of 1,000 landmarks or more is factored in float
// and every solve refines its answer in double, a few O(n^2) passes over the matrix each
// instead of the double factor's one: to solve one such system for many targets,
// Precision::Double can be the faster choice.
//
// Like Eigen's decompositions, the constructor reports a system that cannot be solved through
// info() rather than by an exception: NumericalIssue for a singular or too badly conditioned
// L, InvalidInput for sources that cannot determine a spline (fewer than 4, not finite, all
// one point, coplanar). Bad options (lambda, support) still throw InputError.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "tps/spline.h"

namespace workspan {

/// Most landmarks a dense system takes: its (n + 4)^2 doubles are 0.8 GB at 10000, and the
/// factorisation grows as n^3 (the sparse Wendland fit, tps/sparse/, takes more).
inline constexpr Eigen::Index kMaxDenseLandmarks = 10000;

/// L of eq. 6 for one set of sources, factored by the solver of FitOptions (see Solver).
class TpsSystem {
 public:
  /// Check and normalise the sources as fit_tps does, assemble L (eq. 6) with the kernel,
  /// smoothing and solver of `options`, and factor it.
  /// @param[in] source  #n by 3 master landmarks r_i, metres
  /// Throws InputError for bad options (lambda, support) only, and for more than
  /// kMaxDenseLandmarks landmarks; every problem of the sources is reported by info() and
  /// message().
  explicit TpsSystem(const Eigen::MatrixX3d& source, const FitOptions& options = {});
  ~TpsSystem();
  /// Movable, not copyable (it holds an n by n factor). A moved-from system may only be
  /// assigned to or destroyed.
  TpsSystem(TpsSystem&&) noexcept;
  TpsSystem& operator=(TpsSystem&&) noexcept;
  TpsSystem(const TpsSystem&) = delete;
  TpsSystem& operator=(const TpsSystem&) = delete;

  /// Success when the system is factored and well enough conditioned to solve;
  /// InvalidInput for sources that determine no spline; NumericalIssue for a singular or
  /// badly conditioned system (condition estimate above 1e13).
  Eigen::ComputationInfo info() const;

  /// Why info() is not Success, worded as fit_tps's error's what() (empty on Success).
  std::string message() const;

  /// The 1-norm condition estimate of the factored system (NaN when the sources were
  /// refused before the factorisation).
  double condition_estimate() const;

  /// Rows of the source (before identical landmarks are merged).
  Eigen::Index rows() const;

  const FitOptions& options() const;

  /// The spline through the landmark pairs (source_i, target_i), identical bit for bit to
  /// fit_tps(source, target, options). Throws InputError for a target of the wrong size or
  /// with non-finite rows, or one that maps a merged (repeated) source to two points, with
  /// fit_tps's messages; when info() is not Success, throws what fit_tps throws (InputError
  /// for InvalidInput, ComputeError for NumericalIssue); ComputeError also if the solution
  /// overflows. Check info() first to avoid the exceptions.
  /// @param[in] target  #n by 3 slave landmarks t_i, metres, row i pairing with source row i
  ThinPlateSpline solve(const Eigen::MatrixX3d& target) const;

  /// The bending energy of solve(target), i.e. solve(target).bending_energy() bit for bit,
  /// without building the spline. Returns +infinity rather than throwing when there is no
  /// spline to trust: info() is not Success, the target is not finite, it maps a merged
  /// source to two points, or the solution overflows. Throws InputError only for a target
  /// whose number of rows differs from the source's.
  double bending_energy(const Eigen::MatrixX3d& target) const;

 private:
  struct State;  // the normalised sources and the factorisation (tps/system.cpp)
  std::unique_ptr<State> state_;
};

}  // namespace workspan
