// SPDX-License-Identifier: GPL-3.0-or-later
// The radial kernels U(r) of the spline (eq. 2-3) and their radial derivatives.
//
// Shared by the dense fit (tps/spline.cpp), the sparse Wendland fit (tps/sparse/) and the
// evaluation code, so that every path uses the same definition, including U(0).
#pragma once

#include <cmath>

namespace workspan {

/// The kernel of the spline. The affine part b0 + b1 x + b2 y + b3 z is always present.
enum class Kernel {
  /// U(r) = r^2 ln(r^2), U(0) = 0: the paper's kernel (eq. 3). It is the bending-energy
  /// minimiser of eq. 1 in 2D; in 3D it is a valid (conditionally positive definite, order 2)
  /// kernel but not the minimiser.
  Paper,
  /// U(r) = r: Duchon's biharmonic spline, the function that minimises eq. 1 in 3D.
  Biharmonic,
  /// U(r) = (1 - r/R)^4_+ (4 r/R + 1): Wendland's C2 kernel with support radius R (positive
  /// definite in 3D); K is sparse when R is small against the landmark spread.
  Wendland,
};

/// The kernel's name as used on the command line and in mapping files: "paper",
/// "biharmonic", "wendland".
const char* kernel_name(Kernel kernel);

/// Parse a kernel name (see kernel_name). Returns false on anything else.
bool parse_kernel(const char* name, Kernel& out);

/// U(r). `r` and `support` (Wendland's R; ignored by the other kernels) in the same units.
inline double kernel_value(Kernel kernel, double r, double support) {
  switch (kernel) {
    case Kernel::Paper: {
      const double r2 = r * r;
      return r2 > 0.0 ? r2 * std::log(r2) : 0.0;  // the limit r -> 0 is 0 (eq. 3)
    }
    case Kernel::Biharmonic:
      return r;
    case Kernel::Wendland: {
      const double q = r / support;
      if (q >= 1.0) return 0.0;
      const double a = 1.0 - q;
      const double a2 = a * a;
      return a2 * a2 * (4.0 * q + 1.0);
    }
  }
  return 0.0;
}

/// dU/dr at r >= 0 (same units as kernel_value).
/// Paper: 2 r (ln r^2 + 1), 0 at r = 0. Biharmonic: 1. Wendland: -20 r/R^2 (1 - r/R)^3_+.
inline double kernel_derivative(Kernel kernel, double r, double support) {
  switch (kernel) {
    case Kernel::Paper: {
      const double r2 = r * r;
      return r2 > 0.0 ? 2.0 * r * (std::log(r2) + 1.0) : 0.0;
    }
    case Kernel::Biharmonic:
      return 1.0;
    case Kernel::Wendland: {
      const double q = r / support;
      if (q >= 1.0) return 0.0;
      const double a = 1.0 - q;
      return -20.0 * q / support * a * a * a;
    }
  }
  return 0.0;
}

/// (dU/dr) / r, the factor of the gradient: grad U(||d||) = (dU/dr / r) d. Finite at r = 0
/// for Paper (where the gradient is 0) and Wendland; for Biharmonic the cone U = r has no
/// gradient at its apex and this returns 0 there (the gradient of the symmetric part).
inline double kernel_derivative_over_r(Kernel kernel, double r, double support) {
  switch (kernel) {
    case Kernel::Paper: {
      const double r2 = r * r;
      return r2 > 0.0 ? 2.0 * (std::log(r2) + 1.0) : 0.0;
    }
    case Kernel::Biharmonic:
      return r > 0.0 ? 1.0 / r : 0.0;
    case Kernel::Wendland: {
      const double q = r / support;
      if (q >= 1.0) return 0.0;
      const double a = 1.0 - q;
      return -20.0 / (support * support) * a * a * a;
    }
  }
  return 0.0;
}

/// The sign s for which s * U is (conditionally) positive definite on the landmarks once the
/// affine part is projected out: +1 for Paper and Wendland, -1 for Biharmonic (-r is the
/// conditionally positive definite kernel of order 1). The fit adds s * lambda to the
/// diagonal of K so that smoothing always makes the system more definite, and the bending
/// energy is reported as s * sum w^T K w >= 0.
inline double kernel_sign(Kernel kernel) {
  return kernel == Kernel::Biharmonic ? -1.0 : 1.0;
}

}  // namespace workspan
