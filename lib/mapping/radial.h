// SPDX-License-Identifier: GPL-3.0-or-later
// The radial model: a star-shaped map between two workspaces, fold-free by construction
// (docs/mapping.md, "Mapping models").
//
// Each workspace has a frame: its ray origin o (an interior point, landmarks/) and its
// per-axis extent a, q = (x - o) ./ a. The landmark rays are cast in these frames, so pair j
// lies on one direction u_j in both: r_j = o_m + a_m .* (rho_m,j u_j), t_j = o_s + a_s .*
// (rho_s,j u_j). The map keeps directions and stretches radii:
//
//   q_m = (x - o_m) ./ a_m,  r = |q_m|,  u = q_m / r,   g(x) = o_s + a_s .* (R(r, u) u)
//   R(r, u) = s0 (r - psi(r)) + s(u) psi(r),   psi' = H(r / eps) in [0, 1],   psi(0) = 0
//
// with H the smoothstep 3t^2 - 2t^3 on [0, 1] (1 beyond), so psi(r) = r - eps / 2 for
// r >= eps. Inside the core r < eps the map blends into the linear s0 q_m, which makes dg/dx
// continuous at the origin. s(u) = exp(f(u)), f a spherical spline (kernel |u - v|^3 plus a
// linear polynomial) through the values that put every landmark exactly on its target.
//
// Two variants of f:
//  - spline: f is the spline alone. Between the landmark directions it interpolates, so the
//    image of the master boundary misses the slave boundary by the spline's error there.
//  - hull (both boundaries convex): f = log(hull ratio) + log(1 - margin) + c, with the hull
//    ratio from the smoothed radial functions of the two hulls (mapping/hull_radius.h), so s is
//    the ratio of the two boundaries' own radii, smoothed only at their edges, and c a sum of
//    compactly supported (Wendland) bumps about the landmark directions that makes every
//    landmark exact. Between the landmarks the master boundary goes onto the slave boundary
//    shrunk by the margin; at the landmarks onto it exactly.
//
// How the stretch comes in between the origin and the boundary (the hull variant's profile):
//  - core (mapping files of version 2): as above, the full stretch s(u) beyond the core r >= eps.
//    The Jacobian then depends on the direction alone at every radius, so a hand crossing the
//    direction of a hull edge feels the edge's rounding as much in the middle of the workspace
//    as at its boundary, and more the nearer the origin (one step turns u the most there).
//  - shell (versions 3 and 4, the default): the stretch comes in over the outer shell only,
//
//      R(r, u) = s0 r + rho(u) (D(u) Psi(t) - e(u) E(t)),   t = r / rho(u),
//
//    with rho(u) the smoothed master radius (t = 1 on the smoothed master boundary) and
//    H = Psi' in [0, 1]: 0 for t <= a (inside, the map is the uniform scaling s0 q_m), rising to
//    1 over [a, b] and falling to h1 = (1 - a) / (1 + b) over [b, 1] (smoothsteps), h1 beyond,
//    so that Psi(1) = h1 = H(1); and S = E' rising from 0 at b to 1 at 1 (a smoothstep), 1
//    beyond, E(1) = c_E = (1 - b) / 2. On the boundary R = T, the target radius (the smoothed
//    slave radius shrunk by the margin, times the landmarks' Wendland correction e^c), and
//    dR/dr = kappa R / r, kappa the end slope in [0.05, 1]: with tau = T / rho,
//
//      D = (beta' tau - s0) / h1,   e = dip (s0 + h1 D) = dip beta' tau,
//      beta' = (1 - kappa c_E) / (1 - c_E),   dip = (1 - kappa) / (1 - kappa c_E).
//
//    kappa = 1 (mapping files of version 3: e = 0) stretches the normal no more than the
//    tangents on the boundary, and a sample a fraction inside the master boundary lands that
//    fraction inside the slave boundary. A smaller kappa presses the outer shell onto the slave
//    boundary: such a sample lands about kappa times that fraction inside it, which is what the
//    master hull's outward rounding costs at its corners (where the recording's extreme samples
//    lie a percent or two inside the rounded radius), at the price of a radial gain kappa on the
//    boundary itself. s0 is the smallest ratio tau over the landmarks and a cube map of
//    directions; D is kept above -s0 by a smooth floor. The master hull is rounded more than
//    the slave hull (master_sharpness): the recording touches the master hull at its vertices,
//    so its rounding is what a hand there feels.
// For a map that keeps directions, det dR-map = (R / r)^2 dR/dr (in the frame of u and two
// tangents the Jacobian is triangular). With the core profile dR/dr = s0 (1 - H) + s(u) H
// > 0; with the shell profile dR/dr = s0 + D H - e S lies between s0 and s0 + D on [a, b],
// and on [b, 1], where H = 1 - (1 - h1) S, it is linear in S, so smallest at b or at 1 and
// beyond: s0 + D > 0 (the floor keeps D > -s0) and s0 + h1 D - e = (1 - dip) (s0 + h1 D) > 0
// (kappa tau where the floor is not engaged). So dR/dr > 0 and R / r > 0, and det dg/dx =
// prod(a_s) / prod(a_m) (R / r)^2 dR/dr > 0 everywhere: no fold anywhere in R^3, whatever the
// landmarks. The image of the master boundary is the slave boundary up to
// the spline's error between landmark directions (measured: docs/mapping.md, "Mapping models").
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mapping/hull_radius.h"

namespace workspan {

/// A workspace's frame for the radial model: q = (x - origin) ./ scale.
struct RadialFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< ray origin (metres)
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();   ///< per-axis extent (metres, > 0)
};

/// How the hull variant's stretch comes in between the origin and the boundary (above).
enum class RadialProfile {
  Core,   ///< the full stretch beyond a small core (mapping files of version 2)
  Shell,  ///< ramped in over the shell t in [shell_start, 1] (versions 3 and 4)
};

/// The hull variant's input: the facet planes of both convex boundaries in their frames.
struct RadialHulls {
  /// hull_planes() of the master boundary in its frame, or the planes of a coarser convex
  /// polytope that contains it (what `workspan map` gives the shell profile: the outer rounding
  /// then still holds the master boundary).
  Eigen::MatrixX3d master_planes;
  Eigen::MatrixX3d slave_planes;  ///< hull_planes() of the slave boundary, its frame
  /// beta of SmoothHullRadius (units of 1 / rho in the normalised frames, where the boundary
  /// has extent 1): a kink is rounded over about 1 / (beta |a_f - a_g|) radians.
  double sharpness = 200.0;
  /// The image of the master boundary is kept this fraction of the slave radius inside the
  /// smoothed slave hull between the landmarks (the hulls' rounding is smaller at this
  /// sharpness), so that samples at the limits of the recording land inside the object.
  double margin = 0.003;
  /// Chordal radius of the Wendland bumps that make every landmark exact (zero beyond): fixed
  /// by the profile, kShellSupport or kCoreSupport (fit_radial refuses another). The landmarks
  /// cannot show it (bumps that reach no other landmark direction hit every landmark at any
  /// support), so a mapping file's reader takes these values only.
  double correction_support = kShellSupport;
  RadialProfile profile = RadialProfile::Shell;
  /// Shell: the master hull's beta (Core: `sharpness` on both sides).
  double master_sharpness = 60.0;
  /// Shell: a, where the stretch starts, and b, where dR/dr peaks, as fractions of the
  /// smoothed master radius, 0 < a < b < 1.
  double shell_start = 0.6;
  double shell_peak = 0.9;
  /// Shell: kappa, dR/dr on the smoothed master boundary over R / r there, in [0.05, 1]
  /// (1 in mapping files of version 3).
  double shell_end_slope = 0.5;
  /// What the core profile used for sharpness (both sides), margin and correction_support
  /// (mapping files of version 2 store their own).
  static constexpr double kCoreSharpness = 400.0, kCoreMargin = 0.003, kCoreSupport = 0.3;
  /// The shell profile's correction support.
  static constexpr double kShellSupport = 0.15;
  /// The most slave planes a map keeps as its slave boundary's own faces' planes: `workspan map`
  /// thins a boundary of more to an inner polytope (pipeline.cpp), and a mapping file's reader
  /// compares the planes of no more with the slave boundary the file carries.
  static constexpr Eigen::Index kMaxSlavePlanes = 20000;
  /// The correction support of `profile`.
  static constexpr double support_of(RadialProfile profile) {
    return profile == RadialProfile::Shell ? kShellSupport : kCoreSupport;
  }
  bool empty() const { return master_planes.rows() == 0; }
};

struct RadialOptions {
  /// eps as a fraction of the smallest landmark radius (master side, normalised frame).
  double core_fraction = 0.25;
  /// Largest angle (radians) between the master and slave directions of a pair: the pairs
  /// must lie on common rays of the two frames.
  double direction_tolerance = 1e-6;
};

/// The shell profile's Psi(t), H(t) = Psi'(t), E(t) and S(t) = E'(t) (above), t = r / rho(u),
/// and the coefficients that give the end slope kappa.
class ShellRamp {
 public:
  ShellRamp() = default;
  ShellRamp(double a, double b, double kappa);  ///< 0 < a < b < 1, 0 < kappa <= 1
  struct Value {
    double Psi = 0.0, H = 0.0, E = 0.0, S = 0.0;
  };
  Value operator()(double t) const;
  double h1() const { return h1_; }      ///< Psi(1) = H(1)
  double dip() const { return dip_; }    ///< e = dip (s0 + h1 D)
  double beta() const { return beta_; }  ///< D = (beta tau - s0) / h1
  /// D (kept above -s0 by the smooth floor) and e at a direction whose target over rounded
  /// master radius is tau, with dD/dtau; de/dtau is dip h1 dD/dtau.
  struct Coefficients {
    double D = 0.0, dD_dtau = 0.0, e = 0.0;
  };
  Coefficients coefficients(double tau, double s0) const;

 private:
  double a_ = 0.6, b_ = 0.9, h1_ = 0.4 / 1.9;
  double dip_ = 0.0, beta_ = 1.0;
};

/// Everything a radial map consists of (the mapping file stores these).
struct RadialParts {
  RadialFrame master, slave;
  double core_radius = 0.0;     ///< eps (normalised master units), > 0 (core profile)
  double core_scale = 1.0;      ///< s0, > 0
  Eigen::MatrixX3d directions;  ///< #d by 3 unit directions u_j (spline centres)
  Eigen::VectorXd weights;      ///< #d spline weights c_j
  Eigen::Vector4d polynomial = Eigen::Vector4d::Zero();  ///< f(u) += p0 + p1 ux + p2 uy + p3 uz
  Eigen::MatrixX3d source;                               ///< #n by 3 master landmarks (metres)
  Eigen::MatrixX3d target;                               ///< #n by 3 slave landmarks (metres)
  RadialHulls hulls;  ///< the hull variant's planes (empty: the spline variant)
};

/// A fitted radial map. Cheap to copy; evaluation is const and thread-safe.
class RadialMap {
 public:
  RadialMap() = default;
  /// Asserts consistent shapes; throws InputError when a scale or the core is not > 0.
  explicit RadialMap(RadialParts parts);

  Eigen::Vector3d operator()(const Eigen::Vector3d& x) const;  ///< allocates nothing
  Eigen::Matrix3d jacobian(const Eigen::Vector3d& x) const;    ///< allocates nothing
  void evaluate(const Eigen::Vector3d& x, Eigen::Vector3d& y, Eigen::Matrix3d& J) const;

  /// s(u) for a unit direction u (normalised frames): with the core profile the radial
  /// stretch beyond the core; with the shell profile s0 + D(u), dR/dr where H = 1.
  double stretch(const Eigen::Vector3d& u) const;

  /// The exact inverse: g^-1(y) (directions are kept and R is increasing in r).
  Eigen::Vector3d inverse(const Eigen::Vector3d& y) const;

  const RadialParts& parts() const { return parts_; }

  /// log s at a direction and its ambient gradient (evaluation internals).
  struct LogStretch {
    double f = 0.0;
    Eigen::Vector3d grad = Eigen::Vector3d::Zero();
  };

 private:
  LogStretch hull_part(const Eigen::Vector3d& u) const;
  /// The shell profile at a direction: rho, D, e and their ambient gradients.
  struct Shell {
    double rho = 0.0, D = 0.0, e = 0.0;
    Eigen::Vector3d grad_rho = Eigen::Vector3d::Zero(), grad_D = Eigen::Vector3d::Zero(),
                    grad_e = Eigen::Vector3d::Zero();
  };
  Shell shell(const Eigen::Vector3d& u) const;
  bool is_shell() const {
    return !master_hull_.empty() && parts_.hulls.profile == RadialProfile::Shell;
  }
  LogStretch log_stretch(const Eigen::Vector3d& u) const;
  void set_weights(const Eigen::VectorXd& weights);  // the fit, once the tables are built
  // The shell fit: sets s0, and the correction's value at each landmark direction (direction j
  // is landmark pair pair[j], counted from 0, for the messages).
  void fit_shell(const Eigen::MatrixX3d& U, const Eigen::VectorXd& rho_m,
                 const Eigen::VectorXd& rho_s, const std::vector<Eigen::Index>& pair,
                 Eigen::VectorXd& values);
  // When fit_shell fails because the master hull's outward rounding is too soft (`what` it
  // does): a message that names the master sharpness and the smallest of a ladder of sharper
  // ones that passes; "" when none does.
  std::string soft_master_rounding(const Eigen::MatrixX3d& U, const Eigen::VectorXd& rho_m,
                                   const std::string& what) const;
  friend RadialMap fit_radial(const Eigen::MatrixX3d&, const Eigen::MatrixX3d&, const RadialFrame&,
                              const RadialFrame&, const RadialOptions&, const RadialHulls&);
  RadialParts parts_;
  // SoA copy of the directions and weights, padded to a multiple of 4 with zero weights.
  std::vector<double> cx_, cy_, cz_, cw_;
  Eigen::Vector3d inv_master_scale_ = Eigen::Vector3d::Ones();
  SmoothHullRadius master_hull_, slave_hull_;  // the hull variant (empty otherwise)
  ShellRamp ramp_;                             // the shell profile's
  // The hull variant's bumps per cube-map cell: those whose support reaches the cell, with
  // their weights (0 for padding).
  CellLists bump_cells_;
  std::vector<double> bump_w_;
};

/// Fit the radial map through landmark pairs cast along common rays of the two frames.
/// @param[in] source  #n by 3 master landmarks (metres), n >= 4
/// @param[in] target  #n by 3 slave landmarks
/// Throws InputError naming the pair when a pair is not on a common ray (the landmarks were
/// not cast from these origins: use ray landmarks, paper-rays or fibonacci), a landmark sits
/// at its origin, or two pairs share a direction with different radii.
/// With `hulls` not empty, the hull variant (both boundaries convex about their origins).
RadialMap fit_radial(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target,
                     const RadialFrame& master, const RadialFrame& slave,
                     const RadialOptions& options = {}, const RadialHulls& hulls = {});

}  // namespace workspan
