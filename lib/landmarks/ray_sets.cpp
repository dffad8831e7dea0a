// SPDX-License-Identifier: GPL-3.0-or-later
#include "landmarks/ray_sets.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

#include "common/error.h"
#include "common/format.h"

namespace workspan {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

Eigen::MatrixX3d paper_ray_directions(const PaperRayOptions& o) {
  if (o.d < 2) {
    throw InputError(param("landmarks.d") + " " + std::to_string(o.d) +
                     " is too small; eq. 11 needs d >= 2");
  }
  if (o.d > kMaxRayGridD) {
    throw InputError(param("landmarks.d") + " " + std::to_string(o.d) + " casts more than " +
                     std::to_string(kMaxRays) + " rays; use d <= " + std::to_string(kMaxRayGridD));
  }
  if (!std::isfinite(o.c_theta) || !std::isfinite(o.c_phi)) {
    throw InputError("the constants of eq. 11 must be finite numbers; got " +
                     param("landmarks.c_theta") + " " + format_g(o.c_theta) + " and " +
                     param("landmarks.c_phi") + " " + format_g(o.c_phi));
  }
  // Eq. 11 adds c to the angles 2 pi k / d: c and c + 2 pi cast the same rays, and a c far
  // beyond a turn drowns 2 pi k / d in rounding (c = 1e17 casts one theta for every k). One
  // turn either way is all that c can mean.
  for (const auto& [name, c, fallback] :
       {std::tuple{"landmarks.c_theta", o.c_theta, PaperRayOptions{}.c_theta},
        std::tuple{"landmarks.c_phi", o.c_phi, PaperRayOptions{}.c_phi}}) {
    if (!(std::abs(c) < 2.0 * kPi)) {
      throw InputError(param(name) + " " + format_double(c) +
                       " is not an angle within one turn: eq. 11 adds it to the angles 2 pi k / "
                       "d, so c and c + 2 pi cast the same rays; give it in radians, between -2 "
                       "pi and 2 pi exclusive (the default is " +
                       format_g(fallback) + ")");
    }
  }
  Eigen::MatrixX3d D(static_cast<Eigen::Index>(o.d) * o.d, 3);
  for (int k = 1; k <= o.d; ++k) {
    const double theta = 2.0 * kPi * k / o.d + o.c_theta;  // eq. 11
    for (int l = 1; l <= o.d; ++l) {
      const double phi = 2.0 * kPi * l / o.d + o.c_phi;  // eq. 11
      const Eigen::Index row = static_cast<Eigen::Index>(k - 1) * o.d + (l - 1);
      D.row(row) << std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
          std::cos(theta);  // eq. 10, divided by rho
    }
  }
  return D;
}

Eigen::MatrixX3d fibonacci_directions(int count) {
  if (count < 5) {
    throw InputError(param("landmarks.count") + " " + std::to_string(count) +
                     " is too small; a spline in 3D needs at least 5 rays");
  }
  if (count > kMaxRays) {
    throw InputError(param("landmarks.count") + " " + std::to_string(count) +
                     " is too large; use at most " + std::to_string(kMaxRays) + " rays");
  }
  const double golden_angle = kPi * (3.0 - std::sqrt(5.0));
  Eigen::MatrixX3d D(count, 3);
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden_angle * i;
    D.row(i) << r * std::cos(phi), r * std::sin(phi), z;
  }
  return D;
}

RaySetStatistics ray_set_statistics(const Eigen::MatrixX3d& D, double tolerance) {
  RaySetStatistics s;
  s.rays = static_cast<int>(D.rows());
  s.tolerance = tolerance;
  s.min_separation = std::numeric_limits<double>::infinity();
  if (D.rows() < 2) return s;
  // Sweep in z: two unit vectors at angle a differ by at most 2 sin(a / 2) <= a in z, so
  // only neighbours within the current best angle (and the tolerance) in z need a look.
  std::vector<Eigen::Index> order(static_cast<std::size_t>(D.rows()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return D(a, 2) < D(b, 2); });
  std::vector<bool> repeat(static_cast<std::size_t>(D.rows()), false);
  for (std::size_t a = 0; a < order.size(); ++a) {
    const Eigen::Vector3d u = D.row(order[a]);
    for (std::size_t b = a + 1; b < order.size(); ++b) {
      const double dz = D(order[b], 2) - u.z();
      if (dz > std::max(s.min_separation, tolerance) * 1.0000001) break;
      const double angle = angle_between(u, D.row(order[b]));
      s.min_separation = std::min(s.min_separation, angle);
      if (angle <= tolerance) repeat[static_cast<std::size_t>(std::max(order[a], order[b]))] = true;
    }
  }
  s.repeats = static_cast<int>(std::count(repeat.begin(), repeat.end(), true));
  return s;
}

}  // namespace workspan
