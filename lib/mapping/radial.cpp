// SPDX-License-Identifier: GPL-3.0-or-later
// The radial model (radial.h): fit and allocation-free evaluation.
#include "mapping/radial.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/format.h"

namespace workspan {
namespace {

// Centres are visited in fixed blocks of this many; Eigen vectorises the block arithmetic.
constexpr int kBlock = CellLists::kBlock;
using Block = Eigen::Array<double, kBlock, 1>;
using ConstBlockMap = Eigen::Map<const Block>;

// The spherical spline f(u) = sum_j c_j |u - u_j|^3 + p0 + p.u and its ambient gradient.
using SplineValue = RadialMap::LogStretch;

// The landmark pair that gave direction `j` of the fit, counted from 1 as the spline's messages
// count (the directions are the pairs with repeated directions merged).
std::string pair_number(const std::vector<Eigen::Index>& pair, Eigen::Index j) {
  return std::to_string(pair[static_cast<std::size_t>(j)] + 1);
}

// The shell profile's master hull skips facets beyond this window (hull_radius.h): its lower
// sharpness would otherwise put several times more facets in every sum, for terms below 1e-11.
constexpr double kShellMasterWindow = 25.0;
// ... and its cube map has 8 cells per edge: at that window most of a cell's facets are in
// every cell around it, and 16 per edge would take 4 times the memory and 3 times the build.
constexpr int kShellMasterCells = 8;

// Smoothstep core blend: H = psi'(r) and psi(r) / r for t = r / eps (radial.h).
struct Blend {
  double H = 1.0;           // psi'
  double psi_over_r = 1.0;  // psi / r
};

Blend blend(double r, double eps) {
  Blend b;
  const double t = r / eps;
  if (t < 1.0) {
    b.H = t * t * (3.0 - 2.0 * t);
    b.psi_over_r = t * t * (1.0 - 0.5 * t);
  } else {
    b.psi_over_r = 1.0 - 0.5 * eps / r;
  }
  return b;
}

}  // namespace

// The shell ramp (radial.h): H = Psi' rises from 0 to 1 over [a, b] and falls to h1 over
// [b, 1], both by smoothsteps, and stays h1 beyond; h1 = Psi(1) = (1 - a) / (1 + b). S = E'
// rises from 0 to 1 over [b, 1] by the same smoothstep, E(1) = c_E = (1 - b) / 2. dip and beta
// make R = T and dR/dr = kappa R / r on the boundary (kappa = 1: dip = 0, beta = 1, E unused).
ShellRamp::ShellRamp(double a, double b, double kappa)
    : a_(a),
      b_(b),
      h1_((1.0 - a) / (1.0 + b)),
      dip_((1.0 - kappa) / (1.0 - kappa * 0.5 * (1.0 - b))),
      beta_((1.0 - kappa * 0.5 * (1.0 - b)) / (1.0 - 0.5 * (1.0 - b))) {}

ShellRamp::Value ShellRamp::operator()(double t) const {
  Value out;
  if (t <= a_) return out;
  const double k = 1.0 - h1_;
  if (t < b_) {
    const double w = b_ - a_, x = (t - a_) / w;
    out.Psi = w * x * x * x * (1.0 - 0.5 * x);
    out.H = x * x * (3.0 - 2.0 * x);
  } else if (t < 1.0) {
    const double w = 1.0 - b_, y = (t - b_) / w;
    out.Psi = 0.5 * (b_ - a_) + w * (y - k * y * y * y * (1.0 - 0.5 * y));
    out.H = 1.0 - k * y * y * (3.0 - 2.0 * y);
    out.E = w * y * y * y * (1.0 - 0.5 * y);
    out.S = y * y * (3.0 - 2.0 * y);
  } else {
    out.Psi = h1_ * t;  // Psi(1) = h1, slope h1
    out.H = h1_;
    out.E = 0.5 * (1.0 - b_) + (t - 1.0);
    out.S = 1.0;
  }
  return out;
}

namespace {

// The smooth floor that keeps s = s0 + D above 0: D itself down to -s0 / 2, then an
// exponential approach to -s0 (C1). floor_inverse undoes it.
double floor_D(double D, double s0, double* slope) {
  const double half = 0.5 * s0;
  if (D >= -half) {
    *slope = 1.0;
    return D;
  }
  const double e = std::exp((D + half) / half);
  *slope = e;
  return -s0 + half * e;
}

double floor_inverse(double D, double s0) {
  const double half = 0.5 * s0;
  return D >= -half ? D : -half + half * std::log((D + s0) / half);
}

// Master sharpnesses tried above the given one when the shell fit fails on the master hull's
// rounding, up to the top of the range the pipeline takes (1e4).
constexpr double kSharperMaster[] = {1.5,   2.0,   3.0,   5.0, 10.0, 20.0, 30.0, 60.0,
                                     100.0, 200.0, 500.0, 1e3, 2e3,  5e3,  1e4};

// Whether the master hull rounded outward at `hull` lets fit_shell go on: every landmark
// (directions U, master radii rho_m) past the ramp's start, and a positive inverse radius at
// every cell centre (a positive stretch s0).
bool master_rounding_fits(const SmoothHullRadius& hull, const ShellRamp& ramp,
                          const Eigen::MatrixX3d& U, const Eigen::VectorXd& rho_m) {
  const DirectionCells& cells = DirectionCells::get();
  for (int c = 0; c < DirectionCells::kCount; ++c)
    if (!(hull.inverse_radius(cells.centres.col(c)) > 0.0)) return false;
  for (Eigen::Index j = 0; j < U.rows(); ++j) {
    const double t = rho_m(j) * hull.inverse_radius(U.row(j).transpose());
    if (!(ramp(t).Psi > 1e-3 * ramp.h1())) return false;
  }
  return true;
}

}  // namespace

ShellRamp::Coefficients ShellRamp::coefficients(double tau, double s0) const {
  const double inv_P1 = 1.0 / h1_;  // 1 / Psi(1)
  Coefficients out;
  double slope = 1.0;
  out.D = floor_D((beta_ * tau - s0) * inv_P1, s0, &slope);
  out.dD_dtau = slope * inv_P1 * beta_;
  // e = dip (s0 + h1 D): dip beta tau where the floor is not engaged, and the end slope
  // s0 + h1 D - e = (1 - dip) (s0 + h1 D) > 0 wherever it is (D > -s0).
  out.e = dip_ * (s0 + h1_ * out.D);
  return out;
}

namespace {

std::string point_text(const Eigen::Vector3d& p) {
  return "(" + format_g(p.x(), 6) + ", " + format_g(p.y(), 6) + ", " + format_g(p.z(), 6) + ")";
}

void check_frame(const RadialFrame& f, const char* side) {
  if (!f.origin.allFinite() || !f.scale.allFinite() || !(f.scale.minCoeff() > 0.0)) {
    throw InputError(std::string("radial map: the ") + side + " frame (origin " +
                     point_text(f.origin) + ", scale " + point_text(f.scale) +
                     ") must be finite with every scale > 0");
  }
}

}  // namespace

RadialMap::RadialMap(RadialParts parts) : parts_(std::move(parts)) {
  assert(parts_.directions.rows() == parts_.weights.rows());
  assert(parts_.source.rows() == parts_.target.rows());
  check_frame(parts_.master, "master");
  check_frame(parts_.slave, "slave");
  if (!(parts_.core_radius > 0.0) || !std::isfinite(parts_.core_radius) ||
      !(parts_.core_scale > 0.0) || !std::isfinite(parts_.core_scale)) {
    throw InputError("radial map: the core radius and scale must be finite and > 0");
  }
  inv_master_scale_ = parts_.master.scale.cwiseInverse();
  if (!parts_.hulls.empty()) {
    // The master hull rounded outward, the slave hull inward (hull_radius.h): the master
    // boundary then lands on or inside the slave boundary.
    const RadialHulls& h = parts_.hulls;
    if (h.profile == RadialProfile::Shell) {
      if (!(h.master_sharpness > 0.0) || !std::isfinite(h.master_sharpness) ||
          !(h.shell_start > 0.0 && h.shell_start < h.shell_peak && h.shell_peak < 1.0) ||
          !(h.shell_end_slope >= 0.05 && h.shell_end_slope <= 1.0)) {
        throw InputError(
            "radial map: the shell profile needs a master sharpness > 0, 0 < shell start < "
            "shell peak < 1 and an end slope in [0.05, 1]");
      }
      ramp_ = ShellRamp(h.shell_start, h.shell_peak, h.shell_end_slope);
      master_hull_ = SmoothHullRadius(h.master_planes, h.master_sharpness, SmoothSide::Outer,
                                      kShellMasterWindow, kShellMasterCells);
    } else {
      master_hull_ = SmoothHullRadius(h.master_planes, h.sharpness, SmoothSide::Outer);
    }
    slave_hull_ = SmoothHullRadius(h.slave_planes, h.sharpness);
    // A bump reaches cell c only if |c - u_j| <= support + the cell's radius.
    const DirectionCells& cells = DirectionCells::get();
    const double support = parts_.hulls.correction_support;
    std::vector<std::vector<int>> candidates(static_cast<std::size_t>(DirectionCells::kCount));
    for (int c = 0; c < DirectionCells::kCount; ++c) {
      const double reach = support + cells.radius(c), reach2 = reach * reach * (1.0 + 1e-12);
      const Eigen::Vector3d centre = cells.centres.col(c);
      for (Eigen::Index j = 0; j < parts_.directions.rows(); ++j)
        if ((parts_.directions.row(j).transpose() - centre).squaredNorm() <= reach2)
          candidates[std::size_t(c)].push_back(int(j));
    }
    bump_cells_ = CellLists(parts_.directions, candidates);
  }
  const Eigen::Index n = parts_.directions.rows();
  const std::size_t padded = std::size_t((n + kBlock - 1) / kBlock * kBlock);
  cx_.assign(padded, 0.0);
  cy_.assign(padded, 0.0);
  cz_.assign(padded, 0.0);
  cw_.assign(padded, 0.0);
  for (Eigen::Index j = 0; j < n; ++j) {
    cx_[std::size_t(j)] = parts_.directions(j, 0);
    cy_[std::size_t(j)] = parts_.directions(j, 1);
    cz_[std::size_t(j)] = parts_.directions(j, 2);
    cw_[std::size_t(j)] = parts_.weights(j);
  }
  bump_w_.assign(bump_cells_.index.size(), 0.0);
  for (std::size_t k = 0; k < bump_w_.size(); ++k)
    if (bump_cells_.index[k] >= 0) bump_w_[k] = parts_.weights(bump_cells_.index[k]);
}

namespace {

// The hull variant's correction: Wendland's C2 kernel phi(d) = (1 - d/R)^4 (4 d/R + 1) of the
// chordal distance d = |u - u_j|, zero beyond R (positive definite in R^3, so on the sphere),
// summed over the bumps that reach u's cell.
template <bool kGradient = true>  // false: the value alone (grad left 0), the same value
SplineValue wendland_correction(const CellLists& cells, const std::vector<double>& weights,
                                double support, const Eigen::Vector3d& u) {
  Block f = Block::Zero(), gx = Block::Zero(), gy = Block::Zero(), gz = Block::Zero();
  const double inv = 1.0 / support;
  const std::size_t cell = std::size_t(DirectionCells::cell_of(u));
  const std::size_t first = std::size_t(cells.first[cell]);
  const std::size_t end = first + std::size_t(cells.count[cell]);
  for (std::size_t j = first; j < end; j += kBlock) {
    const Block dx = u.x() - ConstBlockMap(cells.x.data() + j);
    const Block dy = u.y() - ConstBlockMap(cells.y.data() + j);
    const Block dz = u.z() - ConstBlockMap(cells.z.data() + j);
    const Block q = (dx * dx + dy * dy + dz * dz).sqrt() * inv;
    const Block a = (1.0 - q).max(0.0);
    const Block a3 = a * a * a;
    const Block w = ConstBlockMap(weights.data() + j);
    f += w * a3 * a * (4.0 * q + 1.0);
    if constexpr (kGradient) {
      const Block g = (-20.0 * inv * inv) * w * a3;  // d phi / du = -20 / R^2 (1 - q)^3 (u - u_j)
      gx += g * dx;
      gy += g * dy;
      gz += g * dz;
    }
  }
  SplineValue v;
  v.f = f.sum();
  if constexpr (kGradient) v.grad = Eigen::Vector3d(gx.sum(), gy.sum(), gz.sum());
  return v;
}

template <bool kGradient = true>  // false: the value alone (grad left 0), the same value
SplineValue spherical_spline(const std::vector<double>& cx, const std::vector<double>& cy,
                             const std::vector<double>& cz, const std::vector<double>& cw,
                             const Eigen::Vector4d& p, const Eigen::Vector3d& u) {
  Block f = Block::Zero(), gx = Block::Zero(), gy = Block::Zero(), gz = Block::Zero();
  for (std::size_t j = 0; j < cx.size(); j += kBlock) {
    const Block dx = u.x() - ConstBlockMap(cx.data() + j);
    const Block dy = u.y() - ConstBlockMap(cy.data() + j);
    const Block dz = u.z() - ConstBlockMap(cz.data() + j);
    const Block r = (dx * dx + dy * dy + dz * dz).sqrt();
    const Block w = ConstBlockMap(cw.data() + j);
    const Block wr = w * r;
    f += wr * r * r;  // c_j |u - u_j|^3
    if constexpr (kGradient) {
      const Block g = 3.0 * wr;  // gradient: 3 c_j |u - u_j| (u - u_j)
      gx += g * dx;
      gy += g * dy;
      gz += g * dz;
    }
  }
  SplineValue v;
  v.f = f.sum() + p(0) + p.tail<3>().dot(u);
  if constexpr (kGradient) v.grad = Eigen::Vector3d(gx.sum(), gy.sum(), gz.sum()) + p.tail<3>();
  return v;
}

}  // namespace

namespace {

// The hull variant's part of log s and its gradient: beyond the core a master radius r goes to
// R = s (r - eps/2) + s0 eps/2 (radial.h), so the smoothed master radius rho~_m = 1 / h_m
// goes to rho~_s when s = (rho~_s - cs) / (rho~_m - cm), cm = eps/2, cs = s0 eps/2.
template <bool kGradient = true>  // false: the value alone (grad left 0), the same value
SplineValue hull_log_ratio(const SmoothHullRadius& m, const SmoothHullRadius& s,
                           const Eigen::Vector3d& u, double cm, double cs) {
  Eigen::Vector3d gm, gs;
  const double hm = m.inverse_radius(u, kGradient ? &gm : nullptr),
               hs = s.inverse_radius(u, kGradient ? &gs : nullptr);
  // d/du log(1/h - c) = -grad h / (h (1 - c h))
  const double km = 1.0 - cm * hm, ks = 1.0 - cs * hs;
  SplineValue v;
  v.f = std::log(ks / hs) - std::log(km / hm);
  if constexpr (kGradient) v.grad = gm / (hm * km) - gs / (hs * ks);
  return v;
}

}  // namespace

RadialMap::LogStretch RadialMap::hull_part(const Eigen::Vector3d& u) const {
  const double half = 0.5 * parts_.core_radius;
  return hull_log_ratio(master_hull_, slave_hull_, u, half, parts_.core_scale * half);
}

RadialMap::Shell RadialMap::shell(const Eigen::Vector3d& u) const {
  const RadialParts& p = parts_;
  // The three lists this direction reads, fetched at once: on the first call in a part of the
  // workspace they come from memory, and one after the other they cost several times more.
  master_hull_.prefetch(u);
  slave_hull_.prefetch(u);
  bump_cells_.prefetch(DirectionCells::cell_of(u), bump_w_.data());
  Eigen::Vector3d gm, gs;
  const double hm = master_hull_.inverse_radius(u, &gm), hs = slave_hull_.inverse_radius(u, &gs);
  const SplineValue c = wendland_correction(bump_cells_, bump_w_, p.hulls.correction_support, u);
  // The target radius T = (1 - margin) e^c / h_s, and tau = T / rho = T h_m.
  const double tau = (1.0 - p.hulls.margin) * std::exp(c.f) * hm / hs;
  const Eigen::Vector3d grad_tau = tau * (c.grad - gs / hs + gm / hm);
  const ShellRamp::Coefficients k = ramp_.coefficients(tau, p.core_scale);
  Shell out;
  out.D = k.D;
  out.grad_D = k.dD_dtau * grad_tau;
  out.e = k.e;
  out.grad_e = (ramp_.dip() * ramp_.h1()) * out.grad_D;
  out.rho = 1.0 / hm;
  out.grad_rho = -gm / (hm * hm);
  return out;
}

void RadialMap::fit_shell(const Eigen::MatrixX3d& U, const Eigen::VectorXd& rho_m,
                          const Eigen::VectorXd& rho_s, const std::vector<Eigen::Index>& pair,
                          Eigen::VectorXd& values) {
  // s0: the smallest ratio tau of the target radius to the master radius, over the landmarks
  // and the centres of the cube map's cells, so that D >= 0 there and the floor is far away
  // (it engages only below tau = s0 (1 - Psi(1) / 2)).
  const double keep = 1.0 - parts_.hulls.margin;
  const auto tau0 = [&](const Eigen::Vector3d& u) {
    return keep * master_hull_.inverse_radius(u) / slave_hull_.inverse_radius(u);
  };
  double s0 = (rho_s.array() / rho_m.array()).minCoeff();
  const DirectionCells& cells = DirectionCells::get();
  for (int c = 0; c < DirectionCells::kCount; ++c) s0 = std::min(s0, tau0(cells.centres.col(c)));
  for (Eigen::Index j = 0; j < U.rows(); ++j) s0 = std::min(s0, tau0(U.row(j).transpose()));
  if (!(s0 > 0.0) || !std::isfinite(s0)) {
    if (const std::string why = soft_master_rounding(U, rho_m,
                                                     "reaches infinity in some "
                                                     "directions (no positive stretch)");
        !why.empty())
      throw ComputeError(why);
    throw ComputeError("radial map: the hulls give no positive stretch; check both boundaries");
  }
  parts_.core_scale = s0;
  // Landmark j: R(rho_m,j) = rho_s,j fixes D_j (R is affine in D, e = dip (s0 + h1 D)); the
  // correction c_j then scales the target radius so that the shell gives that D.
  const double P1 = ramp_.h1(), dip = ramp_.dip();
  values.resize(U.rows());
  for (Eigen::Index j = 0; j < U.rows(); ++j) {
    const Eigen::Vector3d u = U.row(j).transpose();
    const double hm = master_hull_.inverse_radius(u), hs = slave_hull_.inverse_radius(u);
    const ShellRamp::Value w = ramp_(rho_m(j) * hm);
    const double rho = 1.0 / hm, Psi = w.Psi;
    const double D =
        (rho_s(j) - s0 * rho_m(j) + dip * s0 * rho * w.E) / (rho * (Psi - dip * P1 * w.E));
    if (!(Psi > 1e-3 * P1) || !(D > -s0) || !std::isfinite(D)) {
      // On the master boundary, but inside the shell's start of a rounding too soft for this
      // hull: the sharpness is what to change, not the landmarks.
      if (const std::string why = soft_master_rounding(
              U, rho_m,
              "lies so far outside the boundary that landmark pair " + pair_number(pair, j) +
                  " lies where the stretch has hardly begun (at " + format_g(rho_m(j) * hm, 3) +
                  " of the rounded radius; it begins at " + format_g(parts_.hulls.shell_start) +
                  ")");
          !why.empty())
        throw ComputeError(why);
      throw ComputeError("radial map: landmark pair " + pair_number(pair, j) +
                         " lies deep inside the master hull (the landmarks must lie on the "
                         "master boundary); cast them on the master boundary");
    }
    const double tau = (s0 + P1 * floor_inverse(D, s0)) / ramp_.beta();
    values(j) = std::log(tau * rho * hs / keep);
  }
}

std::string RadialMap::soft_master_rounding(const Eigen::MatrixX3d& U, const Eigen::VectorXd& rho_m,
                                            const std::string& what) const {
  const double beta = parts_.hulls.master_sharpness;
  if (master_rounding_fits(master_hull_, ramp_, U, rho_m)) return "";  // not the rounding
  for (const double sharper : kSharperMaster) {
    if (!(sharper > beta)) continue;
    const SmoothHullRadius hull(parts_.hulls.master_planes, sharper, SmoothSide::Outer,
                                kShellMasterWindow, kShellMasterCells);
    if (master_rounding_fits(hull, ramp_, U, rho_m)) {
      return "radial map: " + param("hulls.master_sharpness") + " " + format_double(beta) +
             " is too low for this master hull: its outward rounding " + what + "; raise it to " +
             format_double(sharper) + " or more";
    }
  }
  return "";  // no sharper rounding helps: the landmarks themselves are off the boundary
}

void RadialMap::set_weights(const Eigen::VectorXd& weights) {
  assert(weights.size() == parts_.directions.rows());
  parts_.weights = weights;
  for (Eigen::Index j = 0; j < weights.size(); ++j) cw_[std::size_t(j)] = weights(j);
  for (std::size_t k = 0; k < bump_w_.size(); ++k)
    if (bump_cells_.index[k] >= 0) bump_w_[k] = weights(bump_cells_.index[k]);
}

RadialMap::LogStretch RadialMap::log_stretch(const Eigen::Vector3d& u) const {
  if (master_hull_.empty()) return spherical_spline(cx_, cy_, cz_, cw_, parts_.polynomial, u);
  SplineValue v = hull_part(u);
  const SplineValue c =
      wendland_correction(bump_cells_, bump_w_, parts_.hulls.correction_support, u);
  v.f += c.f + std::log1p(-parts_.hulls.margin);
  v.grad += c.grad;
  return v;
}

double RadialMap::stretch(const Eigen::Vector3d& u) const {
  if (is_shell()) return parts_.core_scale + shell(u).D;
  return std::exp(log_stretch(u).f);
}

void RadialMap::evaluate(const Eigen::Vector3d& x, Eigen::Vector3d& y, Eigen::Matrix3d& J) const {
  const RadialParts& p = parts_;
  const Eigen::Vector3d q = (x - p.master.origin).cwiseProduct(inv_master_scale_);
  const double r = q.norm();
  const double s0 = p.core_scale;
  Eigen::Matrix3d Jq;
  Eigen::Vector3d qs;
  if (!(r > 0.0)) {  // the origin itself (or NaN, which propagates through q)
    qs = s0 * q;
    Jq = s0 * Eigen::Matrix3d::Identity();
  } else if (is_shell()) {
    const Eigen::Vector3d u = q / r;
    const Shell sh = shell(u);
    const double t = r / sh.rho;
    const ShellRamp::Value w = ramp_(t);
    // R = s0 r + rho (D Psi(t) - e E(t)); at fixed r, d(rho Psi(r / rho)) / d rho = Psi - t H,
    // and the same for E and S.
    const double R_over_r = s0 + (sh.D * w.Psi - sh.e * w.E) / t;
    const double dR_dr = s0 + sh.D * w.H - sh.e * w.S;
    const Eigen::Vector3d grad_R =
        (sh.rho * w.Psi) * sh.grad_D - (sh.rho * w.E) * sh.grad_e +
        (sh.D * (w.Psi - t * w.H) - sh.e * (w.E - t * w.S)) * sh.grad_rho;
    const Eigen::Vector3d tangential = (grad_R - u * u.dot(grad_R)) / r;
    qs = R_over_r * q;
    Jq = R_over_r * Eigen::Matrix3d::Identity() + (dR_dr - R_over_r) * (u * u.transpose()) +
         u * tangential.transpose();
  } else {
    const Eigen::Vector3d u = q / r;
    const SplineValue sv = log_stretch(u);
    const double s = std::exp(sv.f);
    const Eigen::Vector3d grad_s = s * sv.grad;
    const Eigen::Vector3d tangential = grad_s - u * u.dot(grad_s);  // P grad s
    const Blend b = blend(r, p.core_radius);
    const double delta = s - s0;
    // R = s0 r + delta psi(r); g_q = R u.
    qs = (s0 + delta * b.psi_over_r) * q;
    // J_q = s0 I + (psi / r) (u (P grad s)^T + delta P) + delta H u u^T   (radial.h)
    const Eigen::Matrix3d uu = u * u.transpose();
    Jq = (s0 + b.psi_over_r * delta) * Eigen::Matrix3d::Identity() +
         b.psi_over_r * (u * tangential.transpose()) + delta * (b.H - b.psi_over_r) * uu;
  }
  y = p.slave.origin + p.slave.scale.cwiseProduct(qs);
  J = p.slave.scale.asDiagonal() * Jq * inv_master_scale_.asDiagonal();
}

Eigen::Vector3d RadialMap::operator()(const Eigen::Vector3d& x) const {
  // g(x) alone: evaluate()'s y, step for step and so bit for bit, with the value-only forms of
  // the hull radii, the correction and the spline (what only the Jacobian needs, their
  // gradients, left out).
  const RadialParts& p = parts_;
  const Eigen::Vector3d q = (x - p.master.origin).cwiseProduct(inv_master_scale_);
  const double r = q.norm();
  const double s0 = p.core_scale;
  Eigen::Vector3d qs;
  if (!(r > 0.0)) {
    qs = s0 * q;
  } else if (is_shell()) {
    // shell(u)'s D, e and rho, and R / r.
    const Eigen::Vector3d u = q / r;
    master_hull_.prefetch(u);
    slave_hull_.prefetch(u);
    bump_cells_.prefetch(DirectionCells::cell_of(u), bump_w_.data());
    const double hm = master_hull_.inverse_radius(u), hs = slave_hull_.inverse_radius(u);
    const double c =
        wendland_correction<false>(bump_cells_, bump_w_, p.hulls.correction_support, u).f;
    const double tau = (1.0 - p.hulls.margin) * std::exp(c) * hm / hs;
    const ShellRamp::Coefficients k = ramp_.coefficients(tau, p.core_scale);
    const double D = k.D, e = k.e;
    const double rho = 1.0 / hm;
    const double t = r / rho;
    const ShellRamp::Value w = ramp_(t);
    qs = (s0 + (D * w.Psi - e * w.E) / t) * q;
  } else {
    // log_stretch(u).f, then R / r.
    const Eigen::Vector3d u = q / r;
    double f = 0.0;
    if (master_hull_.empty()) {
      f = spherical_spline<false>(cx_, cy_, cz_, cw_, p.polynomial, u).f;
    } else {
      const double half = 0.5 * p.core_radius;
      f = hull_log_ratio<false>(master_hull_, slave_hull_, u, half, p.core_scale * half).f;
      f += wendland_correction<false>(bump_cells_, bump_w_, p.hulls.correction_support, u).f +
           std::log1p(-p.hulls.margin);
    }
    const double s = std::exp(f);
    const Blend b = blend(r, p.core_radius);
    const double delta = s - s0;
    qs = (s0 + delta * b.psi_over_r) * q;
  }
  return p.slave.origin + p.slave.scale.cwiseProduct(qs);
}

Eigen::Matrix3d RadialMap::jacobian(const Eigen::Vector3d& x) const {
  Eigen::Vector3d y;
  Eigen::Matrix3d J;
  evaluate(x, y, J);
  return J;
}

Eigen::Vector3d RadialMap::inverse(const Eigen::Vector3d& y) const {
  const RadialParts& p = parts_;
  const Eigen::Vector3d qs = (y - p.slave.origin).cwiseQuotient(p.slave.scale);
  const double rho = qs.norm();
  if (!(rho > 0.0)) return p.master.origin + p.master.scale.cwiseProduct(qs / p.core_scale);
  const Eigen::Vector3d u = qs / rho;
  if (is_shell()) {
    const Shell sh = shell(u);
    const double s0 = p.core_scale, a = p.hulls.shell_start;
    const auto R = [&](double r) {
      const ShellRamp::Value w = ramp_(r / sh.rho);
      return s0 * r + sh.D * sh.rho * w.Psi - sh.e * sh.rho * w.E;
    };
    double r = 0.0;
    if (rho <= s0 * a * sh.rho) {
      r = rho / s0;  // inside the shell's start the map is s0 q
    } else if (const double R1 = R(sh.rho); rho >= R1) {
      r = sh.rho + (rho - R1) / (s0 + sh.D * ramp_.h1() - sh.e);  // beyond, R is affine in r
    } else {  // R is increasing in r: bisect over the shell
      double lo = a * sh.rho, hi = sh.rho;
      for (int it = 0; it < 200 && hi - lo > 1e-16 * sh.rho; ++it) {
        const double mid = 0.5 * (lo + hi);
        (R(mid) < rho ? lo : hi) = mid;
      }
      r = 0.5 * (lo + hi);
    }
    return p.master.origin + p.master.scale.cwiseProduct(r * u);
  }
  const double s = stretch(u), s0 = p.core_scale, eps = p.core_radius;
  // Beyond the core, R = s (r - eps/2) + s0 eps/2 is affine in r.
  double r = (rho - 0.5 * s0 * eps) / s + 0.5 * eps;
  if (r < eps) {
    // Inside the core R(r) = s0 r + (s - s0) eps (t^3 - t^4/2), increasing in r: bisect.
    double lo = 0.0, hi = eps;
    for (int it = 0; it < 100 && hi - lo > 1e-17 * eps; ++it) {
      const double mid = 0.5 * (lo + hi), t = mid / eps;
      const double R = s0 * mid + (s - s0) * eps * t * t * t * (1.0 - 0.5 * t);
      (R < rho ? lo : hi) = mid;
    }
    r = 0.5 * (lo + hi);
  }
  return p.master.origin + p.master.scale.cwiseProduct(r * u);
}

RadialMap fit_radial(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target,
                     const RadialFrame& master, const RadialFrame& slave,
                     const RadialOptions& options, const RadialHulls& hulls) {
  check_frame(master, "master");
  check_frame(slave, "slave");
  if (source.rows() != target.rows()) {
    throw InputError("radial map: " + std::to_string(source.rows()) + " master and " +
                     std::to_string(target.rows()) +
                     " slave landmarks; give one slave landmark per master landmark");
  }
  if (!(options.core_fraction > 0.0 && options.core_fraction < 1.0)) {
    throw InputError("radial map: core_fraction " + std::to_string(options.core_fraction) +
                     " must lie in (0, 1)");
  }
  if (!source.allFinite() || !target.allFinite()) {
    throw InputError("radial map: a landmark is not finite; remove it");
  }
  const Eigen::Index n = source.rows();
  // The interpolation is a dense n x n solve: beyond a few thousand directions it costs
  // minutes and gigabytes, and the boundary is followed by the hulls, not by more rays.
  constexpr Eigen::Index kMaxPairs = 3000;
  if (n > kMaxPairs) {
    throw InputError("radial map: " + std::to_string(n) +
                     " landmark pairs; the radial model "
                     "takes at most " +
                     std::to_string(kMaxPairs) + " (cast fewer rays: " + param("landmarks.count") +
                     ")");
  }
  const Eigen::Vector3d inv_m = master.scale.cwiseInverse(), inv_s = slave.scale.cwiseInverse();
  // Directions and radii in the normalised frames; pairs sharing a direction are merged.
  Eigen::MatrixX3d U(n, 3);
  Eigen::VectorXd rho_m(n), rho_s(n);
  Eigen::Index kept = 0;
  std::vector<Eigen::Index> pair;  // of each direction kept: the (first) landmark pair giving it
  pair.reserve(static_cast<std::size_t>(n));
  const double cos_tol = std::cos(options.direction_tolerance);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d qm = (source.row(i).transpose() - master.origin).cwiseProduct(inv_m);
    const Eigen::Vector3d qs = (target.row(i).transpose() - slave.origin).cwiseProduct(inv_s);
    const double rm = qm.norm(), rs = qs.norm();
    if (!(rm > 1e-12) || !(rs > 1e-12)) {
      throw InputError("radial map: landmark pair " + std::to_string(i + 1) +
                       " sits at its ray origin; every landmark must lie on the boundary, away "
                       "from the origin");
    }
    const Eigen::Vector3d um = qm / rm, us = qs / rs;
    if (um.dot(us) < cos_tol) {
      throw InputError(
          "radial map: landmark pair " + std::to_string(i + 1) + " (master " +
          point_text(source.row(i).transpose()) + ", slave " +
          point_text(target.row(i).transpose()) + ") is not on a common ray of the two frames (" +
          std::to_string(std::acos(std::clamp(um.dot(us), -1.0, 1.0)) * 180.0 / std::numbers::pi) +
          " degrees apart); the radial model needs ray landmarks (paper-rays or fibonacci) cast "
          "from these origins");
    }
    bool merged = false;
    for (Eigen::Index k = 0; k < kept && !merged; ++k) {
      if (U.row(k).dot(um) < 1.0 - 1e-12) continue;
      const double a = rs / rm, b = rho_s(k) / rho_m(k);
      if (std::abs(a - b) > 1e-9 * std::max(a, b)) {
        throw InputError("radial map: landmark pairs " + pair_number(pair, k) + " and " +
                         std::to_string(i + 1) +
                         " share a direction but stretch it differently; a star-shaped "
                         "boundary is crossed once per ray (use the flow model otherwise)");
      }
      merged = true;
    }
    if (merged) continue;
    U.row(kept) = um.transpose();
    pair.push_back(i);
    rho_m(kept) = rm;
    rho_s(kept) = rs;
    ++kept;
  }
  if (kept < 4) {
    throw InputError("radial map: " + std::to_string(kept) +
                     " distinct landmark directions; at least 4 are needed");
  }
  U.conservativeResize(kept, 3);
  rho_m.conservativeResize(kept);
  rho_s.conservativeResize(kept);

  RadialParts p;
  p.master = master;
  p.slave = slave;
  const Eigen::ArrayXd log_ratio = (rho_s.array() / rho_m.array()).log();
  p.core_scale = std::exp(log_ratio.mean());
  // eps keeps every landmark outside the core, and keeps R(eps) = (s0 + s) eps / 2 below
  // every slave radius, so the values below are > 0.
  double nearest_m = rho_m.minCoeff(), nearest_s = rho_s.minCoeff();
  if (!hulls.empty()) {  // the nearest facet of each hull, in every direction
    nearest_m = std::min(nearest_m, 1.0 / hulls.master_planes.rowwise().norm().maxCoeff());
    nearest_s = std::min(nearest_s, 1.0 / hulls.slave_planes.rowwise().norm().maxCoeff());
  }
  p.core_radius = options.core_fraction * std::min(nearest_m, nearest_s / p.core_scale);
  const double half = 0.5 * p.core_radius;
  // Beyond the core R(rho_m) = s (rho_m - eps/2) + s0 eps/2 must equal rho_s.
  Eigen::VectorXd f =
      ((rho_s.array() - p.core_scale * half) / (rho_m.array() - half)).log().matrix();
  // The hull variant: the spline carries only what the smoothed hulls' ratio misses.
  if (!hulls.empty()) {
    if (hulls.slave_planes.rows() == 0) {
      throw InputError("radial map: the hull variant needs the planes of both boundaries");
    }
    if (!(hulls.margin >= 0.0 && hulls.margin < 0.1)) {
      throw InputError("radial map: the hull variant's margin must lie in [0, 0.1)");
    }
    if (const double support = RadialHulls::support_of(hulls.profile);
        hulls.correction_support != support) {
      throw InputError(
          "radial map: the hull variant's correction support is " + format_double(support) +
          " with the " + (hulls.profile == RadialProfile::Shell ? "shell" : "core") +
          " profile, not " + format_double(hulls.correction_support) +
          " (RadialHulls::correction_support: a mapping file's reader takes that value only)");
    }
    // The map with no correction yet builds the two hulls' cell tables once.
    p.hulls = hulls;
    p.directions = U;
    p.weights = Eigen::VectorXd::Zero(kept);
    p.polynomial.setZero();
    p.source = source;
    p.target = target;
    RadialMap map(std::move(p));
    if (hulls.profile == RadialProfile::Shell) {
      map.fit_shell(U, rho_m, rho_s, pair, f);
    } else {
      for (Eigen::Index j = 0; j < kept; ++j)
        f(j) -= map.hull_part(U.row(j).transpose()).f + std::log1p(-hulls.margin);
    }
    // The correction: Wendland bumps about the landmark directions, zero between them, so the
    // margin holds there and every landmark is exact.
    Eigen::MatrixXd K(kept, kept);
    for (Eigen::Index j = 0; j < kept; ++j) {
      for (Eigen::Index k = 0; k <= j; ++k) {
        const double q = (U.row(j) - U.row(k)).norm() / hulls.correction_support;
        const double a = std::max(0.0, 1.0 - q);
        K(j, k) = K(k, j) = a * a * a * a * (4.0 * q + 1.0);
      }
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(K);
    const Eigen::VectorXd c = llt.solve(f);
    if (llt.info() != Eigen::Success || !c.allFinite()) {
      throw ComputeError(
          "radial map: the landmark correction is singular (repeated landmark "
          "directions); cast rays in distinct directions");
    }
    map.set_weights(c);
    return map;
  }

  // Interpolating spline: [K P; P^T 0] [c; p] = [f; 0], K_jk = |u_j - u_k|^3, P = [1 u].
  const Eigen::Index m = kept;
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(m + 4, m + 4);
  for (Eigen::Index j = 0; j < m; ++j) {
    for (Eigen::Index k = 0; k < j; ++k) {
      const double d = (U.row(j) - U.row(k)).norm();
      L(j, k) = L(k, j) = d * d * d;
    }
    L(j, m) = L(m, j) = 1.0;
    for (int c = 0; c < 3; ++c) L(j, m + 1 + c) = L(m + 1 + c, j) = U(j, c);
  }
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m + 4);
  rhs.head(m) = f;
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(L);
  const Eigen::VectorXd sol = lu.solve(rhs);
  if (!sol.allFinite() ||
      (L * sol - rhs).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + f.cwiseAbs().maxCoeff())) {
    throw ComputeError(
        "radial map: the spherical spline through " + std::to_string(m) +
        " landmark directions is singular (the directions are coplanar or nearly repeated); "
        "cast more rays in other directions");
  }
  p.directions = U;
  p.weights = sol.head(m);
  p.polynomial = sol.tail<4>();
  p.source = source;
  p.target = target;
  return RadialMap(std::move(p));
}

}  // namespace workspan
