// SPDX-License-Identifier: GPL-3.0-or-later
// The thin plate spline g: R^3 -> R^3 of section II (eq. 2-7): fit and fast evaluation.
//
//   g(x) = b0 + B^T x + sum_i w_i U(||x - r_i||)
//
// `fit_tps` solves the paper's system L [w; b] = Q (eq. 7) densely, in centred and scaled
// coordinates; the fitted `ThinPlateSpline` evaluates one point without heap allocation
// (for a 1 kHz control loop), batches of points on all cores, and the Jacobian dg/dx.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "tps/kernel.h"

namespace workspan {

/// How the dense system L [w; b] = Q is solved.
enum class Solver {
  /// QR null-space projection of the affine block R (eq. 5): w = Q2 g with
  /// (Q2^T (K + s lambda I) Q2) g = Q2^T t solved by Cholesky (the projected matrix is positive
  /// definite for every kernel up to its sign s, see kernel_sign). Stable; the default.
  NullSpace,
  /// Partial-pivoting LU of the whole (n+4) by (n+4) matrix L (eq. 6): the paper's literal
  /// L^-1 Q, kept as a reference. About twice the work of NullSpace.
  LU,
};

/// The arithmetic of the null-space solver's Cholesky factorisation.
enum class Precision {
  /// Mixed where it pays: a system of at least kMixedPrecisionLandmarks (kept) landmarks, and
  /// for the paper kernel at most kMixedPrecisionPaperLandmarks, is factored in float, in about
  /// half the time of double, and each solve refined in double
  /// until its residual passes LAPACK dsposv's test (max |r| <= sqrt(m) eps ||A||_1 max |x|
  /// per column, what a double factorisation gives). Double instead when the float
  /// factorisation fails or its condition estimate kappa has kappa * 2^-24 >=
  /// kMixedPrecisionLimit (the estimate, LAPACK's, is made by the first solve: its solves ride
  /// along the refinement's, tps/inverse_norm.h; TpsSystem::info() and condition_estimate()
  /// before any solve make it by its own solves); a solve whose refinement stops shrinking the
  /// residual, or whose mean rate says it would take more steps than the double factorisation
  /// costs (m / 120 steps for m kept landmarks, 10 to 30), or whose estimate so far already
  /// fails that limit, is redone by a double factorisation (in place of the float factor for
  /// the first solve; for a later one, made once, then kept and used by the solves after it).
  /// SplineParts::refinement_steps says which was used; the condition estimate is then the
  /// float factor's (it can be several times the double one's). Near these limits the choice
  /// can differ from one run to the next (the float factor's rounding depends on where the
  /// matrix lies in memory); either answer passes the same residual test.
  Auto,
  Double,  ///< always the double factorisation
};

/// Kept landmarks from which Precision::Auto tries the float factorisation (below it the
/// refinement costs about what the float factorisation saves: bench/README.md).
inline constexpr long kMixedPrecisionLandmarks = 1000;
/// The most kept landmarks for which Precision::Auto tries float with the paper kernel, whose
/// system's condition grows fastest with n. On the benchmark's landmarks (bench/spline: an
/// ellipsoid's Fibonacci spiral, jittered) the float factor is kept at 8,000, just under
/// kMixedPrecisionLimit (kappa * 2^-24 = 94; 11 refinement steps; the fit 1.40 s against
/// 2.12 s in double), and not at 10,000 (5.8 s against 3.9 s: a float factor not kept costs
/// its factorisation, about half the double one). Scratch timings, best of 2-3, other jobs
/// paused.
inline constexpr long kMixedPrecisionPaperLandmarks = 8000;
/// Largest kappa * 2^-24 (the float factor's 1-norm condition estimate times float's unit
/// roundoff) for which Precision::Auto keeps the float factor. A float factor's estimate runs
/// high, and refinements converge well past kappa * 2^-24 = 1 (tests/tps/test_system.cpp has
/// cases of each kind), so the refinement's own test decides; this limit only spares the
/// refinement where it would rarely pay.
inline constexpr double kMixedPrecisionLimit = 100;

/// Options of fit_tps.
struct FitOptions {
  Kernel kernel = Kernel::Paper;
  /// Smoothing, >= 0: K + lambda I (for Biharmonic K - lambda I, see kernel_sign). 0
  /// interpolates the landmarks exactly. In the units of U over the original coordinates
  /// (metres^2 for Paper, metres for Biharmonic, 1 for Wendland).
  double lambda = 0.0;
  double support = 0.0;  ///< Wendland support radius R, metres (> 0 for Wendland)
  Solver solver = Solver::NullSpace;
  Precision precision = Precision::Auto;  ///< NullSpace only (LU is always double)
};

/// Everything a fitted spline consists of. The kernel part is kept in normalised coordinates
/// x^ = (x - centre) / scale, in which the fit was solved:
///
///   g(x) = affine.row(0) + x^T affine.bottomRows(3) + sum_i weights.row(i) U(||x^ - c^_i||)
///
/// with c^_i = (centres.row(i) - centre) / scale and, for Wendland, the support support/scale.
/// Outputs are in the original units (metres). A spline fitted without normalisation has
/// centre = 0 and scale = 1.
struct SplineParts {
  Kernel kernel = Kernel::Paper;
  double support = 0.0;  ///< Wendland support radius R, metres (original units)
  double lambda = 0.0;   ///< smoothing of the fit (see FitOptions::lambda)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< normalisation offset, metres
  double scale = 1.0;                                ///< normalisation scale, metres, > 0
  Eigen::MatrixX3d centres;  ///< #c by 3 kernel centres r_i, metres (the distinct sources)
  Eigen::MatrixX3d weights;  ///< #c by 3 kernel weights w_i (normalised frame, see above)
  Eigen::Matrix<double, 4, 3> affine = Eigen::Matrix<double, 4, 3>::Zero();  ///< b0; b1..b3
  Eigen::MatrixX3d source;  ///< #n by 3 master landmarks the spline was fitted to (or empty)
  Eigen::MatrixX3d target;  ///< #n by 3 slave landmarks, row i pairs with source row i
  /// 1-norm condition estimate of the solved system (NaN when unknown).
  double condition = std::numeric_limits<double>::quiet_NaN();
  /// How the fit solved its system: 0 by a double factorisation (or not known), k > 0 by a
  /// float factorisation and k steps of refinement in double (Precision::Auto).
  int refinement_steps = 0;
  /// Bending energy if the fit computed it (NaN: computed on demand, O(#c^2)).
  double bending_energy = std::numeric_limits<double>::quiet_NaN();
};

/// A fitted spline g. Cheap to copy; evaluation is const and thread-safe.
class ThinPlateSpline {
 public:
  ThinPlateSpline() = default;
  /// Build from parts (the dense and sparse fits and the mapping-file reader use this).
  /// Asserts consistent shapes (#centres == #weights, #source == #target) and scale > 0.
  explicit ThinPlateSpline(SplineParts parts);

  /// g(x). Allocates nothing on the heap: safe in a real-time loop.
  Eigen::Vector3d operator()(const Eigen::Vector3d& x) const;

  /// dg/dx at x, row i = gradient of output coordinate i (analytic). Allocates nothing.
  /// At a centre of the Biharmonic kernel (a cone) the one-sided terms are taken as 0.
  Eigen::Matrix3d jacobian(const Eigen::Vector3d& x) const;

  /// g at every row of X, #X by 3 -> #X by 3. Large batches use thread_count() threads
  /// (common/threads.h: all hardware threads unless WORKSPAN_THREADS says otherwise).
  Eigen::MatrixX3d evaluate(const Eigen::MatrixX3d& X) const;

  /// dg/dx at every row of X: #X by 9, row-major j11, j12, j13, j21, ..., j33.
  Eigen::MatrixXd evaluate_jacobians(const Eigen::MatrixX3d& X) const;

  /// s * sum over the 3 output coordinates of w^T K w, in the original units, where s is
  /// kernel_sign (so the value is >= 0; for Paper and Wendland s = +1, i.e. plain w^T K w;
  /// for Biharmonic s = -1). It is proportional to the energy of eq. 1 for Biharmonic and the
  /// kernel's native semi-norm for the others; 0 exactly when g is affine.
  double bending_energy() const;

  /// The fit's 1-norm condition estimate (see FitOptions / docs/spline.md), NaN when unknown.
  double condition_estimate() const { return parts_.condition; }
  /// SplineParts::refinement_steps of the fit (0: a double factorisation).
  int refinement_steps() const { return parts_.refinement_steps; }

  /// g(source_i) - target_i for every landmark pair: #n by 3 (metres). Zero up to rounding
  /// when lambda = 0.
  Eigen::MatrixX3d landmark_residuals() const;

  /// True when every kernel weight is negligible: max |w| <= tol * (1 + max |affine|)
  /// (both in the normalised frame), i.e. g is the affine map b0 + B^T x.
  bool is_affine(double tol = 1e-9) const;

  const SplineParts& parts() const { return parts_; }
  Kernel kernel() const { return parts_.kernel; }
  Eigen::Index centre_count() const { return parts_.centres.rows(); }

 private:
  friend struct SplineEval;  // the evaluation loops (spline.cpp)
  SplineParts parts_;
  // Evaluation layout: normalised centres and weights as separate coordinate arrays (SoA),
  // padded with zero-weight centres to a multiple of the evaluation block, so the inner loop
  // is a fixed-size, vectorised block with no remainder.
  std::vector<double> cx_, cy_, cz_, wx_, wy_, wz_;
  double inv_scale_ = 1.0;
  double support_n_ = 0.0;  // support in normalised units
};

/// Fit g with g(source_i) = target_i (lambda = 0) or the smoothing spline (lambda > 0).
/// Coordinates are centred on the sources' mean and scaled by their largest distance from it
/// before solving. Identical landmark pairs are merged (lambda = 0). The same as
/// TpsSystem(source, options).solve(target) (tps/system.h), which keeps the factorisation for
/// further targets.
/// @param[in] source  #n by 3 master landmarks r_i, metres (n >= 4, not coplanar)
/// @param[in] target  #n by 3 slave landmarks t_i, metres
/// Throws InputError on bad landmarks (too few, coplanar, count mismatch, NaN/Inf, one source
/// with two targets at lambda = 0, bad options) and ComputeError when the system is singular
/// or too badly conditioned to trust (the message suggests lambda).
ThinPlateSpline fit_tps(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target,
                        const FitOptions& options = {});

/// The LAPACK the dense fit uses and its threads, for --version and the benchmark headers:
/// "OpenBLAS 0.3.21 ..., core Haswell, 2 threads" (OpenBLAS's own configuration string).
std::string lapack_description();

/// Check the options alone (lambda, the Wendland support) as fit_tps does. Throws InputError.
void check_fit_options(const FitOptions& options);

/// Check the landmark pairs and options as fit_tps does, without fitting (shared with the
/// sparse fit). Throws InputError.
void check_fit_input(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target,
                     const FitOptions& options);

/// The landmarks in the frame both fits solve in (shared with the sparse fit).
struct NormalisedLandmarks {
  Eigen::MatrixX3d C;      ///< #n by 3 sources, (source - centre) / scale, in the unit ball
  Eigen::MatrixX3d T;      ///< #n by 3 targets of the kept pairs (metres)
  Eigen::Vector3d centre;  ///< mean of the sources (metres)
  double scale = 1.0;      ///< largest distance of a source from the centre (metres)
};

/// Centre and scale the sources, refuse coincident or coplanar ones, and at lambda = 0 merge
/// identical pairs (refusing one source with two targets, naming both rows). Throws
/// InputError; the result has at least 4 pairs.
NormalisedLandmarks normalise_landmarks(const Eigen::MatrixX3d& source,
                                        const Eigen::MatrixX3d& target, double lambda);

}  // namespace workspan
