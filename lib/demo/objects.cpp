// SPDX-License-Identifier: GPL-3.0-or-later
#include "demo/objects.h"

#include <cmath>
#include <numbers>
#include <optional>

#include "common/error.h"
#include "common/format.h"
#include "mesh/exact/measures.h"
#include "mesh/primitives.h"

namespace workspan::demo {

namespace {

void require_positive(double v, const char* what) {
  if (!(std::isfinite(v) && v > 0.0)) {
    throw InputError(std::string(what) + " (" + param("simulate.dimensions") +
                     ") must be a positive number of metres (got " + format_g(v) + ")");
  }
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
  // A demonstration is one continuous motion: in a mesh of several solids it stayed in the one
  // it started in (two spheres: every sample in one; 50 cubes: 1 visited), without a word. A
  // cavity is no gap: the motion goes around it (paths are checked inside the mesh).
  if (const MeshCheck c = require_closed(mesh, what); c.solids > 1) {
    throw InputError(what + " is " + std::to_string(c.solids) +
                     " separate solids (closed shells apart from each other); a demonstration "
                     "is one continuous motion, which cannot pass from one to another: keep the "
                     "shell of the one solid to demonstrate in and delete the others, or "
                     "simulate each solid from its own mesh");
  }
  ObjectRegion r;
  r.shape = ObjectShape::Mesh;
  r.mesh = mesh;
  r.query = std::make_shared<const MeshQuery>(mesh);
  r.name = what;
  return r;
}

std::vector<bool> contains(const ObjectRegion& region, const Eigen::MatrixX3d& P, double margin) {
  std::vector<bool> in(static_cast<std::size_t>(P.rows()), false);
  if (region.shape == ObjectShape::Mesh) {
    std::optional<MeshQuery> built;
    if (!region.query) built.emplace(region.mesh);
    const MeshQuery& query = region.query ? *region.query : *built;
    in = inside(query, P);
    if (margin > 0.0) {
      const Eigen::MatrixX3d C = closest_points(query, P);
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
      return box_mesh(-0.5 * region.box_size, 0.5 * region.box_size,
                      BoxDiagonal::ThroughLowestCorner);
    case ObjectShape::Cylinder:
      return cylinder_mesh(region.radius, -0.5 * region.height, 0.5 * region.height, segments, 1,
                           CylinderFaces::BySegment);
    case ObjectShape::Sphere:
      return icosphere_mesh(region.radius, subdivisions);
    case ObjectShape::Mesh:
      return region.mesh;
  }
  return {};
}

}  // namespace workspan::demo
