// SPDX-License-Identifier: GPL-3.0-or-later
#include "boundary/shapes.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "boundary/measures.h"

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

class MeshBuilder {
 public:
  int vertex(double x, double y, double z) {
    V_.emplace_back(x, y, z);
    return static_cast<int>(V_.size()) - 1;
  }
  void tri(int a, int b, int c) { F_.emplace_back(a, b, c); }
  /// a, b, c, d counter-clockwise seen from outside.
  void quad(int a, int b, int c, int d) { tri(a, b, c), tri(a, c, d); }
  TriangleMesh mesh() const {
    TriangleMesh m;
    m.V.resize(static_cast<Eigen::Index>(V_.size()), 3);
    for (std::size_t i = 0; i < V_.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = V_[i];
    m.F.resize(static_cast<Eigen::Index>(F_.size()), 3);
    for (std::size_t i = 0; i < F_.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = F_[i];
    return m;
  }

 private:
  std::vector<Eigen::RowVector3d> V_;
  std::vector<Eigen::RowVector3i> F_;
};

/// Prism over a convex polygon (counter-clockwise from above), z from -h/2 to h/2.
TriangleMesh prism(const std::vector<Eigen::Vector2d>& polygon, double h) {
  MeshBuilder b;
  const int n = static_cast<int>(polygon.size());
  std::vector<int> lo(n), hi(n);
  for (int k = 0; k < n; ++k) {
    lo[k] = b.vertex(polygon[k].x(), polygon[k].y(), -h / 2.0);
    hi[k] = b.vertex(polygon[k].x(), polygon[k].y(), h / 2.0);
  }
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % n;
    b.quad(lo[k], lo[k1], hi[k1], hi[k]);
  }
  for (int k = 1; k + 1 < n; ++k) {
    b.tri(hi[0], hi[k], hi[k + 1]);
    b.tri(lo[0], lo[k + 1], lo[k]);
  }
  return b.mesh();
}

/// Ring (or ring sector) between radii d.inner > 0 and d.outer.
TriangleMesh ring(const Dims& d, int segments) {
  MeshBuilder b;
  const bool full = d.span >= 2.0 * kPi;
  const int n =
      full ? segments : std::max(2, static_cast<int>(std::ceil(segments * d.span / (2.0 * kPi))));
  const int count = full ? n : n + 1;
  std::vector<int> ob(count), ot(count), ib(count), it(count);
  const double z0 = -d.height / 2.0, z1 = d.height / 2.0;
  for (int k = 0; k < count; ++k) {
    const double a = d.theta0 + d.span * k / n;
    const double c = std::cos(a), s = std::sin(a);
    ob[k] = b.vertex(d.outer * c, d.outer * s, z0);
    ot[k] = b.vertex(d.outer * c, d.outer * s, z1);
    ib[k] = b.vertex(d.inner * c, d.inner * s, z0);
    it[k] = b.vertex(d.inner * c, d.inner * s, z1);
  }
  for (int k = 0; k < n; ++k) {
    const int k1 = (k + 1) % count;
    b.quad(ob[k], ob[k1], ot[k1], ot[k]);  // outer wall
    b.quad(ib[k], it[k], it[k1], ib[k1]);  // inner wall, facing the axis
    b.quad(ot[k], ot[k1], it[k1], it[k]);  // top
    b.quad(ob[k], ib[k], ib[k1], ob[k1]);  // bottom
  }
  if (!full) {
    b.quad(ib[0], ob[0], ot[0], it[0]);
    b.quad(ib[n], it[n], ot[n], ob[n]);
  }
  return b.mesh();
}

TriangleMesh uv_sphere(double r, int segments) {
  MeshBuilder b;
  const int stacks = std::max(2, segments / 2), slices = std::max(3, segments);
  const int north = b.vertex(0, 0, r);
  std::vector<std::vector<int>> v(stacks + 1, std::vector<int>(slices));
  for (int i = 1; i < stacks; ++i) {
    const double polar = kPi * i / stacks;
    for (int j = 0; j < slices; ++j) {
      const double az = 2.0 * kPi * j / slices;
      v[i][j] = b.vertex(r * std::sin(polar) * std::cos(az), r * std::sin(polar) * std::sin(az),
                         r * std::cos(polar));
    }
  }
  const int south = b.vertex(0, 0, -r);
  for (int j = 0; j < slices; ++j) {
    const int j1 = (j + 1) % slices;
    b.tri(v[1][j], v[1][j1], north);
    b.tri(v[stacks - 1][j], south, v[stacks - 1][j1]);
    for (int i = 1; i + 1 < stacks; ++i) b.quad(v[i + 1][j], v[i + 1][j1], v[i][j1], v[i][j]);
  }
  return b.mesh();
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
    case TestShape::Box: {
      const double x = kBox.x() / 2.0, y = kBox.y() / 2.0;
      return prism({{-x, -y}, {x, -y}, {x, y}, {-x, y}}, kBox.z());
    }
    case TestShape::Cylinder: {
      std::vector<Eigen::Vector2d> polygon;
      for (int k = 0; k < segments; ++k) {
        const double a = 2.0 * kPi * k / segments;
        polygon.emplace_back(d.outer * std::cos(a), d.outer * std::sin(a));
      }
      return prism(polygon, d.height);
    }
    case TestShape::Sphere:
      return uv_sphere(d.outer, segments);
    default:
      return ring(d, segments);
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
