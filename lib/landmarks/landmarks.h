// SPDX-License-Identifier: GPL-3.0-or-later
// Landmark pairs on a master and a slave boundary (paper section III-B and its conclusion).
//
// Three methods:
//  - PaperRays: the d^2 rays of eq. 10-11 from each normalised boundary's origin; pair j is
//    where ray j leaves the master and the slave boundary.
//  - Fibonacci: the same with N quasi-uniform directions (no repeated directions).
//  - AngleMatched: pairs of boundary VERTICES whose directions from the origins are close,
//    then improved by dropping and re-pairing landmarks to lower the bending energy of the
//    fitted spline (eq. 1; w^T K w via fit_tps), as the paper proposes for future work.
// Whatever the method, pairs whose master or slave points coincide are merged (the first is
// kept, and the report counts the others): two coincident landmarks make L of eq. 6
// singular.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "landmarks/normalisation.h"
#include "landmarks/ray_cast.h"
#include "landmarks/ray_sets.h"
#include "mesh/check.h"
#include "mesh/mesh.h"

namespace workspan {

enum class LandmarkMethod { PaperRays, Fibonacci, AngleMatched };

/// "paper-rays", "fibonacci" or "angle-matched".
std::string landmark_method_name(LandmarkMethod m);
/// Parse a method name; throws InputError naming the value otherwise.
LandmarkMethod parse_landmark_method(const std::string& name);

/// The iterative improvement of angle-matched landmarks. Stopping rule: sweeps over the
/// pairs stop when one sweep lowers the bending energy by less than `tolerance` (relative),
/// when a sweep changes nothing, or after `max_sweeps` sweeps.
struct AngleMatchOptions {
  double max_angle = 0.2617993877991494;  ///< 15 degrees: largest angle between the two
                                          ///< directions of a pair (radians)
  int candidates = 4;  ///< nearest-direction vertices tried per landmark when re-pairing
  /// Dropping a landmark always lowers the minimal bending energy (fewer constraints), so a
  /// drop must buy at least this relative decrease, and at most `max_drop_fraction` of the
  /// initial pairs may go.
  double drop_gain = 0.05;
  double max_drop_fraction = 0.2;
  double tolerance = 1e-3;
  int max_sweeps = 10;
};

struct LandmarkOptions {
  LandmarkMethod method = LandmarkMethod::PaperRays;
  PaperRayOptions paper;  ///< d and the constants of eq. 11 (PaperRays)
  int count = 100;        ///< directions (Fibonacci) or seed directions (AngleMatched)
  CentreMethod centre = CentreMethod::Median;
  double repeat_tolerance = kRepeatTolerance;  ///< radians, for the repeat count
  /// Landmarks closer than this (normalised units; the boundaries have extent 1) are merged.
  double merge_tolerance = 1e-6;
  /// Fewer pairs than this is an error: the affine part of eq. 2 needs 4, bending one more.
  int min_pairs = 5;
  AngleMatchOptions angle;
};

/// Where the rays of a boundary start.
enum class OriginMethod {
  Median,          ///< the vertex median (CentreMethod::Median), inside the boundary
  VolumeCentroid,  ///< the volume centroid (CentreMethod::VolumeCentroid), inside
  Deepest,         ///< the deepest point of the normalised boundary (CentreMethod::Deepest)
  InteriorGrid,    ///< the centre lay outside: the deepest of a grid (interior_origin())
};

/// "median", "centroid", "deepest" or "interior-grid".
std::string origin_method_name(OriginMethod m);

/// What happened on one boundary.
struct BoundaryLandmarkReport {
  Normalisation normalisation;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();   ///< ray origin, original coordinates
  OriginMethod origin_method = OriginMethod::Median;  ///< how `origin` was found
  /// Distance from `origin` to the boundary surface, original coordinates (metres): the
  /// radius of the largest ball around the origin inside the boundary. For Deepest this is
  /// the inscribed ball of the NORMALISED boundary mapped back, so it can be smaller than
  /// the largest ball of the original boundary when the extents differ between axes.
  double inscribed_radius = 0.0;
  bool origin_moved = false;            ///< the centre was outside: see interior_origin()
  std::vector<int> misses;              ///< rays (or seed directions) that found no landmark
  std::vector<int> multiple_crossings;  ///< rays that crossed the boundary more than once
};

struct LandmarkReport {
  LandmarkMethod method = LandmarkMethod::PaperRays;
  int rays = 0;                  ///< directions cast (or seed directions)
  RaySetStatistics ray_set;      ///< of the directions cast (AngleMatched: of the final
                                 ///< master landmarks' directions)
  int merged = 0;                ///< pairs merged into an earlier coincident pair
  int dropped = 0;               ///< AngleMatched: pairs dropped to lower the energy
  int repaired = 0;              ///< AngleMatched: re-pairings accepted
  std::vector<double> energies;  ///< AngleMatched: bending energy after each sweep (first:
                                 ///< the initial pairing)
  BoundaryLandmarkReport master;
  BoundaryLandmarkReport slave;
};

struct LandmarkPairs {
  Eigen::MatrixX3d master;  ///< #pairs by 3 master landmarks, original coordinates (metres)
  Eigen::MatrixX3d slave;   ///< #pairs by 3 homologous slave landmarks (metres)
  std::vector<int> source;  ///< #pairs: the ray (or seed direction) each pair came from
  LandmarkReport report;
};

/// A closed boundary prepared for landmark rays: normalised as compute_landmarks normalises it
/// (eq. 10, about the centre `centre`), its ray caster in that frame (ray_cast.h) and the origin
/// of its rays. Built once per boundary and passed to compute_landmarks and check_star_shaped,
/// which then neither normalise the boundary nor build its caster again (the pipeline: the
/// landmarks, then the radial model's star-shapedness check on the same boundaries).
class LandmarkBoundary {
 public:
  /// Throws InputError for an empty or open boundary, or one of several solids or with a
  /// cavity ("the <what> is empty ...", and require_single_solid naming `what`: the rays and
  /// a mapping take a boundary as one workspace), ComputeError ("the <what>: ...") when no
  /// centre or ray origin is found inside.
  /// @param[in] boundary  closed boundary mesh (metres; the caster keeps a normalised copy)
  /// @param[in] what      how errors name it, e.g. "master boundary"
  /// @param[in] query     the boundary's prepared query (metres), whose hierarchy the caster
  ///                      and the deepest point's search map to their frames
  ///                      (MeshQuery::in_frame); null: they build their own
  /// @param[in] check     check_mesh(boundary), when the caller has it (the pipeline's, from
  ///                      compute_boundary or its given slave boundary), required to be a
  ///                      single solid instead of checking the mesh again; null: checked here
  LandmarkBoundary(const TriangleMesh& boundary, CentreMethod centre,
                   const std::string& what = "boundary", const MeshQuery* query = nullptr,
                   const MeshCheck* check = nullptr);
  ~LandmarkBoundary();
  LandmarkBoundary(LandmarkBoundary&&) noexcept;
  LandmarkBoundary& operator=(LandmarkBoundary&&) noexcept;

  CentreMethod centre() const;
  /// The normalisation and the origin, as compute_landmarks reports them (misses and
  /// multiple_crossings empty).
  BoundaryLandmarkReport report() const;

  struct Impl;               ///< the prepared boundary (landmarks.cpp)
  const Impl& impl() const;  ///< for the functions of landmarks.cpp

 private:
  std::unique_ptr<Impl> impl_;
};

/// Throws InputError for options no landmark method can run with (tolerances < 0, d < 2,
/// N < 5), as compute_landmarks does before any geometry work. Cheap.
void check_landmark_options(const LandmarkOptions& options);

/// Landmark pairs on two closed boundaries. Throws InputError for an empty or open
/// boundary, one that is not a single solid without cavities (require_single_solid) or bad
/// options (d < 2, N < 5), ComputeError when fewer than
/// options.min_pairs pairs remain.
/// @param[in] master  closed boundary of the master (patient) workspace
/// @param[in] slave   closed boundary of the slave (object) workspace
LandmarkPairs compute_landmarks(const TriangleMesh& master, const TriangleMesh& slave,
                                const LandmarkOptions& options = {});

/// The same on boundaries prepared once; both must have been prepared with options.centre
/// (InputError otherwise).
LandmarkPairs compute_landmarks(const LandmarkBoundary& master, const LandmarkBoundary& slave,
                                const LandmarkOptions& options = {});

/// Whether a boundary is star-shaped from the origin its landmark rays start at.
struct BoundaryStarCheck {
  /// The frame and the origin exactly as compute_landmarks() finds them (misses and
  /// multiple_crossings stay empty: see `rays`).
  BoundaryLandmarkReport origin;
  StarShapedCheck rays;  ///< per direction of fibonacci_directions(directions)
};

/// The star-shapedness check of ray_cast.h in the frame the landmarks use: the boundary is
/// normalised, its origin found as compute_landmarks() does with `centre`, and
/// `directions` Fibonacci rays are cast from it. Throws InputError for an empty or open
/// boundary or fewer than 5 directions.
/// @param[in] boundary  closed triangle mesh
BoundaryStarCheck check_star_shaped(const TriangleMesh& boundary,
                                    CentreMethod centre = CentreMethod::Median,
                                    int directions = 1000);

/// The same on a boundary prepared once (its own centre).
BoundaryStarCheck check_star_shaped(const LandmarkBoundary& boundary, int directions = 1000);

/// The rays as a line set for viewing: one segment from the master origin to each master
/// landmark, then one from the slave origin to each slave landmark (original coordinates).
/// @param[out] V  2 #pairs + 2 by 3 vertices: the two origins, then the landmarks
/// @param[out] E  2 #pairs by 2 segments
void landmark_ray_lines(const LandmarkPairs& pairs, Eigen::MatrixX3d& V, Eigen::MatrixX2i& E);

/// Bending energy (sum over x, y, z of w^T K w, eq. 1) of the paper-kernel spline through
/// the pairs; throws ComputeError when the fit fails.
/// @param[in] M  #n by 3 master landmarks
/// @param[in] S  #n by 3 slave landmarks
double landmark_bending_energy(const Eigen::MatrixX3d& M, const Eigen::MatrixX3d& S);

}  // namespace workspan
