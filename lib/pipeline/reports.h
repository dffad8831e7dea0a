// SPDX-License-Identifier: GPL-3.0-or-later
// The JSON reports of the boundary and landmark stages, shared by `workspan boundary
// --report`, `workspan landmarks --report` and `workspan map` (its report.json), so that the
// three say the same thing in the same words. JSON is returned as text: nlohmann stays
// inside the .cpp files.
#pragma once

#include <Eigen/Core>
#include <string>

#include "boundary/boundary.h"
#include "landmarks/landmarks.h"
#include "mesh/query.h"

namespace workspan {

/// The measures of a boundary that every report gives.
struct BoundaryMeasures {
  Eigen::Index samples = 0;      ///< samples the boundary was computed from
  double volume = 0.0;           ///< m^3
  double area = 0.0;             ///< m^2
  double fraction_inside = 0.0;  ///< of the samples, inside or on the boundary
  double seconds = 0.0;          ///< wall time of compute_boundary
};

/// Volume, area and the fraction of `samples` inside `b.mesh`.
/// @param[in] samples  #P by 3 samples the boundary was computed from
BoundaryMeasures measure_boundary(const Boundary& b, const Eigen::MatrixX3d& samples);

/// The same through the boundary's query prepared once (closed, on b.mesh), which the caller
/// goes on using (build_map: the map's check).
BoundaryMeasures measure_boundary(const Boundary& b, const MeshQuery& query,
                                  const Eigen::MatrixX3d& samples);

/// JSON object text: method, samples, volume_m3, area_m2, vertices, faces, fraction_inside,
/// seconds.boundary, the method's parameters (H and bands; hull engine; alpha and optimal
/// alpha; alpha, offset and the bounding-box diagonal), skipped bands and notes.
/// @param[in] samples  the samples `b` was computed from (for the bounding-box diagonal)
std::string boundary_report_json(const Boundary& b, const BoundaryMeasures& measures,
                                 const Eigen::MatrixX3d& samples);

/// JSON object text: method, pairs, rays, ray-set statistics, merged, dropped, repaired,
/// energies, and per boundary its normalisation, origin, misses and multiple crossings.
std::string landmark_report_json(const LandmarkPairs& pairs);

}  // namespace workspan
