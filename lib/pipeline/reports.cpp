// SPDX-License-Identifier: GPL-3.0-or-later
#include "pipeline/reports.h"

#include <nlohmann/json.hpp>

#include "mesh/exact/measures.h"

namespace workspan {

namespace {

using nlohmann::json;

json vec(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

json boundary_landmarks_json(const BoundaryLandmarkReport& b) {
  return {{"centre", vec(b.normalisation.centre)},
          {"centre_method", centre_method_name(b.normalisation.method)},
          {"scale", vec(b.normalisation.scale)},
          {"origin", vec(b.origin)},
          {"origin_method", origin_method_name(b.origin_method)},
          {"inscribed_radius_m", b.inscribed_radius},
          {"origin_moved", b.origin_moved},
          {"misses", b.misses},
          {"multiple_crossings", b.multiple_crossings}};
}

}  // namespace

BoundaryMeasures measure_boundary(const Boundary& b, const MeshQuery& query,
                                  const Eigen::MatrixX3d& samples) {
  BoundaryMeasures m;
  m.samples = samples.rows();
  m.volume = volume(b.mesh);
  m.area = area(b.mesh);
  m.fraction_inside = fraction_inside(query, samples);
  m.seconds = b.seconds;
  return m;
}

BoundaryMeasures measure_boundary(const Boundary& b, const Eigen::MatrixX3d& samples) {
  if (samples.rows() > 0) return measure_boundary(b, MeshQuery(b.mesh), samples);
  BoundaryMeasures m;  // no sample to test: no query to build
  m.volume = volume(b.mesh);
  m.area = area(b.mesh);
  m.seconds = b.seconds;
  return m;
}

std::string boundary_report_json(const Boundary& b, const BoundaryMeasures& measures,
                                 const Eigen::MatrixX3d& samples) {
  json j;
  j["method"] = method_name(b.method);
  j["samples"] = measures.samples;
  j["volume_m3"] = measures.volume;
  j["area_m2"] = measures.area;
  j["vertices"] = b.mesh.V.rows();
  j["faces"] = b.mesh.F.rows();
  j["fraction_inside"] = measures.fraction_inside;
  j["seconds"] = {{"boundary", b.seconds}};
  json p;
  switch (b.method) {
    case BoundaryMethod::Slices:
      p["axis"] = b.axis == SliceAxis::Z ? "z" : "x";
      p["slice_thickness_m"] = b.slice_thickness;
      p["bands"] = b.bands;
      break;
    case BoundaryMethod::Convex:
      p["hull"] = hull_engine_name(b.hull);
      break;
    case BoundaryMethod::AlphaShape:
      p["alpha_m2"] = b.alpha;
      p["optimal_alpha_m2"] = b.optimal_alpha;
      break;
    case BoundaryMethod::AlphaWrap:
      p["alpha_m"] = b.alpha;
      p["offset_m"] = b.offset;
      p["bounding_box_diagonal_m"] = bounding_box_diagonal(samples);
      break;
  }
  j["parameters"] = p;
  json skipped = json::array();
  for (const SkippedBand& s : b.skipped) {
    skipped.push_back({{"band", s.band},
                       {"lo", s.lo},
                       {"hi", s.hi},
                       {"samples", s.samples},
                       {"reason", s.reason}});
  }
  j["skipped_bands"] = skipped;
  j["notes"] = b.notes;
  return j.dump();
}

std::string landmark_report_json(const LandmarkPairs& pairs) {
  const LandmarkReport& r = pairs.report;
  const json j = {{"method", landmark_method_name(r.method)},
                  {"pairs", pairs.master.rows()},
                  {"rays", r.rays},
                  {"min_separation_rad", r.ray_set.min_separation},
                  {"repeats", r.ray_set.repeats},
                  {"repeat_tolerance_rad", r.ray_set.tolerance},
                  {"merged", r.merged},
                  {"dropped", r.dropped},
                  {"repaired", r.repaired},
                  {"energies", r.energies},
                  {"master", boundary_landmarks_json(r.master)},
                  {"slave", boundary_landmarks_json(r.slave)}};
  return j.dump();
}

}  // namespace workspan
