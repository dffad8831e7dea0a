// SPDX-License-Identifier: GPL-3.0-or-later
#include "pipeline/pipeline.h"

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "boundary/measures.h"
#include "common/csv.h"
#include "common/error.h"
#include "mapping/clamp.h"
#include "preprocess/pipeline.h"
#include "tps/mapping_file.h"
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
    throw InputError(prefix + ": " + e.what());
  } catch (const ComputeError& e) {
    throw ComputeError(prefix + ": " + e.what());
  }
}

/// Fraction of the rows of X where det(dg/dx) <= 0.
double fraction_folded(const ThinPlateSpline& g, const Eigen::MatrixX3d& X) {
  if (X.rows() == 0) return 0.0;
  const Eigen::MatrixXd J = g.evaluate_jacobians(X);  // #X by 9, row-major dg/dx
  Eigen::Index folded = 0;
  for (Eigen::Index i = 0; i < J.rows(); ++i) {
    const Eigen::Matrix<double, 1, 9> row = J.row(i);
    const Eigen::Matrix3d j =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(row.data());
    if (j.determinant() <= 0.0) ++folded;
  }
  return static_cast<double>(folded) / static_cast<double>(X.rows());
}

std::string filter_label(const std::string& spec) {
  return spec.empty() ? "none" : spec;
}

Eigen::MatrixX3d rows_of(const Eigen::MatrixX3d& P, const std::vector<Eigen::Index>& rows) {
  Eigen::MatrixX3d out(static_cast<Eigen::Index>(rows.size()), 3);
  for (std::size_t i = 0; i < rows.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = P.row(rows[i]);
  return out;
}

/// Filter and bound one demonstration.
void run_side(const Eigen::MatrixX3d& samples, const MapOptions& o, const FilterPipeline& filter,
              const std::string& name, std::vector<Eigen::Index>& kept, Eigen::MatrixX3d& filtered,
              Boundary& boundary, MapSideReport& report) {
  report.samples = samples.rows();
  if (!samples.allFinite()) {
    throw InputError(name + " has a NaN or infinite position; remove that sample");
  }
  const auto t0 = Clock::now();
  const PipelineResult f = in_stage(name + ": filter '" + filter_label(o.filter) + "'",
                                    [&] { return run_filters(samples, filter); });
  report.filter_seconds = seconds_since(t0);
  report.filters = f.reports;
  kept = f.kept;
  report.kept = static_cast<Eigen::Index>(kept.size());
  if (report.kept < o.min_samples) {
    throw InputError(name + ": only " + std::to_string(report.kept) + " of " +
                     std::to_string(report.samples) + " samples are left after the filter '" +
                     filter_label(o.filter) + "'; at least " + std::to_string(o.min_samples) +
                     " are needed to outline a workspace: record a longer demonstration or "
                     "loosen the filter (--filter none)");
  }
  filtered = rows_of(samples, kept);
  boundary = in_stage(name + ": boundary (" + method_name(o.boundary.method) + ")",
                      [&] { return compute_boundary(filtered, o.boundary); });
  report.measures = measure_boundary(boundary, filtered);
}

std::string fit_label(const FitOptions& f) {
  std::string s = std::string("kernel ") + kernel_name(f.kernel);
  if (f.kernel == Kernel::Wendland) s += ", support " + format_double(f.support) + " m";
  return s + ", lambda " + format_double(f.lambda);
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
  return {{"preset", preset_name(o.preset)},
          {"filter", filter_label(o.filter)},
          {"boundary", boundary},
          {"landmarks", landmarks},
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
      o.filter = "downsample=" + std::to_string(kPaperDownsample);
      o.boundary.method = BoundaryMethod::Slices;
      o.landmarks.method = LandmarkMethod::PaperRays;
      o.landmarks.paper.d = 10;
      o.fit.kernel = Kernel::Paper;
      break;
    case MapPreset::Recommended:
      o.filter = kRecommendedFilter;
      o.boundary.method = BoundaryMethod::Convex;
      o.landmarks.method = LandmarkMethod::Fibonacci;
      o.landmarks.count = 100;
      o.fit.kernel = Kernel::Biharmonic;
      break;
  }
  o.fit.lambda = 0.0;
  if (overrides.filter) o.filter = *overrides.filter;
  if (overrides.boundary) o.boundary.method = *overrides.boundary;
  if (overrides.landmarks) o.landmarks.method = *overrides.landmarks;
  if (overrides.kernel) o.fit.kernel = *overrides.kernel;
  if (overrides.lambda) o.fit.lambda = *overrides.lambda;
  if (overrides.support) o.fit.support = *overrides.support;
  check_map_options(o);
  return o;
}

void check_map_options(const MapOptions& o) {
  (void)parse_filter_spec(o.filter);
  if (!std::isfinite(o.fit.lambda) || o.fit.lambda < 0.0) {
    throw InputError("lambda = " + format_double(o.fit.lambda) +
                     " must be a finite number >= 0 (0 interpolates the landmarks)");
  }
  if (o.fit.kernel == Kernel::Wendland && !(o.fit.support > 0.0 && std::isfinite(o.fit.support))) {
    throw InputError(
        "the wendland kernel needs a support radius > 0 in metres (--support R); got " +
        format_double(o.fit.support));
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

MapResult build_map(const Eigen::MatrixX3d& master_samples, const Eigen::MatrixX3d& slave_samples,
                    const MapOptions& options, const MapNames& names) {
  const auto start = Clock::now();
  check_map_options(options);
  const FilterPipeline filter = parse_filter_spec(options.filter);
  MapResult m;
  m.options = options;
  MapReport& r = m.report;
  run_side(master_samples, options, filter, names.master, m.master_kept, m.master_samples,
           m.master_boundary, r.master);
  run_side(slave_samples, options, filter, names.slave, m.slave_kept, m.slave_samples,
           m.slave_boundary, r.slave);

  auto t = Clock::now();
  m.landmarks = in_stage("landmarks (" + landmark_method_name(options.landmarks.method) +
                             ") between the boundaries of " + names.master + " and " + names.slave,
                         [&] {
                           return compute_landmarks(m.master_boundary.mesh, m.slave_boundary.mesh,
                                                    options.landmarks);
                         });
  r.landmark_seconds = seconds_since(t);
  r.pairs = m.landmarks.master.rows();

  t = Clock::now();
  m.spline =
      in_stage("spline fit (" + fit_label(options.fit) + ") through " + std::to_string(r.pairs) +
                   " landmark pairs",
               [&] { return fit_spline(m.landmarks.master, m.landmarks.slave, options.fit); });
  r.fit_seconds = seconds_since(t);
  r.max_residual = m.spline.landmark_residuals().rowwise().norm().maxCoeff();
  r.bending_energy = m.spline.bending_energy();
  r.condition = m.spline.condition_estimate();

  t = Clock::now();
  m.mapped_master_boundary.V = m.spline.evaluate(m.master_boundary.mesh.V);
  m.mapped_master_boundary.F = m.master_boundary.mesh.F;
  if (!m.mapped_master_boundary.V.allFinite()) {
    throw ComputeError("the fitted spline (" + fit_label(options.fit) +
                       ") gives non-finite values on the master boundary; try --lambda 1e-6");
  }
  r.boundary_inside = fraction_inside(m.slave_boundary.mesh, m.mapped_master_boundary.V);
  const Eigen::MatrixX3d image = m.spline.evaluate(m.master_samples);
  r.samples_inside = fraction_inside(m.slave_boundary.mesh, image);
  const BoundaryClamp slave(m.slave_boundary.mesh);
  for (Eigen::Index i = 0; i < image.rows(); ++i)
    r.max_outside = std::max(r.max_outside, slave.signed_distance(image.row(i).transpose()));
  r.folded = fraction_folded(m.spline, m.master_samples);
  r.mapped_volume = volume(m.mapped_master_boundary);
  r.check_seconds = seconds_since(t);
  r.total_seconds = seconds_since(start);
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
                    {"centres", m.spline.centre_count()},
                    {"kernel", kernel_name(m.options.fit.kernel)},
                    {"max_residual_m", r.max_residual},
                    {"bending_energy", r.bending_energy},
                    {"condition", std::isfinite(r.condition) ? json(r.condition) : json(nullptr)},
                    {"affine", m.spline.is_affine()},
                    {"seconds", r.fit_seconds}}},
                  {"check",
                   {{"master_boundary_vertices_inside_slave", r.boundary_inside},
                    {"master_samples_inside_slave", r.samples_inside},
                    {"max_outside_m", r.max_outside},
                    {"folded", r.folded},
                    {"mapped_master_volume_m3", r.mapped_volume},
                    {"slave_volume_m3", r.slave.measures.volume},
                    {"seconds", r.check_seconds}}},
                  {"total_seconds", r.total_seconds}};
  return j.dump(2) + "\n";
}

void write_map(const std::filesystem::path& path, const MapResult& result) {
  const json extra = {
      {"slave_boundary", json::parse(slave_boundary_json(result.slave_boundary.mesh))},
      {"pipeline", pipeline_object(result)}};
  write_mapping(path, result.spline, extra.dump());
}

}  // namespace workspan
