// SPDX-License-Identifier: GPL-3.0-or-later
// The measure that needs no spatial search: the area (volume and the validity check are in
// mesh/check.cpp).
#include <Eigen/Geometry>

#include "mesh/exact/measures.h"

namespace workspan {
namespace {

Eigen::Vector3d corner(const TriangleMesh& m, Eigen::Index f, int k) {
  return m.V.row(m.F(f, k)).transpose();
}

}  // namespace

double area(const TriangleMesh& mesh) {
  double twice = 0.0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = corner(mesh, f, 0);
    twice += (corner(mesh, f, 1) - a).cross(corner(mesh, f, 2) - a).norm();
  }
  return twice / 2.0;
}

}  // namespace workspan
