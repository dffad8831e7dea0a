// SPDX-License-Identifier: GPL-3.0-or-later
#include "demo/objects.h"

#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "boundary/measures.h"
#include "common/error.h"

namespace workspan::demo {

namespace {

void require_positive(double v, const char* what) {
  if (!(std::isfinite(v) && v > 0.0)) {
    throw InputError(std::string(what) + " must be a positive number of metres (got " +
                     std::to_string(v) + ")");
  }
}

TriangleMesh box_mesh(const Eigen::Vector3d& size) {
  TriangleMesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    m.V.row(i) << ((i & 1) ? 0.5 : -0.5) * size.x(), ((i & 2) ? 0.5 : -0.5) * size.y(),
        ((i & 4) ? 0.5 : -0.5) * size.z();
  }
  // Two triangles per face, counter-clockwise seen from outside.
  m.F.resize(12, 3);
  m.F << 0, 2, 3, 0, 3, 1,  // z = min
      4, 5, 7, 4, 7, 6,     // z = max
      0, 1, 5, 0, 5, 4,     // y = min
      2, 6, 7, 2, 7, 3,     // y = max
      0, 4, 6, 0, 6, 2,     // x = min
      1, 3, 7, 1, 7, 5;     // x = max
  return m;
}

TriangleMesh cylinder_mesh(double radius, double height, int segments) {
  TriangleMesh m;
  const int n = segments;
  m.V.resize(2 * n + 2, 3);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    m.V.row(i) << radius * std::cos(a), radius * std::sin(a), -0.5 * height;
    m.V.row(n + i) << radius * std::cos(a), radius * std::sin(a), 0.5 * height;
  }
  m.V.row(2 * n) << 0.0, 0.0, -0.5 * height;
  m.V.row(2 * n + 1) << 0.0, 0.0, 0.5 * height;
  m.F.resize(4 * n, 3);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.F.row(4 * i) << i, j, n + j;
    m.F.row(4 * i + 1) << i, n + j, n + i;
    m.F.row(4 * i + 2) << 2 * n, j, i;              // bottom, normal -z
    m.F.row(4 * i + 3) << 2 * n + 1, n + i, n + j;  // top, normal +z
  }
  return m;
}

TriangleMesh icosphere_mesh(double radius, int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> V = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& v : V) v.normalize();
  std::vector<Eigen::Vector3i> F = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint;
    const auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto found = midpoint.find(key);
      if (found != midpoint.end()) return found->second;
      V.push_back((V[a] + V[b]).normalized());
      const int index = static_cast<int>(V.size()) - 1;
      midpoint.emplace(key, index);
      return index;
    };
    std::vector<Eigen::Vector3i> next;
    next.reserve(4 * F.size());
    for (const auto& f : F) {
      const int ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({f[1], bc, ab});
      next.push_back({f[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    F = std::move(next);
  }
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = radius * V[i];
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = F[i];
  return m;
}

}  // namespace

ObjectRegion container_region(double width, double depth, double height) {
  require_positive(width, "container width");
  require_positive(depth, "container depth");
  require_positive(height, "container height");
  ObjectRegion r;
  r.shape = ObjectShape::Box;
  r.box_size = {width, depth, height};
  r.name = "container";
  return r;
}

ObjectRegion mug_region(double diameter, double height) {
  require_positive(diameter, "mug diameter");
  require_positive(height, "mug height");
  ObjectRegion r;
  r.shape = ObjectShape::Cylinder;
  r.radius = 0.5 * diameter;
  r.height = height;
  r.name = "mug";
  return r;
}

ObjectRegion pot_region(double diameter, double height) {
  require_positive(diameter, "pot diameter");
  require_positive(height, "pot height");
  ObjectRegion r = mug_region(diameter, height);
  r.name = "pot";
  return r;
}

ObjectRegion sphere_region(double radius) {
  require_positive(radius, "sphere radius");
  ObjectRegion r;
  r.shape = ObjectShape::Sphere;
  r.radius = radius;
  r.name = "sphere";
  return r;
}

ObjectRegion mesh_region(const TriangleMesh& mesh, const std::string& what) {
  require_closed(mesh, what);
  ObjectRegion r;
  r.shape = ObjectShape::Mesh;
  r.mesh = mesh;
  r.name = what;
  return r;
}

std::vector<bool> contains(const ObjectRegion& region, const Eigen::MatrixX3d& P, double margin) {
  std::vector<bool> in(static_cast<std::size_t>(P.rows()), false);
  if (region.shape == ObjectShape::Mesh) {
    in = inside(region.mesh, P);
    if (margin > 0.0) {
      const Eigen::MatrixX3d C = closest_points(region.mesh, P);
      for (Eigen::Index i = 0; i < P.rows(); ++i) {
        in[static_cast<std::size_t>(i)] =
            in[static_cast<std::size_t>(i)] && (P.row(i) - C.row(i)).norm() >= margin;
      }
    }
    return in;
  }
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d p = P.row(i).transpose();
    bool inside_p = false;
    switch (region.shape) {
      case ObjectShape::Box:
        inside_p = ((0.5 * region.box_size).array() - p.array().abs()).minCoeff() >= margin;
        break;
      case ObjectShape::Cylinder:
        inside_p = region.radius - p.head<2>().norm() >= margin &&
                   0.5 * region.height - std::abs(p.z()) >= margin;
        break;
      case ObjectShape::Sphere:
        inside_p = region.radius - p.norm() >= margin;
        break;
      case ObjectShape::Mesh:
        break;
    }
    in[static_cast<std::size_t>(i)] = inside_p;
  }
  return in;
}

double region_volume(const ObjectRegion& region) {
  switch (region.shape) {
    case ObjectShape::Box:
      return region.box_size.prod();
    case ObjectShape::Cylinder:
      return std::numbers::pi * region.radius * region.radius * region.height;
    case ObjectShape::Sphere:
      return 4.0 / 3.0 * std::numbers::pi * std::pow(region.radius, 3);
    case ObjectShape::Mesh:
      return volume(region.mesh);
  }
  return 0.0;
}

Eigen::Matrix<double, 2, 3> region_bounds(const ObjectRegion& region) {
  Eigen::Matrix<double, 2, 3> b;
  switch (region.shape) {
    case ObjectShape::Box:
      b.row(0) = -0.5 * region.box_size.transpose();
      b.row(1) = 0.5 * region.box_size.transpose();
      break;
    case ObjectShape::Cylinder:
      b.row(0) << -region.radius, -region.radius, -0.5 * region.height;
      b.row(1) << region.radius, region.radius, 0.5 * region.height;
      break;
    case ObjectShape::Sphere:
      b.row(0).setConstant(-region.radius);
      b.row(1).setConstant(region.radius);
      break;
    case ObjectShape::Mesh:
      b.row(0) = region.mesh.V.colwise().minCoeff();
      b.row(1) = region.mesh.V.colwise().maxCoeff();
      break;
  }
  return b;
}

TriangleMesh region_mesh(const ObjectRegion& region, int segments, int subdivisions) {
  switch (region.shape) {
    case ObjectShape::Box:
      return box_mesh(region.box_size);
    case ObjectShape::Cylinder:
      return cylinder_mesh(region.radius, region.height, segments);
    case ObjectShape::Sphere:
      return icosphere_mesh(region.radius, subdivisions);
    case ObjectShape::Mesh:
      return region.mesh;
  }
  return {};
}

}  // namespace workspan::demo
