// SPDX-License-Identifier: GPL-3.0-or-later
#include "support/shapes.h"

#include <cmath>
#include <numbers>
#include <random>

#include "mesh/primitives.h"

namespace workspan {
namespace {

constexpr double kPi = std::numbers::pi;

struct Dims {
  double outer = 0.0, inner = 0.0, height = 0.0;  // radii and height (metres)
  double theta0 = 0.0, span = 2.0 * kPi;          // angular extent of a ring sector
};

Dims dims(TestShape s) {
  switch (s) {
    case TestShape::Box:
      return {};
    case TestShape::Cylinder:
      return {0.10, 0.0, 0.20};
    case TestShape::Sphere:
      return {0.10, 0.0, 0.0};
    case TestShape::HollowCylinder:
      return {0.10, 0.06, 0.20};
    case TestShape::CShape:
      return {0.12, 0.06, 0.15, kPi / 4.0, 1.5 * kPi};
  }
  return {};
}

const Eigen::Vector3d kBox(0.30, 0.20, 0.15);

Eigen::Vector3d half_extent(TestShape s) {
  const Dims d = dims(s);
  switch (s) {
    case TestShape::Box:
      return kBox / 2.0;
    case TestShape::Sphere:
      return Eigen::Vector3d::Constant(d.outer);
    default:
      return Eigen::Vector3d(d.outer, d.outer, d.height / 2.0);
  }
}

bool contains(TestShape s, const Eigen::Vector3d& p) {
  const Dims d = dims(s);
  switch (s) {
    case TestShape::Box:
      return (p.cwiseAbs() - kBox / 2.0).maxCoeff() <= 0.0;
    case TestShape::Sphere:
      return p.norm() <= d.outer;
    default: {
      const double rho2 = p.x() * p.x() + p.y() * p.y();
      if (std::abs(p.z()) > d.height / 2.0 || rho2 > d.outer * d.outer ||
          rho2 < d.inner * d.inner) {
        return false;
      }
      if (d.span >= 2.0 * kPi) return true;
      double a = std::atan2(p.y(), p.x()) - d.theta0;
      while (a < 0.0) a += 2.0 * kPi;
      return a <= d.span;
    }
  }
}

}  // namespace

std::vector<TestShape> test_shapes() {
  return {TestShape::Box, TestShape::Cylinder, TestShape::Sphere, TestShape::HollowCylinder,
          TestShape::CShape};
}

std::string shape_name(TestShape s) {
  switch (s) {
    case TestShape::Box:
      return "box";
    case TestShape::Cylinder:
      return "cylinder";
    case TestShape::Sphere:
      return "sphere";
    case TestShape::HollowCylinder:
      return "hollow-cylinder";
    case TestShape::CShape:
      return "c-shape";
  }
  return "?";
}

double shape_volume(TestShape s) {
  const Dims d = dims(s);
  switch (s) {
    case TestShape::Box:
      return kBox.prod();
    case TestShape::Sphere:
      return 4.0 / 3.0 * kPi * std::pow(d.outer, 3);
    default:
      return d.span / 2.0 * (d.outer * d.outer - d.inner * d.inner) * d.height;
  }
}

std::vector<bool> shape_contains(TestShape s, const Eigen::MatrixX3d& P) {
  std::vector<bool> in(static_cast<std::size_t>(P.rows()));
  for (Eigen::Index i = 0; i < P.rows(); ++i) in[i] = contains(s, P.row(i).transpose());
  return in;
}

TriangleMesh shape_mesh(TestShape s, int segments) {
  const Dims d = dims(s);
  switch (s) {
    case TestShape::Box:
      return box_mesh(-kBox / 2.0, kBox / 2.0);
    case TestShape::Cylinder:
      return cylinder_mesh(d.outer, -d.height / 2.0, d.height / 2.0, segments);
    case TestShape::Sphere:
      return uv_sphere_mesh(d.outer, segments);
    default:
      return ring_sector_mesh(d.inner, d.outer, d.height, d.theta0, d.span, segments);
  }
}

Eigen::MatrixX3d sample_shape(TestShape s, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Eigen::Vector3d half = half_extent(s);
  Eigen::MatrixX3d P(n, 3);
  for (int i = 0; i < n;) {
    const Eigen::Vector3d p(unit(rng) * half.x(), unit(rng) * half.y(), unit(rng) * half.z());
    if (contains(s, p)) P.row(i++) = p.transpose();
  }
  return P;
}

}  // namespace workspan
