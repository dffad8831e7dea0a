// SPDX-License-Identifier: GPL-3.0-or-later
#include "landmarks/normalisation.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/error.h"
#include "landmarks/ray_cast.h"

namespace workspan {

std::string centre_method_name(CentreMethod m) {
  switch (m) {
    case CentreMethod::Median:
      return "median";
    case CentreMethod::VolumeCentroid:
      return "centroid";
    case CentreMethod::Deepest:
      return "deepest";
  }
  return "?";
}

CentreMethod parse_centre_method(const std::string& name) {
  for (CentreMethod m :
       {CentreMethod::Median, CentreMethod::VolumeCentroid, CentreMethod::Deepest}) {
    if (name == centre_method_name(m)) return m;
  }
  throw InputError("unknown centre '" + name + "'; use median, centroid or deepest");
}

namespace {

// Median of one column; for an even count the mean of the two middle values, so that a
// centrally symmetric boundary has its median exactly at its centre.
double median(const Eigen::VectorXd& column) {
  std::vector<double> v(column.data(), column.data() + column.size());
  const std::size_t half = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(half), v.end());
  const double upper = v[half];
  if (v.size() % 2 == 1) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(half));
  return 0.5 * (lower + upper);
}

}  // namespace

Eigen::Vector3d volume_centroid(const TriangleMesh& mesh) {
  double volume6 = 0.0;  // six times the signed volume
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0));
    const Eigen::Vector3d b = mesh.V.row(mesh.F(f, 1));
    const Eigen::Vector3d c = mesh.V.row(mesh.F(f, 2));
    const double v6 = a.dot(b.cross(c));
    volume6 += v6;
    moment += v6 * (a + b + c);  // tetrahedron (0, a, b, c) has centroid (a + b + c) / 4
  }
  const double scale = mesh.V.size() > 0
                           ? (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).maxCoeff()
                           : 0.0;
  if (!(std::abs(volume6) > 1e-12 * scale * scale * scale)) {
    throw InputError("the boundary encloses no volume; pass a closed, non-flat boundary mesh");
  }
  return moment / (4.0 * volume6);
}

Normalisation normalisation(const TriangleMesh& boundary, CentreMethod method,
                            const MeshQuery* query) {
  if (boundary.V.rows() == 0) throw InputError("the boundary mesh has no vertex");
  Normalisation n;
  n.method = method;
  n.scale = boundary.V.colwise().maxCoeff() - boundary.V.colwise().minCoeff();
  const double largest = n.scale.maxCoeff();
  for (int axis = 0; axis < 3; ++axis) {
    if (!(n.scale(axis) > 1e-12 * largest)) {
      throw InputError(std::string("the boundary has zero extent along ") + "xyz"[axis] +
                       "; a flat boundary cannot be normalised (eq. 10 needs a solid)");
    }
  }
  switch (method) {
    case CentreMethod::Median:
      for (int axis = 0; axis < 3; ++axis) n.centre(axis) = median(boundary.V.col(axis));
      break;
    case CentreMethod::VolumeCentroid:
      n.centre = volume_centroid(boundary);
      break;
    case CentreMethod::Deepest: {
      // Search in the scaled frame about the bounding box's middle (any centre gives the
      // same geometry; this one keeps the coordinates small), then move the centre there.
      Normalisation box = n;
      box.centre = 0.5 * (boundary.V.colwise().maxCoeff() + boundary.V.colwise().minCoeff());
      const BoundaryRayCaster caster =
          query ? BoundaryRayCaster(*query, box.centre, box.scale)
                : BoundaryRayCaster(TriangleMesh{to_normalised(box, boundary.V), boundary.F});
      n.centre = box.centre + deepest_point(caster).point.cwiseProduct(n.scale);
      break;
    }
  }
  return n;
}

Eigen::MatrixX3d to_normalised(const Normalisation& n, const Eigen::MatrixX3d& P) {
  return (P.rowwise() - n.centre.transpose()).array().rowwise() / n.scale.transpose().array();
}

Eigen::MatrixX3d from_normalised(const Normalisation& n, const Eigen::MatrixX3d& Q) {
  return (Q.array().rowwise() * n.scale.transpose().array()).matrix().rowwise() +
         n.centre.transpose();
}

}  // namespace workspan
