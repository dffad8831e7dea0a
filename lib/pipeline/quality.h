// SPDX-License-Identifier: GPL-3.0-or-later
// How good a mapping g: master workspace -> slave workspace is, measured (the pipeline's
// check stage, after the fit):
//
//  - folds: det dg/dx at the master samples and on a grid filling the master boundary. g is
//    what the patient feels: where det <= 0 it is not locally invertible, and a hand moving
//    forward drives the robot backward. Between the samples the spline is free to fold too,
//    hence the grid.
//  - fit: the landmark residual, where the mapped samples and the mapped master boundary land
//    against the slave boundary, the volume and surface distance of g(master boundary) against
//    it, and how much of the object the patient can reach.
//  - feel: the anisotropy of dg/dx, how fast dg/dx changes along the recorded trajectory, and
//    the time one evaluation takes (the 1 kHz loop's budget).
//
// Point queries go through the prepared mesh query (mesh/query.h, the BVH `apply --clamp` uses
// through BoundaryClamp): one for the slave boundary, built once (or passed in) and used for the
// mapped samples, the mapped boundary's vertices and the distances; one for g(master boundary).
// Grid inside tests cast one ray per grid column (grid_inside); a column whose crossings do not
// balance (rounding at an edge) is decided by inside() (mesh/exact/measures.h) on the same query,
// exact, with CGAL's exact predicates only for a cell centre on the surface. Both replace CGAL's
// own (its AABB tree's distances, Side_of_triangle_mesh cell by cell), which were slower;
// timings are kept in bench/README.md only.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>

#include "mapping/mapping.h"
#include "mesh/mesh.h"
#include "mesh/query.h"

namespace workspan {

struct QualityOptions {
  /// Cells per axis of the grids over the master boundary's bounding box (folds) and over the
  /// slave boundary's (reach): grid^3 cells each, >= 40 (at least 40^3 cells), <= 256.
  int grid = 40;
  /// Rate of the master samples' rows (Hz), which are in time order: turns the per-sample
  /// change of dg/dx into a change per second. > 0. `workspan map` takes it from the master
  /// recording's t column when it has one (recording_rate, io/points.h).
  double sample_rate = 1000.0;
  /// The rates `workspan map` takes (check_map_options), Hz.
  static constexpr double kMinSampleRate = 0.01, kMaxSampleRate = 1e6;
  /// The smoothness leaves out a step between consecutive samples longer than this many
  /// times the 90th percentile of the recording's step lengths (> 1): such a step is a spike
  /// the filter kept or a gap in the recording, not a movement of the hand. (In every clean
  /// simulated recording the longest step is at most 6 times that percentile; the spikes
  /// that the radius filter keeps in tab_map's spiky recording jump 40 to 140 times it.)
  double jump_factor = 10.0;
  /// One-point evaluations timed (Mapping::evaluate(x, y, J)), >= 0; 0 skips the timing.
  int timing_points = 2000;
  /// Area-uniform points per surface for the Hausdorff and mean distances, besides the
  /// vertices, >= 0 (hausdorff_distance's default; the error is about sqrt(area / samples)).
  int surface_samples = 20000;
};

/// det dg/dx and the anisotropy of dg/dx over a set of points. det_rel = det / volume_change,
/// volume_change = vol(slave boundary) / vol(master boundary): det_rel = 1 is the average
/// volume change of a map from the one workspace onto the other. A point is folded when its
/// det is <= 0 or not finite. Percentiles are nearest-rank; NaN (JSON null) when there are
/// no points.
struct FoldSummary {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  Eigen::Index points = 0;  ///< points evaluated
  Eigen::Index folded = 0;  ///< of which det <= 0 or not finite
  double fraction = nan;    ///< folded / points
  /// The point with the smallest det (a non-finite det counts as smaller than any), metres.
  Eigen::Vector3d worst_point = Eigen::Vector3d::Constant(nan);
  double worst_det = nan;    ///< det dg/dx there
  double min_det_rel = nan;  ///< worst_det / volume_change
  double p1_det_rel = nan;   ///< 1st percentile of det_rel
  /// sigma_max / sigma_min of dg/dx (1: the map is locally a rotation and a uniform scaling;
  /// inf where dg/dx is singular or not finite): median, 99th percentile and largest.
  double anisotropy_p50 = nan;
  double anisotropy_p99 = nan;
  double anisotropy_max = nan;
};

/// What measure_map measured. Fractions are in [0, 1]; NaN (JSON null) where there is nothing
/// to measure (no samples, no landmarks) or g(master boundary) is not finite.
struct MapQuality {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  FoldSummary samples;  ///< at the master samples
  /// At the centres of the grid's cells that lie inside the master boundary.
  FoldSummary grid;
  Eigen::Index grid_cells =
      0;  ///< cells of that grid, grid^3 (grid.points of them inside the master boundary)
  double volume_change = nan;  ///< vol(slave boundary) / vol(master boundary)
  double max_residual = nan;   ///< largest |g(r_i) - t_i| over the landmark pairs, metres
  /// Fraction of the mapped master samples inside or on the slave boundary, unclamped
  /// (BoundaryClamp::contains: what `apply --clamp` leaves where it is).
  double samples_inside = nan;
  /// Largest distance of a mapped master sample outside the slave boundary (metres, 0 when
  /// all are inside): the most `apply --clamp` moves a point of the recording.
  double max_outside = nan;
  /// Fraction of the master boundary's vertices whose image lies inside or on the slave
  /// boundary.
  double boundary_inside = nan;
  /// Signed vol(g(master boundary)) / vol(slave boundary) (divergence theorem; negative when g
  /// turns the boundary inside out).
  double volume_ratio = nan;
  /// Symmetric Hausdorff distance between the surfaces g(master boundary) and the slave
  /// boundary, metres, as hausdorff_distance (mesh/exact/measures.h) measures it, on the same
  /// points: each side the exact distance to the other surface from all vertices plus
  /// QualityOptions::surface_samples area-uniform samples (fixed seed), a lower bound within
  /// about the sample spacing. inf when g(master boundary) is not finite.
  double hausdorff = nan;
  /// Mean symmetric surface distance, metres: the average of the two sides' mean distances
  /// over their area-uniform samples.
  double mean_distance = nan;
  /// Fraction of the cell centres of a grid over the slave boundary's bounding box (grid^3
  /// cells) inside the slave boundary that also lie inside g(master boundary): how much of the
  /// object the patient can reach. Inside = non-zero winding number (grid_inside), so a mirrored
  /// (inside-out) image still encloses its cells; where g folds the surface crosses itself and
  /// this is the region it winds around.
  double reach = nan;
  /// 99.9th percentile over consecutive master samples of |J(x_k+1) - J(x_k)|_F / |J(x_k)|_F,
  /// J = dg/dx: how much the feel of the map changes from one sample to the next. Over the
  /// steps that are not jumps (QualityOptions::jump_factor).
  double smoothness_p999 = nan;
  Eigen::Index smoothness_skipped = 0;  ///< steps left out as jumps
  double smoothness_p999_per_s = nan;   ///< the same per second: smoothness_p999 * sample_rate
  double sample_rate = nan;             ///< QualityOptions::sample_rate, as used (Hz)
  /// One-point value and Jacobian (Mapping::evaluate(x, y, J)) at master samples spread over
  /// the recording (about every rows / timing_points-th), one at a time on one thread:
  /// median and 99th percentile, microseconds, each the smallest of three rounds (a stall of
  /// the machine during one round is left out).
  double eval_p50_us = nan;
  double eval_p99_us = nan;
  /// The same at consecutive master samples from the middle of the recording, as a 1 kHz
  /// loop calls it (each call near the last one).
  double eval_p50_in_order_us = nan;
  double eval_p99_in_order_us = nan;
  double seconds = 0.0;  ///< wall time of measure_map
};

/// The centres of the cells of a `cells` x `cells` x `cells` grid over the bounding box of
/// `boundary` that lie inside or on it: one ray along z per column of cells, the faces over the
/// column crossed with their orientation, a cell inside where the winding number is not zero
/// (a consistent tie rule at edges and vertices; a column whose crossings do not balance is
/// decided by inside()). Exact in z, so for a closed outward mesh the same as inside() at every
/// centre not within rounding of the surface.
/// @param[in] boundary  closed outward mesh (finite vertices)
/// @return #g by 3 cell centres (metres), in storage order x fastest, then y, then z
Eigen::MatrixX3d grid_inside(const TriangleMesh& boundary, int cells);

/// The same on the mesh of a query prepared once (closed), which decides the columns whose
/// crossings do not balance.
Eigen::MatrixX3d grid_inside(const MeshQuery& boundary, int cells);

/// g and dg/dx at the master samples, as measure_map evaluates them (Mapping::evaluate), for a
/// caller that has them already (the pipeline's smoothness goal evaluates the final map there).
struct SampleImage {
  Eigen::MatrixX3d values;    ///< #m by 3: g at the samples
  Eigen::MatrixXd jacobians;  ///< #m by 9: dg/dx, row-major
};

/// Measure g against the two workspaces (see MapQuality). Throws InputError naming the value
/// for options out of range, an empty boundary or one that encloses no positive volume, or
/// master samples that are not finite; BoundaryClamp's InputError for a slave boundary that is
/// not closed. The time grows with the face count of the master boundary, and most when it is
/// first subdivided to edges of 2 % of its diagonal (44k-67k faces): then
/// BoundaryClamp's build on g(master boundary) (one thread) and the distances from the slave
/// boundary's samples to it take most. MapQuality::seconds gives a run's wall time; timings are
/// kept in bench/README.md only.
/// @param[in] g                the mapping
/// @param[in] master_boundary  closed outward mesh of the master workspace (metres)
/// @param[in] slave_boundary   closed outward mesh of the slave workspace (metres)
/// @param[in] master_samples   #m by 3 kept master samples in time order (metres)
/// @param[in] master_image     g(master_boundary.V) when the caller has it already (#V by 3;
///                             nullptr: measure_map evaluates it)
/// @param[in] sample_image     g and dg/dx at master_samples when the caller has them already
///                             (#m rows; nullptr: measure_map evaluates them)
MapQuality measure_map(const Mapping& g, const TriangleMesh& master_boundary,
                       const TriangleMesh& slave_boundary, const Eigen::MatrixX3d& master_samples,
                       const QualityOptions& options = {},
                       const Eigen::MatrixX3d* master_image = nullptr,
                       const SampleImage* sample_image = nullptr);

/// measure_map through a query of the slave boundary prepared once (mesh/query.h, closed),
/// for callers that measure several mappings against one slave boundary or query it
/// elsewhere too: the same results as the overload above on slave.mesh().
MapQuality measure_map(const Mapping& g, const TriangleMesh& master_boundary,
                       const MeshQuery& slave, const Eigen::MatrixX3d& master_samples,
                       const QualityOptions& options = {},
                       const Eigen::MatrixX3d* master_image = nullptr,
                       const SampleImage* sample_image = nullptr);

/// MapQuality::smoothness_p999 alone: the p99.9 of |J_k+1 - J_k|_F / |J_k|_F along the master
/// samples (in time order), as measure_map computes it, without the rest of the check.
/// `image`, when not null, gets g and dg/dx at the samples (for measure_map's sample_image).
double trajectory_smoothness(const Mapping& g, const Eigen::MatrixX3d& master_samples,
                             const QualityOptions& options = {}, SampleImage* image = nullptr);

/// True when g folds somewhere it was measured: at a master sample or a grid point.
bool folds(const MapQuality& quality);

/// JSON object text with every field, units in the key names (max_outside_m, hausdorff_m,
/// eval_p50_us, ...); NaN and inf are written as null.
std::string map_quality_json(const MapQuality& quality);

/// One line naming where g folds: the fraction of the master samples and of the grid, the
/// worst point (x, y, z in metres) and its det dg/dx, and the fix. `map` refuses a folding
/// mapping with it. When g folds nowhere, a line saying so with the smallest det.
std::string fold_message(const MapQuality& quality);

}  // namespace workspan
