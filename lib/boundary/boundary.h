// SPDX-License-Identifier: GPL-3.0-or-later
// Workspace boundaries from demonstration samples (paper section III-A, eq. 9).
//
// Four methods, all returning a closed, manifold, outward-oriented triangle mesh:
//   slices      the paper's: 2D convex hulls of bands of thickness H along z (or x), lofted
//               into one surface (consecutive polygons stitched with triangles, ends capped)
//   convex      the 3D convex hull C of eq. 9 (Qhull by default, CGAL convex_hull_3 selectable)
//   alpha-shape CGAL Alpha_shape_3, regularized; alpha is a SQUARED radius (m^2)
//   alpha-wrap  CGAL alpha_wrap_3; alpha is a radius (m), offset a distance (m)
// The convex methods fill every concavity of a C-shaped workspace; the alpha methods follow
// it (docs/boundaries.md has the measured comparison).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mesh/check.h"
#include "mesh/mesh.h"

namespace workspan {

enum class BoundaryMethod { Slices, Convex, AlphaShape, AlphaWrap };
enum class SliceAxis { Z, X };
enum class HullEngine { Qhull, Cgal };

/// "slices", "convex", "alpha-shape", "alpha-wrap" (the CLI names).
std::string method_name(BoundaryMethod m);
/// Inverse of method_name; throws InputError listing the names.
BoundaryMethod parse_boundary_method(const std::string& name);
std::string hull_engine_name(HullEngine e);  ///< "qhull", "cgal"

struct BoundaryOptions {
  BoundaryMethod method = BoundaryMethod::Slices;  ///< the paper's

  // slices
  SliceAxis axis = SliceAxis::Z;  ///< z: horizontal slices, x: vertical
  /// Band thickness H (metres); 0 chooses it from the data: as many bands as give about
  /// `samples_per_band` samples each, between 2 and `max_bands`.
  double slice_thickness = 0.0;
  int samples_per_band = 500;
  int max_bands = 40;

  // convex
  /// Qhull by default: faster than CGAL's convex_hull_3 (bench/README.md, bench/boundary).
  HullEngine hull = HullEngine::Qhull;

  // alpha-shape
  /// Squared radius (m^2); 0 = `alpha_safety` times CGAL's optimal alpha for one solid
  /// component (find_optimal_alpha(1)), doubled until the result is one closed manifold piece.
  double alpha = 0.0;
  /// 8 (radius x 2.8): volume error -9 % (hollow cylinder) and -9 % (C-shape) at 8000
  /// uniform samples, against -15 % and -13 % at 2 (measured with compute_boundary on
  /// sample_shape(s, 8000, 17)).
  double alpha_safety = 8.0;

  // alpha-wrap
  /// Wrap alpha (m) and offset (m); 0 = the fraction of the bounding-box diagonal below.
  /// Defaults measured on the hollow cylinder and C-shape of tests/support/shapes.h (uniform
  /// samples, volume error of `compute_boundary`):
  ///   diag/20, diag/600:  8000 samples -6 % / -5 % volume;
  ///                      45000 samples +1.0 % / +0.3 %
  ///   diag/30, diag/1000: 8000 samples -14 % / -12 %
  ///   diag/50, diag/1000: 8000 samples -55 % / -49 % (slips between samples)
  /// A smaller alpha is slower; the times are in bench/README.md ("Boundaries", bench/boundary,
  /// which times the default).
  double wrap_alpha = 0.0;
  double wrap_offset = 0.0;
  double wrap_alpha_fraction = 1.0 / 20.0;
  double wrap_offset_fraction = 1.0 / 600.0;
};

/// A band that `slices` left out, and why.
struct SkippedBand {
  int band = 0;     ///< index from the low end of the axis
  double lo = 0.0;  ///< band extent along the axis (metres)
  double hi = 0.0;
  int samples = 0;     ///< samples in the band
  std::string reason;  ///< "fewer than 3 samples" or "collinear samples"
};

/// A computed boundary with the parameters actually used.
struct Boundary {
  TriangleMesh mesh;  ///< closed, manifold, outward-oriented
  BoundaryMethod method = BoundaryMethod::Slices;
  // slices
  SliceAxis axis = SliceAxis::Z;
  double slice_thickness = 0.0;  ///< H used (metres)
  int bands = 0;                 ///< bands cut
  std::vector<SkippedBand> skipped;
  // convex
  HullEngine hull = HullEngine::Qhull;
  // alpha methods
  double alpha = 0.0;          ///< used: squared radius (alpha-shape) or radius (alpha-wrap)
  double optimal_alpha = 0.0;  ///< alpha-shape: CGAL's optimal alpha for one component
  double offset = 0.0;         ///< alpha-wrap offset used (metres)
  double seconds = 0.0;        ///< wall time of the computation
  std::string notes;           ///< anything the user should know (e.g. alpha was raised)
  /// check_mesh(mesh) as compute_boundary found it (ok; its solids and cavities), passed along
  /// to the stages that require a workspace of it, so that they do not check the mesh again.
  MeshCheck check;
};

/// Compute the boundary of `samples` with `options.method`. Throws InputError for fewer than
/// 4 samples, a non-finite coordinate, a coordinate with one distinct value, or coplanar or
/// collinear samples; ComputeError when the method cannot give a closed manifold (e.g. an
/// alpha so small that the shape falls apart), naming the parameter to change.
/// @param[in] samples  #P by 3 sample positions (metres)
Boundary compute_boundary(const Eigen::MatrixX3d& samples, const BoundaryOptions& options = {});

// The methods, for callers that want one directly (no input validation beyond their own).

/// Paper's slice-wise hull; fills `out` (mesh, thickness, bands, skips).
/// @param[in] P  #P by 3 samples
void slices_boundary(const Eigen::MatrixX3d& P, const BoundaryOptions& options, Boundary& out);

/// 3D convex hull, outward-oriented, only hull vertices kept.
/// @param[in] P  #P by 3 samples, not coplanar
TriangleMesh convex_hull(const Eigen::MatrixX3d& P, HullEngine engine = HullEngine::Qhull);

/// Regularized alpha shape boundary; fills `out` (mesh, alpha, optimal_alpha, notes).
void alpha_shape_boundary(const Eigen::MatrixX3d& P, const BoundaryOptions& options, Boundary& out);

/// Alpha wrap of the points; fills `out` (mesh, alpha, offset).
void alpha_wrap_boundary(const Eigen::MatrixX3d& P, const BoundaryOptions& options, Boundary& out);

/// Length of the diagonal of the axis-aligned bounding box of P (metres).
double bounding_box_diagonal(const Eigen::MatrixX3d& P);

}  // namespace workspan
