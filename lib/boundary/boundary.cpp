// SPDX-License-Identifier: GPL-3.0-or-later
// compute_boundary: input checks shared by all methods, then the method (one .cpp each).
#include "boundary/boundary.h"

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <sstream>

#include "common/csv.h"
#include "common/error.h"
#include "common/format.h"
#include "mesh/check.h"
#include "mesh/exact/measures.h"

namespace workspan {
namespace {

void validate_samples(const Eigen::MatrixX3d& P) {
  if (P.rows() < 4) {
    throw InputError("a boundary needs at least 4 samples, got " + std::to_string(P.rows()) +
                     "; record a longer demonstration");
  }
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    if (!P.row(i).allFinite()) {
      throw InputError("sample " + std::to_string(i) +
                       " has a non-finite coordinate (NaN or Inf); remove it from the input");
    }
  }
  // Volumes and areas go as the cube and square of the extent: outside this range of
  // sizes they under- or overflow a double, and the methods' answers with them.
  const double diagonal = (P.colwise().maxCoeff() - P.colwise().minCoeff()).norm();
  if (diagonal > 0.0 && !(diagonal >= kMinBoundaryExtent && diagonal <= kMaxBoundaryExtent)) {
    throw InputError("the samples span " + format_g(diagonal) +
                     " m (their bounding box's diagonal); a boundary is computed for a workspace " +
                     format_g(kMinBoundaryExtent) + " to " + format_g(kMaxBoundaryExtent) +
                     " m across: give the coordinates in metres");
  }
  static const char* axes[] = {"x", "y", "z"};
  for (int c = 0; c < 3; ++c) {
    if (P.col(c).minCoeff() == P.col(c).maxCoeff()) {
      throw InputError(std::string("every sample has ") + axes[c] + " = " + format_double(P(0, c)) +
                       " (one distinct value): the samples are flat; a boundary needs 3D spread");
    }
  }
  // Coplanar or collinear: the smallest principal extent is negligible against the largest.
  const Eigen::RowVector3d mean = P.colwise().mean();
  const Eigen::MatrixX3d X = P.rowwise() - mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(X.transpose() * X);
  // Principal extents (square roots of the eigenvalues), ascending.
  const Eigen::Vector3d s = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  // The eigenvalues are squares: their rounding (1e-16 of the largest) limits the extents
  // to about 1e-8 relative, so flat means thinner than 1e-7 of the largest extent.
  if (!(s(0) > 1e-7 * s(2))) {
    throw InputError(std::string("the samples are ") +
                     (s(1) > 1e-7 * s(2) ? "coplanar" : "collinear") +
                     " (no spread across a plane); a boundary needs samples spanning 3D");
  }
}

}  // namespace

std::string method_name(BoundaryMethod m) {
  switch (m) {
    case BoundaryMethod::Slices:
      return "slices";
    case BoundaryMethod::Convex:
      return "convex";
    case BoundaryMethod::AlphaShape:
      return "alpha-shape";
    case BoundaryMethod::AlphaWrap:
      return "alpha-wrap";
  }
  return "?";
}

BoundaryMethod parse_boundary_method(const std::string& name) {
  for (const BoundaryMethod m : {BoundaryMethod::Slices, BoundaryMethod::Convex,
                                 BoundaryMethod::AlphaShape, BoundaryMethod::AlphaWrap}) {
    if (method_name(m) == name) return m;
  }
  throw InputError("unknown boundary method '" + name +
                   "'; use slices, convex, alpha-shape or alpha-wrap");
}

std::string hull_engine_name(HullEngine e) {
  return e == HullEngine::Qhull ? "qhull" : "cgal";
}

double bounding_box_diagonal(const Eigen::MatrixX3d& P) {
  if (P.rows() == 0) return 0.0;
  return (P.colwise().maxCoeff() - P.colwise().minCoeff()).norm();
}

Boundary compute_boundary(const Eigen::MatrixX3d& samples, const BoundaryOptions& options) {
  validate_samples(samples);
  const auto start = std::chrono::steady_clock::now();
  Boundary b;
  b.method = options.method;
  switch (options.method) {
    case BoundaryMethod::Slices:
      slices_boundary(samples, options, b);
      break;
    case BoundaryMethod::Convex:
      b.hull = options.hull;
      b.mesh = convex_hull(samples, options.hull);
      break;
    case BoundaryMethod::AlphaShape:
      alpha_shape_boundary(samples, options, b);
      break;
    case BoundaryMethod::AlphaWrap:
      alpha_wrap_boundary(samples, options, b);
      break;
  }
  b.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  b.check = check_mesh(b.mesh);
  if (!b.check.ok()) {
    throw ComputeError("the " + method_name(options.method) + " boundary is not a closed " +
                       "outward manifold (" + b.check.message + "); try another " +
                       param("boundary.method") + " (alpha-wrap always gives one)");
  }
  return b;
}

}  // namespace workspan
