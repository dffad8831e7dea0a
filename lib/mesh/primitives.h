// SPDX-License-Identifier: GPL-3.0-or-later
// Primitive shapes as closed triangle meshes: box, prism, cylinder, ring sector, icosphere,
// octahedron sphere and UV sphere. Each returns V #V by 3 and F #F by 3, closed and manifold,
// every face counter-clockwise seen from outside (outward orientation, positive volume).
//
// Where earlier copies built the same shape with another split of the faces or another face
// order, a parameter keeps each caller's mesh bit for bit (BoxDiagonal, CylinderFaces): the
// object regions of demo/, the analytic test shapes and the tests' boxes and cylinders come
// out as they did.
#pragma once

#include <Eigen/Core>

#include "mesh/mesh.h"

namespace workspan {

/// Which diagonal splits each side of box_mesh in two (the same box otherwise).
enum class BoxDiagonal {
  ThroughLowestCorner,  ///< the diagonal through the side's lowest-numbered corner (demo/'s boxes)
  OtherDiagonal,        ///< the other one (the tests' boxes)
};

/// The axis-aligned box [lo, hi].
/// @return V 8 by 3: corner i has x from bit 0 of i (lo.x when clear, hi.x when set), y from
///         bit 1, z from bit 2; F 12 by 3: two triangles per side, sides in the order z = lo,
///         z = hi, y = lo, y = hi, x = lo, x = hi
TriangleMesh box_mesh(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                      BoxDiagonal diagonal = BoxDiagonal::ThroughLowestCorner);

/// The right prism over a convex polygon, from z = -height / 2 to height / 2.
/// @param[in] polygon  #P by 2 corners (x, y), counter-clockwise seen from +z, #P >= 3
/// @return V 2 #P by 3: corner k at the bottom in row 2 k, at the top in row 2 k + 1;
///         F (4 #P - 4) by 3: the #P side quads (two triangles each, corner k to k + 1), then
///         the caps as fans from corner 0, a top and a bottom triangle in turn
TriangleMesh prism_mesh(const Eigen::MatrixX2d& polygon, double height);

/// The order of cylinder_mesh's faces (the same triangles either way).
enum class CylinderFaces {
  SidesThenCaps,  ///< every side triangle, band by band, then the caps, bottom and top in turn
  BySegment,      ///< segment by segment: its side triangles band by band, its bottom, its top
};

/// A closed cylinder of `radius` around the z axis from z = z0 to z1 > z0: a regular
/// `segments`-gon (segments >= 3, first corner on +x, counter-clockwise seen from +z) at each
/// of rings + 1 heights z0 + (z1 - z0) r / rings, r = 0 .. rings, capped by fans around a
/// centre vertex.
/// @return V (segments (rings + 1) + 2) by 3: ring r's corner s in row r segments + s, then
///         the bottom centre (z0), then the top centre (z1);
///         F 2 segments (rings + 1) by 3 in the given order
TriangleMesh cylinder_mesh(double radius, double z0, double z1, int segments, int rings = 1,
                           CylinderFaces order = CylinderFaces::SidesThenCaps);

/// A ring between radii 0 < inner < outer around the z axis, from z = -height / 2 to
/// height / 2, over the angles theta0 .. theta0 + span (radians; a full ring when
/// span >= 2 pi, else a sector closed by two flat ends). The angle is cut into n steps:
/// `segments` for the full ring, else max(2, ceil(segments span / (2 pi))).
/// @return V 4 n by 3 (full) or 4 (n + 1) by 3 (sector): per angle step k, the outer bottom,
///         outer top, inner bottom and inner top vertex; F 8 n by 3 (full) or 8 n + 4 by 3
///         (sector): per step the outer wall, inner wall, top and bottom quads (two triangles
///         each), then the sector's two ends
TriangleMesh ring_sector_mesh(double inner, double outer, double height, double theta0, double span,
                              int segments);

/// The icosphere: an icosahedron subdivided `subdivisions` times (each triangle into 4, the
/// new vertices at the edge midpoints pushed onto the sphere), of `radius` around `centre`.
/// @return V (10 4^subdivisions + 2) by 3: the icosahedron's 12 vertices, then each level's
///         midpoints in the order the faces first name them; F 20 4^subdivisions by 3
TriangleMesh icosphere_mesh(double radius, int subdivisions,
                            const Eigen::Vector3d& centre = Eigen::Vector3d::Zero());

/// The octahedron sphere: an octahedron (vertices on the axes) subdivided like icosphere_mesh,
/// of `radius` around `centre`; each corner triangle keeps its corner where the parent has it.
/// @return V (4 4^subdivisions + 2) by 3: the octahedron's 6 vertices (+x, -x, +y, -y, +z,
///         -z), then each level's midpoints; F 8 4^subdivisions by 3
TriangleMesh octahedron_sphere_mesh(double radius, int subdivisions,
                                    const Eigen::Vector3d& centre = Eigen::Vector3d::Zero());

/// The UV sphere of radius r around the origin: max(2, segments / 2) stacks of
/// max(3, segments) slices.
/// @return V (slices (stacks - 1) + 2) by 3: the north pole (0, 0, r), the rings from north to
///         south (slice j at azimuth 2 pi j / slices), the south pole; F 2 slices (stacks - 1)
///         by 3
TriangleMesh uv_sphere_mesh(double r, int segments);

}  // namespace workspan
