// SPDX-License-Identifier: GPL-3.0-or-later
// Object workspaces: the inside of the object the slave robot explores (the paper's Section
// IV: a rectangular container, a mug, a round pot), the unit sphere of its Figure 2, or any
// closed mesh (an object's CAD model).
//
// Frame: metres, the device base frame of workspan's simulator (docs/demonstrations.md, "Frame"):
// origin at the centre of the device's workspace, x to the user's right, y forward (away from the
// user), z up. Analytic objects are centred on the origin, their axis along z.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "mesh/query.h"

namespace workspan::demo {

enum class ObjectShape { Box, Cylinder, Sphere, Mesh };

/// The region the end-effector explores. Build one with the functions below.
struct ObjectRegion {
  ObjectShape shape = ObjectShape::Box;
  Eigen::Vector3d box_size{0.30, 0.18, 0.12};  ///< Box: width (x), depth (y), height (z), metres
  double radius = 0.0;                         ///< Cylinder, Sphere: radius, metres
  double height = 0.0;                         ///< Cylinder: height (z), metres
  TriangleMesh mesh;                           ///< Mesh: closed, outward-oriented
  /// Mesh: its prepared query (mesh_region builds it; shared by the copies of the region).
  /// Null: contains() builds one per call.
  std::shared_ptr<const MeshQuery> query;
  std::string name;  ///< for messages and tables
};

/// A rectangular food container, inside dimensions. Default 0.30 x 0.18 x 0.12 m: a common
/// 6-litre storage box, its depth kept under the Phantom Premium 1.5A's 191 mm.
ObjectRegion container_region(double width = 0.30, double depth = 0.18, double height = 0.12);
/// A mug, inside: 0.08 m diameter, 0.10 m high by default (a standard 350 ml mug).
ObjectRegion mug_region(double diameter = 0.08, double height = 0.10);
/// A cooking pot, inside: 0.24 m diameter, 0.14 m high by default (a 6-litre stock pot).
ObjectRegion pot_region(double diameter = 0.24, double height = 0.14);
/// The sphere of the paper's Figure 2 (unit radius by default).
ObjectRegion sphere_region(double radius = 1.0);
/// Any closed mesh as the region. Throws InputError naming `what` unless the mesh is closed,
/// manifold and outward-oriented (require_closed of mesh/check.h) and one solid (cavities
/// allowed): the region of one continuous motion.
ObjectRegion mesh_region(const TriangleMesh& mesh, const std::string& what);

/// For each row of P (#P by 3), true when it lies inside the region at least `margin`
/// metres from its surface. Mesh regions use inside() and closest_points() of
/// mesh/exact/measures.h on the region's query.
std::vector<bool> contains(const ObjectRegion& region, const Eigen::MatrixX3d& P,
                           double margin = 0.0);

/// The analytic volume (Box, Cylinder, Sphere) or the enclosed volume of the mesh, m^3.
double region_volume(const ObjectRegion& region);

/// Axis-aligned bounds: row 0 the minimum corner, row 1 the maximum corner.
Eigen::Matrix<double, 2, 3> region_bounds(const ObjectRegion& region);

/// The region's surface as a closed, outward-oriented triangle mesh. Cylinders are prisms
/// on a regular `segments`-gon inscribed in the circle; spheres are icospheres subdivided
/// `subdivisions` times, vertices on the sphere. A Mesh region returns its mesh.
TriangleMesh region_mesh(const ObjectRegion& region, int segments = 128, int subdivisions = 5);

}  // namespace workspan::demo
