// SPDX-License-Identifier: GPL-3.0-or-later
// Normalising a workspace boundary before landmark rays are cast (paper section III-B).
//
// The paper divides every vertex coordinate of a boundary by the boundary's maximum width,
// depth and height (its extent along x, y and z) and then translates the boundary's median
// to the origin, so that two boundaries of different size and aspect ratio become
// comparable and a ray direction means the same thing in both. We keep the transform so
// that the landmarks found on the normalised boundary scale back to original coordinates:
//
//     q = (p - centre) ./ scale        p = q .* scale + centre
//
// "Median" is read as the per-axis median of the boundary's vertices (the paper's
// reading); the volume centroid of the closed boundary is offered as an option because a
// vertex median depends on how densely each part of the boundary is tessellated. Both can
// lie close to the boundary's wall (a hull's vertex median sits where its vertices crowd),
// so that many rays end on a small patch; "deepest" takes the centre of the largest ball
// inscribed in the boundary AFTER scaling (the frame the rays are cast in): the centre is
// that point itself, so the rays still start at the normalised origin 0, and every
// direction has the same clearance, the inscribed radius, before it can meet the wall.
#pragma once

#include <Eigen/Core>
#include <string>

#include "mesh/mesh.h"
#include "mesh/query.h"

namespace workspan {

/// Which point of a boundary goes to the origin after scaling.
enum class CentreMethod {
  Median,          ///< per-axis median of the boundary's vertices (the paper's reading)
  VolumeCentroid,  ///< centroid of the solid the closed boundary encloses
  Deepest,         ///< deepest interior point of the boundary scaled by its extent (the
                   ///< centre of its largest inscribed ball): see deepest_point()
};

/// "median", "centroid" or "deepest".
std::string centre_method_name(CentreMethod m);
/// Parse "median", "centroid" or "deepest"; throws InputError naming the value otherwise.
CentreMethod parse_centre_method(const std::string& name);

/// The affine map from original to normalised coordinates, q = (p - centre) ./ scale.
struct Normalisation {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< original coordinates (metres)
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();   ///< extent along x, y, z (metres)
  CentreMethod method = CentreMethod::Median;        ///< how `centre` was chosen
};

/// The paper's normalisation of `boundary`. Throws InputError when the boundary has no
/// vertex or a zero extent along an axis (a flat boundary cannot be normalised); for
/// Deepest, ComputeError when no interior point is found (see deepest_point()).
/// @param[in] boundary  closed triangle mesh (only V is used for the median; V and F for
///                      the centroid and the deepest point)
/// @param[in] query     the boundary's prepared query, on whose hierarchy the deepest point's
///                      search runs (MeshQuery::in_frame); null: it builds its own
Normalisation normalisation(const TriangleMesh& boundary, CentreMethod method,
                            const MeshQuery* query = nullptr);

/// @param[in] P  #P by 3 positions in original coordinates
/// @return #P by 3 positions in normalised coordinates
Eigen::MatrixX3d to_normalised(const Normalisation& n, const Eigen::MatrixX3d& P);

/// @param[in] Q  #Q by 3 positions in normalised coordinates
/// @return #Q by 3 positions in original coordinates
Eigen::MatrixX3d from_normalised(const Normalisation& n, const Eigen::MatrixX3d& Q);

/// Centroid of the solid enclosed by a closed triangle mesh (signed tetrahedra from the
/// origin, so the orientation cancels out). Throws InputError when the enclosed volume is
/// zero.
/// @param[in] mesh  closed triangle mesh
Eigen::Vector3d volume_centroid(const TriangleMesh& mesh);

}  // namespace workspan
