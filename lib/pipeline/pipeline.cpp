// SPDX-License-Identifier: GPL-3.0-or-later
#include "pipeline/pipeline.h"

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <unordered_map>
#include <utility>

#include "boundary/boundary.h"
#include "common/csv.h"
#include "common/error.h"
#include "common/format.h"
#include "common/subdivide.h"
#include "mapping/clamp.h"
#include "mapping/mapping_file.h"
#include "mesh/exact/measures.h"
#include "mesh/query.h"
#include "pipeline/quality.h"
#include "preprocess/pipeline.h"
#include "tps/sparse/wendland_fit.h"

namespace workspan {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Run `stage`; an error it throws comes back with `prefix` in front, of the same kind.
template <typename F>
auto in_stage(const std::string& prefix, F&& stage) {
  try {
    return stage();
  } catch (const InputError& e) {
    throw InputError(prefix + ": " + e.raw());
  } catch (const ComputeError& e) {
    throw ComputeError(prefix + ": " + e.raw());
  }
}

// The mapped master boundary is measured on a subdivision with edges of at most this fraction
// of the boundary's bounding-box diagonal (and at most this many faces).
constexpr double kMappedBoundaryEdge = 0.08;
constexpr Eigen::Index kMappedBoundaryFaces = 200000;
// ... and then wherever g stretches an edge beyond this fraction of the slave boundary's
// bounding-box diagonal.
constexpr double kMappedImageEdge = 0.04;
// ... and wherever the image of an edge's midpoint lies farther from its chord than this
// fraction of that diagonal, or than kMappedChordCap metres: near a rounded edge or corner of
// the slave boundary the chords would otherwise cut it (on a sphere of radius 1 m, 60 mm chords
// put the Hausdorff distance at 28 mm where the surface itself is 8 mm from the corner).
constexpr double kMappedChord = 0.002;
constexpr double kMappedChordCap = 0.001;

json finite_or_null(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

Eigen::MatrixX3d rows_of(const Eigen::MatrixX3d& P, const std::vector<Eigen::Index>& rows) {
  Eigen::MatrixX3d out(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t i = 0; i < rows.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = P.row(rows[i]);
  return out;
}

/// The prepared queries of one pipeline run: one per boundary mesh, built once and used by
/// every stage that searches it (the boundary's measures, the flow model's grid, the check),
/// and the two boundaries prepared for the landmark rays (their normalised frames, on the
/// same queries' hierarchies mapped there), used by the landmarks and the radial model's
/// star-shapedness check.
struct Prepared {
  std::optional<MeshQuery> master, slave;
  std::optional<LandmarkBoundary> master_rays, slave_rays;
  /// The radial hull variant's facet planes of both boundaries (radial_planes), made by the
  /// first radial fit and kept for the refits of soften_roundings, which change only the
  /// roundings (on a fine object the planes and their thinning take seconds).
  std::optional<std::pair<Eigen::MatrixX3d, Eigen::MatrixX3d>> radial_planes;
};

/// What require_single_solid advises for a boundary computed from samples that is several
/// solids or has a cavity: another boundary method (a given mesh's advice, to edit its shells,
/// does not apply). Only the alpha methods give one: an alpha wrap of a recording with outliers
/// (datasets/container_outliers_demo.csv, `--filter none`) or one filtered or recorded sparsely
/// (20 s at 100 Hz) fell into 2 to 15 solids; a convex hull is one solid around every sample.
std::string computed_boundary_fix(const Boundary& b) {
  std::string why;
  if (b.method == BoundaryMethod::AlphaWrap) {
    why = "an alpha wrap (alpha " + format_g(1e3 * b.alpha) + " mm) ";
  } else if (b.method == BoundaryMethod::AlphaShape) {
    why = "an alpha shape (alpha " + format_g(b.alpha) + " m^2) ";
  }
  if (!why.empty()) {
    why +=
        "wraps groups of samples farther apart than its alpha as separate solids, and a void "
        "among them wider than it as a cavity (outliers far from the rest, a sparse or filtered "
        "recording); ";
  }
  return why + "bound the samples with " + param("boundary.method") +
         " convex, one solid around them all" +
         (b.method == BoundaryMethod::AlphaWrap ? "" : ", or alpha-wrap");
}

/// Filter and bound one demonstration; `query` gets the boundary's prepared query.
void run_side(const Eigen::MatrixX3d& samples, const MapOptions& o, const std::string& name,
              std::vector<Eigen::Index>& kept, Eigen::MatrixX3d& filtered, Boundary& boundary,
              std::optional<MeshQuery>& query, MapSideReport& report) {
  report.samples = samples.rows();
  if (!samples.allFinite()) {
    throw InputError(name + " has a NaN or infinite position; remove that sample");
  }
  const auto t0 = Clock::now();
  const PipelineResult f = in_stage(name + ": filter '" + filter_spec(o.filter) + "'",
                                    [&] { return run_filters(samples, o.filter); });
  report.filter_seconds = seconds_since(t0);
  report.filters = f.reports;
  kept = f.kept;
  report.kept = static_cast<Eigen::Index>(kept.size());
  if (report.kept < o.min_samples) {
    throw InputError(name + ": only " + std::to_string(report.kept) + " of " +
                     std::to_string(report.samples) + " samples are left after the filter '" +
                     filter_spec(o.filter) + "'; at least " + std::to_string(o.min_samples) +
                     " are needed to outline a workspace: record a longer demonstration or "
                     "loosen the filter (" +
                     param("map.filter") + " none)");
  }
  filtered = rows_of(samples, kept);
  boundary = in_stage(name + ": boundary (" + method_name(o.boundary.method) + ")", [&] {
    Boundary b = compute_boundary(filtered, o.boundary);
    // A workspace, as the landmarks will require (on this check: Boundary::check), with the
    // advice of a computed boundary.
    require_single_solid(b.check, "the boundary", computed_boundary_fix(b));
    return b;
  });
  query.emplace(boundary.mesh);  // closed and outward: compute_boundary checked it
  report.measures = measure_boundary(boundary, *query, filtered);
}

std::string fit_label(const MapOptions& o) {
  const FitOptions& f = o.fit;
  if (o.model == MapModel::Radial) return "radial model";
  std::string s = std::string(o.model == MapModel::Flow ? "flow of splines, " : "") + "kernel " +
                  kernel_name(f.kernel);
  if (f.kernel == Kernel::Wendland) s += ", support " + format_double(f.support) + " m";
  return s + ", lambda " + format_double(f.lambda);
}

RadialFrame radial_frame(const BoundaryLandmarkReport& r) {
  return RadialFrame{r.origin, r.normalisation.scale};
}

json side_counts(const MapSideReport& r, const Boundary& b) {
  return {{"samples", r.samples},
          {"kept", r.kept},
          {"boundary_vertices", b.mesh.V.rows()},
          {"boundary_faces", b.mesh.F.rows()}};
}

json boundary_parameters(const Boundary& b, const Eigen::MatrixX3d& samples) {
  const json full = json::parse(boundary_report_json(b, BoundaryMeasures{}, samples));
  return full["parameters"];
}

json filter_steps(const std::vector<FilterReport>& reports) {
  json a = json::array();
  for (const FilterReport& r : reports) {
    a.push_back({{"step", r.step},
                 {"parameters", r.parameters},
                 {"input", r.input_count},
                 {"kept", r.kept_count},
                 {"note", r.note},
                 {"summary", r.summary()}});
  }
  return a;
}

json pipeline_object(const MapResult& m) {
  const MapOptions& o = m.options;
  json boundary = {{"method", method_name(o.boundary.method)},
                   {"master", boundary_parameters(m.master_boundary, m.master_samples)},
                   {"slave", boundary_parameters(m.slave_boundary, m.slave_samples)}};
  json landmarks = {{"method", landmark_method_name(o.landmarks.method)},
                    {"centre", centre_method_name(o.landmarks.centre)}};
  switch (o.landmarks.method) {
    case LandmarkMethod::PaperRays:
      landmarks["d"] = o.landmarks.paper.d;
      landmarks["c_theta"] = o.landmarks.paper.c_theta;
      landmarks["c_phi"] = o.landmarks.paper.c_phi;
      break;
    case LandmarkMethod::Fibonacci:
    case LandmarkMethod::AngleMatched:
      landmarks["count"] = o.landmarks.count;
      break;
  }
  if (m.report.slave_boundary_given) boundary["slave"] = {{"given", true}};
  json model = {{"name", map_model_name(o.model)}, {"allow_folds", o.allow_folds}};
  if (const RadialMap* r = m.mapping.radial()) {
    model["variant"] = r->parts().hulls.empty() ? "spline" : "hull";
    if (const RadialHulls& h = r->parts().hulls; !h.empty()) {
      model["sharpness"] = h.sharpness;
      const bool shell = h.profile == RadialProfile::Shell;
      model["profile"] = shell ? "shell" : "core";
      if (shell) {
        model["master_sharpness"] = h.master_sharpness;
        model["shell_start"] = h.shell_start;
        model["shell_peak"] = h.shell_peak;
        model["shell_end_slope"] = h.shell_end_slope;
      }
    }
  }
  if (o.model == MapModel::Flow) model["steps"] = m.report.flow_steps;
  return {{"preset", preset_name(o.preset)},
          {"filter", filter_spec(o.filter)},
          {"boundary", boundary},
          {"landmarks", landmarks},
          {"model", model},
          {"kernel", kernel_name(o.fit.kernel)},
          {"support", o.fit.support},
          {"lambda", o.fit.lambda},
          {"counts",
           {{"master", side_counts(m.report.master, m.master_boundary)},
            {"slave", side_counts(m.report.slave, m.slave_boundary)},
            {"pairs", m.report.pairs}}}};
}

json side_report(const MapSideReport& r, const Boundary& b, const Eigen::MatrixX3d& samples) {
  return {{"samples", r.samples},
          {"kept", r.kept},
          {"filter", filter_steps(r.filters)},
          {"filter_seconds", r.filter_seconds},
          {"boundary", json::parse(boundary_report_json(b, r.measures, samples))}};
}

}  // namespace

std::string preset_name(MapPreset preset) {
  return preset == MapPreset::Paper ? "paper" : "recommended";
}

MapPreset parse_map_preset(const std::string& name) {
  if (name == "paper") return MapPreset::Paper;
  if (name == "recommended") return MapPreset::Recommended;
  throw InputError("unknown preset '" + name + "'; use paper or recommended");
}

MapOptions map_options(MapPreset preset, const MapOverrides& overrides) {
  MapOptions o;
  o.preset = preset;
  switch (preset) {
    case MapPreset::Paper:
      o.filter.downsample = kPaperDownsample;
      o.boundary.method = BoundaryMethod::Slices;
      o.landmarks.method = LandmarkMethod::PaperRays;
      o.landmarks.paper.d = 10;
      o.fit.kernel = Kernel::Paper;
      o.model = MapModel::Tps;
      o.landmarks.centre = CentreMethod::Median;
      break;
    case MapPreset::Recommended:
      o.filter.radius = kRecommendedRadius;
      o.boundary.method = BoundaryMethod::Convex;
      o.landmarks.method = LandmarkMethod::Fibonacci;
      o.landmarks.count = 100;
      o.fit.kernel = Kernel::Biharmonic;
      o.model = MapModel::Radial;
      o.landmarks.centre = CentreMethod::Deepest;
      break;
  }
  o.fit.lambda = 0.0;
  if (overrides.filter) o.filter = *overrides.filter;
  if (overrides.boundary) o.boundary.method = *overrides.boundary;
  if (overrides.landmarks) o.landmarks.method = *overrides.landmarks;
  if (overrides.kernel) o.fit.kernel = *overrides.kernel;
  if (overrides.lambda) o.fit.lambda = *overrides.lambda;
  if (overrides.support) o.fit.support = *overrides.support;
  if (overrides.model) o.model = *overrides.model;
  if (o.model == MapModel::Radial && (overrides.kernel || overrides.lambda || overrides.support)) {
    throw InputError(
        "the radial model has no kernel, lambda or support (it interpolates the landmark "
        "stretches over the sphere of directions); choose the tps or flow model to use them");
  }
  if (overrides.support && o.model != MapModel::Radial && o.fit.kernel != Kernel::Wendland) {
    throw InputError(param("spline.support") + " is the wendland kernel's radius, and " +
                     param("map.kernel") + " " + kernel_name(o.fit.kernel) +
                     " has none; leave it out, or choose " + param("map.kernel") + " wendland");
  }
  if (overrides.centre) o.landmarks.centre = *overrides.centre;
  if (overrides.landmark_count && o.landmarks.method == LandmarkMethod::PaperRays) {
    throw InputError(param("map.count") +
                     " sets the fibonacci directions or angle-matched seeds; " +
                     "the paper rays are d = " + std::to_string(o.landmarks.paper.d) +
                     " (d x d rays): leave it out, or choose " + param("map.landmarks") +
                     " fibonacci or angle-matched");
  }
  if (overrides.landmark_count) o.landmarks.count = *overrides.landmark_count;
  if (overrides.master_sharpness || overrides.slave_sharpness || overrides.margin ||
      overrides.smoothness_goal || overrides.end_slope) {
    if (o.model != MapModel::Radial) {
      throw InputError("only the radial model rounds the hulls; " + param("map.master_sharpness") +
                       ", " + param("map.slave_sharpness") + ", " + param("map.margin") + ", " +
                       param("map.end_slope") + " and " + param("map.smoothness_goal") + " need " +
                       param("map.model") + " radial");
    }
    if (overrides.end_slope) o.radial_shell_end_slope = *overrides.end_slope;
    if (overrides.master_sharpness) o.radial_master_sharpness = *overrides.master_sharpness;
    if (overrides.slave_sharpness) o.radial_sharpness = *overrides.slave_sharpness;
    if (overrides.margin) o.radial_margin = *overrides.margin;
    // A rounding asked for is the rounding used, unless a goal is asked for as well.
    if (overrides.master_sharpness || overrides.slave_sharpness) o.radial_smoothness_goal = 0.0;
    if (overrides.smoothness_goal) o.radial_smoothness_goal = *overrides.smoothness_goal;
  }
  check_map_options(o);
  return o;
}

void check_map_options(const MapOptions& o) {
  check_filters(o.filter);
  if (!std::isfinite(o.fit.lambda) || o.fit.lambda < 0.0) {
    throw InputError("lambda = " + format_double(o.fit.lambda) +
                     " must be a finite number >= 0 (0 interpolates the landmarks)");
  }
  if (o.model != MapModel::Radial && o.fit.kernel == Kernel::Wendland &&
      !(o.fit.support > 0.0 && std::isfinite(o.fit.support))) {
    throw InputError("the wendland kernel needs " + param("spline.support") +
                     " > 0 (a radius in metres); got " + format_double(o.fit.support));
  }
  for (const auto& [value, name] : {std::pair{o.radial_master_sharpness, "map.master_sharpness"},
                                    std::pair{o.radial_sharpness, "map.slave_sharpness"}}) {
    if (!(value >= 1.0 && value <= 1e4)) {
      throw InputError(param(name) + " " + format_double(value) +
                       " is outside [1, 1e4] (the presets use 60 for the master hull and 200 for "
                       "the slave hull)");
    }
  }
  if (!(o.radial_shell_end_slope >= 0.05 && o.radial_shell_end_slope <= 1.0)) {
    throw InputError(param("map.end_slope") + " " + format_double(o.radial_shell_end_slope) +
                     " is outside [0.05, 1] (the recommended preset uses 0.5; 1 is the profile "
                     "of mapping files of version 3)");
  }
  if (!(o.radial_smoothness_goal >= 0.0 && std::isfinite(o.radial_smoothness_goal))) {
    throw InputError(param("map.smoothness_goal") + " " + format_double(o.radial_smoothness_goal) +
                     " must be a finite number >= 0 (per second; 0 keeps the roundings as given; "
                     "the presets use 100)");
  }
  if (!(o.quality.sample_rate >= QualityOptions::kMinSampleRate &&
        o.quality.sample_rate <= QualityOptions::kMaxSampleRate)) {
    throw InputError(param("map.rate") + " " + format_g(o.quality.sample_rate) +
                     " must be the master recording's sample rate in Hz, " +
                     format_g(QualityOptions::kMinSampleRate) + " to " +
                     format_g(QualityOptions::kMaxSampleRate));
  }
  if (!(o.radial_margin >= 0.0 && o.radial_margin <= 0.05)) {
    throw InputError(
        param("map.margin") + " " + format_double(o.radial_margin) +
        " is outside [0, 0.05] (a fraction of the slave radius; the presets use 0.003)");
  }
  if (o.min_samples < 5) {
    throw InputError("min_samples = " + std::to_string(o.min_samples) + " must be at least 5");
  }
}

ThinPlateSpline fit_spline(const Eigen::MatrixX3d& source, const Eigen::MatrixX3d& target,
                           const FitOptions& options) {
  // Wendland's K is sparse: CHOLMOD through the Schur complement scales to 10^5 landmarks.
  return options.kernel == Kernel::Wendland ? fit_wendland_sparse(source, target, options)
                                            : fit_tps(source, target, options);
}

namespace {

/// The radial model sends each ray from the origin to one point of the slave boundary: refuse a
/// boundary that a ray from its origin crosses more than once, naming the directions.
void require_star_shaped(const LandmarkBoundary& boundary, const MapOptions& o,
                         const std::string& name) {
  constexpr int kDirections = 1000;
  const BoundaryStarCheck check = check_star_shaped(boundary, kDirections);
  if (check.rays.star_shaped) return;
  const Eigen::MatrixX3d D = fibonacci_directions(kDirections);
  std::string where;
  for (std::size_t k = 0; k < std::min<std::size_t>(3, check.rays.multiple.size()); ++k) {
    const Eigen::RowVector3d u = D.row(check.rays.multiple[k]);
    where += std::string(k ? ", " : "") + "(" + format_fixed(u.x(), 3) + ", " +
             format_fixed(u.y(), 3) + ", " + format_fixed(u.z(), 3) + ")";
  }
  throw InputError("the boundary of " + name + " is not star-shaped from its ray origin (" +
                   centre_method_name(o.landmarks.centre) + "): the rays in " +
                   std::to_string(check.rays.multiple.size()) + " of " +
                   std::to_string(kDirections) + " directions cross it more than once (e.g. " +
                   where + " in its normalised frame), so the radial model cannot map it; use " +
                   param("map.model") + " flow, or a convex boundary (" + param("boundary.method") +
                   " convex)");
}

/// Grid cell (normalised master units) of the shell profile's thinned master hull: 3 % of the
/// extent, still below the master rounding's width; 1 % kept twice the facets, and the
/// evaluation's cost with them, for no better match (docs/mapping.md, "Measured").
constexpr double kShellMasterCell = 0.03;

/// The convex hull of the vertices of `hull` thinned to the farthest from the frame's origin in
/// each cell of a grid of `cell` (normalised units), or nothing where the thinning leaves too
/// few points or a degenerate hull.
std::optional<TriangleMesh> thinned_hull(const TriangleMesh& hull, const RadialFrame& f,
                                         double cell) {
  const Eigen::MatrixX3d Q =
      (hull.V.rowwise() - f.origin.transpose()).array().rowwise() / f.scale.transpose().array();
  std::unordered_map<std::uint64_t, Eigen::Index> farthest;
  const auto key = [&](const Eigen::Vector3d& q) {
    std::uint64_t k = 0;
    for (int c = 0; c < 3; ++c)
      k = k * 1000003u + std::uint64_t(std::int64_t(std::floor(q(c) / cell)) + (1 << 20));
    return k;
  };
  for (Eigen::Index v = 0; v < Q.rows(); ++v) {
    const auto [it, added] = farthest.try_emplace(key(Q.row(v).transpose()), v);
    if (!added && Q.row(v).squaredNorm() > Q.row(it->second).squaredNorm()) it->second = v;
  }
  if (farthest.size() < 8) return std::nullopt;
  std::vector<Eigen::Index> kept;
  kept.reserve(farthest.size());
  for (const auto& [k, v] : farthest) kept.push_back(v);
  std::sort(kept.begin(), kept.end());  // the hull's input in a fixed order
  Eigen::MatrixX3d P(Eigen::Index(kept.size()), 3);
  for (std::size_t i = 0; i < kept.size(); ++i) P.row(Eigen::Index(i)) = hull.V.row(kept[i]);
  try {
    return convex_hull(P);
  } catch (const std::exception&) {
    return std::nullopt;  // degenerate thinning
  }
}

/// The shell profile's master planes (mapping/radial.h): a coarser polytope that contains the
/// master hull. At the master hull's rounding (sharpness 60: about 1 / 60 of the normalised
/// radius) the small facets of a dense recording's hull are not seen, but each one costs an
/// exponential in every evaluation near its direction. So the hull is thinned (thinned_hull)
/// and each of its planes pushed out until it supports every vertex of the master hull: an
/// outer polytope (the master boundary stays inside it, as the outer rounding needs) that
/// exceeds the hull by about `cell` at most.
/// `fine` is hull_planes() of `hull`, returned as it is where the thinning cannot be used.
Eigen::MatrixX3d coarse_outer_planes(const TriangleMesh& hull, const Eigen::MatrixX3d& fine,
                                     const RadialFrame& f, double cell) {
  const std::optional<TriangleMesh> coarse = thinned_hull(hull, f, cell);
  if (!coarse) return fine;
  Eigen::MatrixX3d A;
  try {
    A = hull_planes(*coarse, f.origin, f.scale);
  } catch (const InputError&) {
    return fine;  // the origin outside the thinned hull
  }
  const Eigen::MatrixX3d Q =
      (hull.V.rowwise() - f.origin.transpose()).array().rowwise() / f.scale.transpose().array();
  for (Eigen::Index p = 0; p < A.rows(); ++p) {
    const Eigen::Vector3d n = A.row(p).transpose().normalized();
    const double d = (Q * n).maxCoeff();  // > 0: the origin is inside the master hull
    A.row(p) = (n / d).transpose();
  }
  return A;
}

/// Slave planes above RadialHulls::kMaxSlavePlanes (a fine CAD or scanned mesh given as
/// --slave-boundary, not the hull of a demonstration) are thinned to an inner polytope
/// (coarse_inner_planes): a cube-map cell of the slave hull's rounding would list tens of
/// thousands of them, and the evaluation go through every one.

/// Grid cell (normalised slave units) of that thinning. With a UV sphere of 4 million triangles
/// (2 million planes, radius 0.12 m) as the object of the simulated shoulder (docs/mapping.md
/// has the commands): at 6 % the value and Jacobian took 0.91 us (p99) and the Hausdorff
/// distance was 3.37 mm (3,480 triangles, not thinned: 0.74 us, 3.03 mm); at 3 % 1.94 us and
/// 3.49 mm, at 10 % 0.64 us and 5.09 mm, at 15 % 0.59 us and 5.24 mm (an equal sphere from a
/// scratch generator).
constexpr double kSlaveThinCell = 0.06;

/// The planes of a coarser polytope inside the convex slave boundary: the hull of a subset of
/// its vertices (thinned_hull at `cell`), which lies inside it, short of it by about the
/// sagitta of its facets. `fine` is returned where the thinning cannot be used.
Eigen::MatrixX3d coarse_inner_planes(const TriangleMesh& hull, const Eigen::MatrixX3d& fine,
                                     const RadialFrame& f, double cell) {
  const std::optional<TriangleMesh> coarse = thinned_hull(hull, f, cell);
  if (!coarse) return fine;
  try {
    return hull_planes(*coarse, f.origin, f.scale);
  } catch (const InputError&) {
    return fine;  // the origin outside the thinned hull
  }
}

/// The mapping model through the landmark pairs of `m`.
/// `soften` multiplies the radial hull variant's sharpness on both hulls (shell profile).
Mapping fit_model(MapResult& m, const MapOptions& o, const MapNames& names, Prepared& p,
                  double soften = 1.0) {
  const Eigen::MatrixX3d& M = m.landmarks.master;
  const Eigen::MatrixX3d& S = m.landmarks.slave;
  switch (o.model) {
    case MapModel::Tps:
      return fit_spline(M, S, o.fit);
    case MapModel::Radial: {
      const RadialFrame fm = radial_frame(m.landmarks.report.master);
      const RadialFrame fs = radial_frame(m.landmarks.report.slave);
      // Convex boundaries: the hull variant, which follows the boundaries between the landmark
      // directions too; otherwise (a star-shaped alpha wrap) the spline variant. A convex
      // boundary with its origin inside every facet plane (what hull_planes checks) is crossed
      // once by every ray from that origin, so only a boundary that is not convex is cast.
      if (!p.radial_planes) {
        const auto planes = [](const TriangleMesh& mesh, const RadialFrame& f) {
          try {
            return hull_planes(mesh, f.origin, f.scale);
          } catch (const InputError&) {
            return Eigen::MatrixX3d();
          }
        };
        Eigen::MatrixX3d master = planes(m.master_boundary.mesh, fm);
        Eigen::MatrixX3d slave = planes(m.slave_boundary.mesh, fs);
        if (slave.rows() > RadialHulls::kMaxSlavePlanes)
          slave = coarse_inner_planes(m.slave_boundary.mesh, slave, fs, kSlaveThinCell);
        if (o.radial_profile == RadialProfile::Shell && master.rows() > 0)
          master = coarse_outer_planes(m.master_boundary.mesh, master, fm, kShellMasterCell);
        p.radial_planes.emplace(std::move(master), std::move(slave));
      }
      RadialHulls hulls;
      hulls.sharpness = soften * o.radial_sharpness;
      hulls.profile = o.radial_profile;
      hulls.master_sharpness = soften * o.radial_master_sharpness;
      hulls.shell_start = o.radial_shell_start;
      hulls.shell_peak = o.radial_shell_peak;
      hulls.shell_end_slope = o.radial_shell_end_slope;
      hulls.margin = o.radial_margin;
      if (o.radial_profile == RadialProfile::Core) {  // the version-2 map, as it was
        hulls.sharpness = hulls.master_sharpness = RadialHulls::kCoreSharpness;
        hulls.margin = RadialHulls::kCoreMargin;
        hulls.correction_support = RadialHulls::kCoreSupport;
      }
      hulls.master_planes = p.radial_planes->first;
      hulls.slave_planes = p.radial_planes->second;
      if (hulls.master_planes.rows() == 0) require_star_shaped(*p.master_rays, o, names.master);
      if (hulls.slave_planes.rows() == 0) require_star_shaped(*p.slave_rays, o, names.slave);
      if (!o.radial_hull || hulls.master_planes.rows() == 0 || hulls.slave_planes.rows() == 0)
        hulls = RadialHulls{};
      return fit_radial(M, S, fm, fs, RadialOptions{}, hulls);
    }
    case MapModel::Flow: {
      FlowOptions f;
      f.fit = o.fit;
      FlowReport fr;
      // Every step must be near the identity wherever the map is checked afterwards.
      const Eigen::MatrixX3d grid = grid_inside(*p.master, o.quality.grid);
      Eigen::MatrixX3d check(m.master_samples.rows() + grid.rows(), 3);
      check << m.master_samples, grid;
      FlowMap flow = fit_flow(M, S, check, f, &fr);
      m.report.flow_steps = fr.steps;
      return flow;
    }
  }
  throw ComputeError("unknown mapping model");
}

/// MapOptions::radial_smoothness_goal: while the radial hull variant's map is rougher than the
/// goal along the master recording, refit it with both roundings softened by the next factor.
/// `image` gets g and dg/dx of the final map at the master samples, where it measured them
/// (for the check), else it is left empty.
void soften_roundings(MapResult& m, const MapNames& names, Prepared& p,
                      std::optional<SampleImage>& image) {
  const MapOptions& o = m.options;
  const RadialMap* radial = m.mapping.radial();
  if (!(o.radial_smoothness_goal > 0.0) || radial == nullptr || radial->parts().hulls.empty() ||
      radial->parts().hulls.profile != RadialProfile::Shell)
    return;
  MapReport& r = m.report;
  image.emplace();  // each measurement is of the map m holds then: the last one of the final map
  const auto per_second = [&] {
    return trajectory_smoothness(m.mapping, m.master_samples, o.quality, &*image) *
           o.quality.sample_rate;
  };
  r.rounding_smoothness_per_s.push_back(per_second());
  for (const double factor : kRadialSoftening) {
    // Met, or not a number a softer rounding could lower (no steps measured, a Jacobian that
    // is not finite): the rounding stays.
    const double now = r.rounding_smoothness_per_s.back();
    if (!std::isfinite(now) || now <= o.radial_smoothness_goal) break;
    m.mapping =
        in_stage("radial fit with its roundings softened (sharpness x " + format_g(factor) + ")",
                 [&] { return fit_model(m, o, names, p, factor); });
    r.rounding_factor = factor;
    r.rounding_smoothness_per_s.push_back(per_second());
  }
}

/// Landmarks, model fit and check, once both boundaries are known (and their queries in `p`).
void finish_map(MapResult& m, const MapNames& names, Clock::time_point start, Prepared& p) {
  const MapOptions& options = m.options;
  MapReport& r = m.report;
  auto t = Clock::now();
  m.landmarks =
      in_stage("landmarks (" + landmark_method_name(options.landmarks.method) +
                   ") between the boundaries of " + names.master + " and " + names.slave,
               [&] {
                 check_landmark_options(options.landmarks);  // before any geometry
                 const CentreMethod centre = options.landmarks.centre;
                 // On the queries of the run: one hierarchy a boundary (MeshQuery::in_frame).
                 // And on the boundaries' checks (Boundary::check): a mesh is checked once.
                 p.master_rays.emplace(m.master_boundary.mesh, centre, "master boundary",
                                       p.master ? &*p.master : nullptr, &m.master_boundary.check);
                 p.slave_rays.emplace(m.slave_boundary.mesh, centre, "slave boundary",
                                      p.slave ? &*p.slave : nullptr, &m.slave_boundary.check);
                 return compute_landmarks(*p.master_rays, *p.slave_rays, options.landmarks);
               });
  r.landmark_seconds = seconds_since(t);
  r.pairs = m.landmarks.master.rows();

  t = Clock::now();
  const std::string what =
      options.model == MapModel::Tps ? "spline" : map_model_name(options.model);
  m.mapping = in_stage(what + " fit (" + fit_label(options) + ") through " +
                           std::to_string(r.pairs) + " landmark pairs",
                       [&] { return fit_model(m, options, names, p); });
  r.fit_seconds = seconds_since(t);
  t = Clock::now();
  std::optional<SampleImage> sample_image;
  soften_roundings(m, names, p, sample_image);
  r.rounding_seconds = seconds_since(t);
  r.max_residual = m.mapping.landmark_residuals().rowwise().norm().maxCoeff();
  const ThinPlateSpline* tps = m.mapping.tps();
  r.bending_energy = tps ? tps->bending_energy() : std::numeric_limits<double>::quiet_NaN();
  r.condition = tps ? tps->condition_estimate() : std::numeric_limits<double>::quiet_NaN();

  t = Clock::now();
  TriangleMesh refined;
  m.mapped_master_boundary =
      map_master_boundary(m.mapping, m.master_boundary.mesh, m.slave_boundary.mesh, refined);
  if (!m.mapped_master_boundary.V.allFinite()) {
    throw ComputeError("the fitted mapping (" + fit_label(options) +
                       ") gives non-finite values on the master boundary; try " +
                       param("spline.lambda") + " 1e-6");
  }
  r.quality = in_stage("check", [&] {
    return measure_map(m.mapping, refined, *p.slave, m.master_samples, options.quality,
                       &m.mapped_master_boundary.V, sample_image ? &*sample_image : nullptr);
  });
  const MapQuality& q = r.quality;
  r.boundary_inside = q.boundary_inside;
  r.samples_inside = q.samples_inside;
  r.max_outside = q.max_outside;
  r.folded = q.samples.fraction;
  r.mapped_volume = volume(m.mapped_master_boundary);
  r.check_seconds = seconds_since(t);
  r.total_seconds = seconds_since(start);
  if (folds(q) && !options.allow_folds) {
    throw ComputeError("the " + std::string(map_model_name(options.model)) + " mapping (" +
                       fit_label(options) + ") is refused: " + fold_message(q) + " (" +
                       param("map.allow_folds") + " writes it anyway)");
  }
}

/// Check the options, then filter and bound the master demonstration.
MapResult start_map(const Eigen::MatrixX3d& master_samples, const MapOptions& options,
                    const MapNames& names, Prepared& p) {
  check_map_options(options);
  MapResult m;
  m.options = options;
  run_side(master_samples, options, names.master, m.master_kept, m.master_samples,
           m.master_boundary, p.master, m.report.master);
  return m;
}

}  // namespace

TriangleMesh map_master_boundary(const Mapping& g, const TriangleMesh& master_boundary,
                                 const TriangleMesh& slave_boundary, TriangleMesh& refined) {
  const auto diagonal = [](const Eigen::MatrixX3d& V) {
    return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  };
  const TriangleMesh base = subdivide(
      master_boundary, kMappedBoundaryEdge * diagonal(master_boundary.V), kMappedBoundaryFaces / 4);
  TriangleMesh image;
  refined = refine_by_image(
      base, [&](const Eigen::MatrixX3d& P) { return g.evaluate(P); },
      kMappedImageEdge * diagonal(slave_boundary.V), kMappedBoundaryFaces, image.V,
      std::min(kMappedChord * diagonal(slave_boundary.V), kMappedChordCap));
  image.F = refined.F;
  return image;
}

MapResult build_map(const Eigen::MatrixX3d& master_samples, const Eigen::MatrixX3d& slave_samples,
                    const MapOptions& options, const MapNames& names) {
  const auto start = Clock::now();
  Prepared p;
  MapResult m = start_map(master_samples, options, names, p);
  run_side(slave_samples, options, names.slave, m.slave_kept, m.slave_samples, m.slave_boundary,
           p.slave, m.report.slave);
  finish_map(m, names, start, p);
  return m;
}

MapResult build_map(const Eigen::MatrixX3d& master_samples, const TriangleMesh& slave_boundary,
                    const MapOptions& options, const MapNames& names) {
  const auto start = Clock::now();
  // One check of the mesh, for each stage that requires something of it (of a mesh of a
  // million triangles it takes 0.15-0.25 s; the map checked it three times).
  MeshCheck check = check_mesh(slave_boundary);
  require_single_solid(check, names.slave);
  try {
    require_enclosing_boundary(slave_boundary, &check);  // and not flat: the clamp needs a volume
  } catch (const InputError& e) {
    throw InputError(names.slave + ": " + e.raw());
  }
  Prepared p;
  MapResult m = start_map(master_samples, options, names, p);
  MapReport& r = m.report;
  m.slave_boundary.mesh = slave_boundary;
  m.slave_boundary.check = std::move(check);
  m.slave_boundary.method = options.boundary.method;
  m.slave_boundary.notes = "given: " + names.slave;
  r.slave_boundary_given = true;
  r.slave.measures.volume = volume(slave_boundary);
  r.slave.measures.area = area(slave_boundary);
  // As BoundaryClamp names it (the check used to build one here).
  p.slave.emplace(slave_boundary, MeshQueryOptions{true, "the slave boundary mesh"});
  finish_map(m, names, start, p);
  return m;
}

std::string map_pipeline_json(const MapResult& result) {
  return pipeline_object(result).dump();
}

std::string map_report_json(const MapResult& m) {
  const MapReport& r = m.report;
  const json j = {{"pipeline", pipeline_object(m)},
                  {"master", side_report(r.master, m.master_boundary, m.master_samples)},
                  {"slave", side_report(r.slave, m.slave_boundary, m.slave_samples)},
                  {"landmarks", json::parse(landmark_report_json(m.landmarks))},
                  {"landmark_seconds", r.landmark_seconds},
                  {"fit",
                   {{"pairs", r.pairs},
                    {"model", map_model_name(m.mapping.model())},
                    {"flow_steps", r.flow_steps},
                    {"rounding",
                     {{"factor", r.rounding_factor},
                      {"smoothness_goal_per_s", m.options.radial_smoothness_goal},
                      {"smoothness_tried_per_s", r.rounding_smoothness_per_s},
                      {"seconds", r.rounding_seconds}}},
                    {"centres", m.mapping.tps() ? m.mapping.tps()->centre_count() : 0},
                    {"kernel", kernel_name(m.options.fit.kernel)},
                    {"max_residual_m", r.max_residual},
                    {"bending_energy", finite_or_null(r.bending_energy)},
                    {"condition", finite_or_null(r.condition)},
                    {"affine", m.mapping.tps() != nullptr && m.mapping.tps()->is_affine()},
                    {"seconds", r.fit_seconds}}},
                  {"check",
                   {{"master_boundary_vertices_inside_slave", r.boundary_inside},
                    {"master_samples_inside_slave", r.samples_inside},
                    {"max_outside_m", r.max_outside},
                    {"folded", r.folded},
                    {"quality", json::parse(map_quality_json(r.quality))},
                    {"mapped_master_volume_m3", r.mapped_volume},
                    {"slave_volume_m3", r.slave.measures.volume},
                    {"seconds", r.check_seconds}}},
                  {"total_seconds", r.total_seconds}};
  return j.dump(2) + "\n";
}

void write_map(const std::filesystem::path& path, const MapResult& result) {
  const json extra = {{"pipeline", pipeline_object(result)}};
  write_mapping(path, result.mapping, extra.dump(), &result.slave_boundary.mesh);
}

}  // namespace workspan
