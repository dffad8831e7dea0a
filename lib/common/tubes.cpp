// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/tubes.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace workspan {

TriangleMesh line_tubes(const Eigen::MatrixX3d& V, const Eigen::MatrixX2i& E, double radius,
                        int sides) {
  TriangleMesh out;
  const Eigen::Index s = sides;
  out.V.resize(E.rows() * 2 * s, 3);
  out.F.resize(E.rows() * 4 * (s - 1), 3);
  Eigen::Index nv = 0, nf = 0;
  for (Eigen::Index e = 0; e < E.rows(); ++e) {
    const Eigen::Vector3d p = V.row(E(e, 0)), q = V.row(E(e, 1));
    const Eigen::Vector3d axis = q - p;
    const double length = axis.norm();
    if (!(length > 1e-12 * radius)) continue;
    const Eigen::Vector3d d = axis / length;
    // a, b, d right-handed: the rings run counter-clockwise seen from q.
    const Eigen::Vector3d a = d.unitOrthogonal(), b = d.cross(a);
    const Eigen::Index first = nv;
    for (int end = 0; end < 2; ++end) {
      const Eigen::Vector3d centre = end == 0 ? p : q;
      for (Eigen::Index k = 0; k < s; ++k) {
        const double t = 2.0 * std::numbers::pi * double(k) / double(s);
        out.V.row(nv++) = (centre + radius * (std::cos(t) * a + std::sin(t) * b)).transpose();
      }
    }
    const auto ring = [&](int end, Eigen::Index k) { return int(first + end * s + (k % s)); };
    for (Eigen::Index k = 0; k < s; ++k) {  // the side, two triangles per quad
      out.F.row(nf++) << ring(0, k), ring(0, k + 1), ring(1, k + 1);
      out.F.row(nf++) << ring(0, k), ring(1, k + 1), ring(1, k);
    }
    for (Eigen::Index k = 1; k + 1 < s; ++k) {  // the caps, fans: p's faces -d, q's faces +d
      out.F.row(nf++) << ring(0, 0), ring(0, k + 1), ring(0, k);
      out.F.row(nf++) << ring(1, 0), ring(1, k), ring(1, k + 1);
    }
  }
  out.V.conservativeResize(nv, 3);
  out.F.conservativeResize(nf, 3);
  return out;
}

double tube_radius(const Eigen::MatrixX3d& V, const Eigen::MatrixX2i& E) {
  if (E.rows() == 0) return 1e-3;
  Eigen::Vector3d lo = V.row(E(0, 0)), hi = lo;
  for (Eigen::Index e = 0; e < E.rows(); ++e) {
    for (int c = 0; c < 2; ++c) {
      lo = lo.cwiseMin(V.row(E(e, c)).transpose());
      hi = hi.cwiseMax(V.row(E(e, c)).transpose());
    }
  }
  const double diagonal = (hi - lo).norm();
  return diagonal > 0.0 && std::isfinite(diagonal) ? 0.0015 * diagonal : 1e-3;
}

}  // namespace workspan
