// SPDX-License-Identifier: GPL-3.0-or-later
// workspan map: the whole pipeline, from a master and a slave demonstration to a mapping file
// (pipeline/pipeline.h): filter, boundaries, landmark pairs, spline, check.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "cli/command.h"
#include "common/error.h"
#include "common/format.h"
#include "common/output.h"
#include "io/mesh_io.h"
#include "io/points.h"
#include "pipeline/export.h"
#include "pipeline/pipeline.h"

namespace workspan::cli {
namespace {

struct MapCliOptions {
  std::string master;
  std::string slave;
  std::string slave_boundary;
  std::string out;
  std::string preset = "recommended";
  std::string boundary;
  std::string landmarks;
  std::string kernel;
  double lambda = 0.0;
  double support = 0.0;
  std::string filter;
  std::string export_dir;
  std::string model;
  std::string centre;
  bool allow_folds = false;
  int count = 0;
  double master_sharpness = 0.0, slave_sharpness = 0.0, margin = 0.0, smoothness_goal = 0.0;
  double end_slope = 0.0;
  double rate = 0.0;  // --rate; 0: the master recording's t column, else QualityOptions'
  CLI::Option* rate_flag = nullptr;
  CLI::Option* margin_flag = nullptr;
  CLI::Option* end_slope_flag = nullptr;
  CLI::Option* smoothness_goal_flag = nullptr;
  CLI::Option* master_sharpness_flag = nullptr;
  CLI::Option* slave_sharpness_flag = nullptr;
  CLI::Option* count_flag = nullptr;
  CLI::Option* model_flag = nullptr;
  CLI::Option* centre_flag = nullptr;
  CLI::Option* boundary_flag = nullptr;
  CLI::Option* landmarks_flag = nullptr;
  CLI::Option* kernel_flag = nullptr;
  CLI::Option* lambda_flag = nullptr;
  CLI::Option* support_flag = nullptr;
  CLI::Option* filter_flag = nullptr;
};

/// The preset with every flag that was given on top, whatever the order of the flags.
MapOptions options_from(const MapCliOptions& c) {
  MapOverrides o;
  if (c.filter_flag->count() > 0) {
    try {
      o.filter = parse_filter_spec(c.filter);
    } catch (const InputError& e) {
      throw InputError("--filter: " + e.raw());
    }
  }
  if (c.boundary_flag->count() > 0) o.boundary = parse_boundary_method(c.boundary);
  if (c.landmarks_flag->count() > 0) o.landmarks = parse_landmark_method(c.landmarks);
  if (c.kernel_flag->count() > 0) {
    Kernel k{};
    if (!parse_kernel(c.kernel.c_str(), k)) {
      throw InputError("unknown kernel '" + c.kernel + "'; use paper, biharmonic or wendland");
    }
    o.kernel = k;
  }
  if (c.lambda_flag->count() > 0) o.lambda = c.lambda;
  if (c.support_flag->count() > 0) o.support = c.support;
  try {
    if (c.model_flag->count() > 0) o.model = parse_map_model(c.model);
    if (c.centre_flag->count() > 0) o.centre = parse_centre_method(c.centre);
    if (c.count_flag->count() > 0) o.landmark_count = c.count;
    if (c.master_sharpness_flag->count() > 0) o.master_sharpness = c.master_sharpness;
    if (c.slave_sharpness_flag->count() > 0) o.slave_sharpness = c.slave_sharpness;
    if (c.margin_flag->count() > 0) o.margin = c.margin;
    if (c.end_slope_flag->count() > 0) o.end_slope = c.end_slope;
    if (c.smoothness_goal_flag->count() > 0) o.smoothness_goal = c.smoothness_goal;
    MapOptions options = map_options(parse_map_preset(c.preset), o);
    options.allow_folds = c.allow_folds;
    if (c.rate_flag->count() > 0) {  // else the master recording's t column, read later
      options.quality.sample_rate = c.rate;
      check_map_options(options);
    }
    return options;
  } catch (const InputError& e) {
    throw InputError(std::string("map: ") + e.raw());
  }
}

/// Why a t column that never decreases gives no sample rate (recording_rate is 0), as
/// measured: the samples it stands still between, or the median step that has no finite
/// inverse. A column with every value twice stands still between half the pairs, not "most".
std::string no_rate_reason(const PointSet& points) {
  const int t = points.extra_column("t");
  const Eigen::Index pairs = points.extra.rows() - 1;
  std::vector<double> steps;
  steps.reserve(static_cast<std::size_t>(pairs));
  for (Eigen::Index i = 0; i < pairs; ++i)
    steps.push_back(points.extra(i + 1, t) - points.extra(i, t));
  const auto still = std::count(steps.begin(), steps.end(), 0.0);
  if (still == pairs) {
    return "t is " + format_double(points.extra(0, t)) + " s at all " + std::to_string(pairs + 1) +
           " samples";
  }
  if (2 * still >= pairs) {
    return "t stands still between " + std::to_string(still) + " of the " + std::to_string(pairs) +
           " pairs of consecutive samples (" +
           format_percent(static_cast<double>(still) / static_cast<double>(pairs)) +
           "), so the median step is 0";
  }
  const auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  return "the median step of t between consecutive samples, " + format_g(*mid) +
         " s, gives no finite rate above 0";
}

std::string litres(double m3) {
  return format_g(m3 * 1000.0, 4) + " l";
}

void print_side(const char* role, const std::string& file, const MapSideReport& r,
                const Boundary& b) {
  std::printf(
      "  %s '%s': %lld samples, %lld kept; boundary %s: %lld vertices, %s, %s of the kept "
      "samples inside (%.2f s)\n",
      role, file.c_str(), static_cast<long long>(r.samples), static_cast<long long>(r.kept),
      method_name(b.method).c_str(), static_cast<long long>(b.mesh.V.rows()),
      litres(r.measures.volume).c_str(), format_percent(r.measures.fraction_inside).c_str(),
      r.filter_seconds + b.seconds);
}

void print_summary(const MapCliOptions& c, const MapResult& m) {
  const MapOptions& o = m.options;
  const MapReport& r = m.report;
  std::printf(
      "map: preset %s; filter %s, boundary %s, landmarks %s from the %s, model %s, kernel %s, "
      "lambda %g\n",
      preset_name(o.preset).c_str(), filter_spec(o.filter).c_str(),
      method_name(o.boundary.method).c_str(), landmark_method_name(o.landmarks.method).c_str(),
      centre_method_name(o.landmarks.centre).c_str(), map_model_name(o.model),
      o.model == MapModel::Radial ? "-" : kernel_name(o.fit.kernel), o.fit.lambda);
  print_side("master", c.master, r.master, m.master_boundary);
  if (r.slave_boundary_given) {
    std::printf("  slave boundary '%s' (given): %lld vertices, %s\n", c.slave_boundary.c_str(),
                static_cast<long long>(m.slave_boundary.mesh.V.rows()),
                litres(r.slave.measures.volume).c_str());
  } else {
    print_side("slave", c.slave, r.slave, m.slave_boundary);
  }
  const LandmarkReport& lr = m.landmarks.report;
  std::printf("  landmarks: %lld pairs from %d directions; merged %d, misses %zu + %zu (%.2f s)\n",
              static_cast<long long>(r.pairs), lr.rays, lr.merged, lr.master.misses.size(),
              lr.slave.misses.size(), r.landmark_seconds);
  if (m.mapping.tps()) {
    std::printf(
        "  spline: max landmark residual %.3g m, bending energy %.6g, condition estimate %.3g "
        "(%.2f s)\n",
        r.max_residual, r.bending_energy, r.condition, r.fit_seconds);
  } else if (m.mapping.flow()) {
    std::printf("  flow: %d steps, max landmark residual %.3g m (%.2f s)\n", r.flow_steps,
                r.max_residual, r.fit_seconds);
  } else {
    std::printf("  radial: max landmark residual %.3g m (%.3f s)\n", r.max_residual, r.fit_seconds);
    if (r.rounding_smoothness_per_s.size() > 1) {
      std::string tried;
      for (const double v : r.rounding_smoothness_per_s)
        tried += (tried.empty() ? "" : " -> ") + format_g(v, 3);
      std::printf(
          "  radial: roundings softened to sharpness x %s (smoothness p99.9 %s per second, goal "
          "%s; %.3f s)\n",
          format_g(r.rounding_factor).c_str(), tried.c_str(),
          format_g(o.radial_smoothness_goal).c_str(), r.rounding_seconds);
    }
  }
  std::printf(
      "  check: g maps %s of the master boundary's vertices and %s of the master samples "
      "inside the slave boundary (the farthest outside by %.3g mm); g folds (det dg/dx <= 0) at "
      "%s of the master samples; g(master boundary) encloses %s (slave boundary %s)\n",
      format_percent(r.boundary_inside).c_str(), format_percent(r.samples_inside).c_str(),
      1000 * r.max_outside, format_percent(r.folded).c_str(), litres(r.mapped_volume).c_str(),
      litres(r.slave.measures.volume).c_str());
  const MapQuality& q = r.quality;
  std::printf(
      "  quality: det dg/dx <= 0 at %lld of %lld samples and %lld of %lld grid points (smallest "
      "det / volume change %.3g); Hausdorff to the slave boundary %.3g mm; reach %s; "
      "smoothness p99.9 %.3g per sample (%.3g per second at %.4g Hz); value + Jacobian p99 "
      "%.3g us (%.3g us at consecutive samples)\n",
      static_cast<long long>(q.samples.folded), static_cast<long long>(q.samples.points),
      static_cast<long long>(q.grid.folded), static_cast<long long>(q.grid.points),
      std::min(q.samples.min_det_rel, q.grid.min_det_rel), 1000 * q.hausdorff,
      format_percent(q.reach).c_str(), q.smoothness_p999, q.smoothness_p999_per_s, q.sample_rate,
      q.eval_p99_us, q.eval_p99_in_order_us);
  std::printf("  wrote %s (with the slave boundary, for apply --clamp)%s%s%s in %.2f s\n",
              c.out.c_str(), c.export_dir.empty() ? "" : " and the export in '",
              c.export_dir.c_str(), c.export_dir.empty() ? "" : "'", r.total_seconds);
}

void run_map(const MapCliOptions& c) {
  // Check every flag before touching a file, so that a bad value costs nothing.
  MapOptions options = options_from(c);

  std::optional<ExportFolder> folder;  // before the transaction: removed after its files
  OutputTransaction tx;                // stage first: a bad output path fails before any work
  std::optional<MapExportPaths> exports;
  if (!c.export_dir.empty()) {
    // The export folder before -o, which may lie in it: --export creates a missing folder,
    // and -o in it was refused ("create it first") only when it did not exist yet.
    folder.emplace(c.export_dir);
    exports = stage_map_export(tx, c.export_dir);
    if (tx.stages(c.out)) {
      throw InputError("-o '" + c.out + "' is " + std::filesystem::path(c.out).filename().string() +
                       ", a file that --export '" + c.export_dir +
                       "' writes; name a file outside the export folder, or another name");
    }
  }
  const auto map_path = tx.stage(c.out);

  const PointSet master = read_point_file(c.master);
  // The smoothness is a change per recorded step: its rate is the recording's own, unless
  // --rate gave it (options_from: a file without a t column, or to override it).
  if (c.rate_flag->count() == 0 && master.extra_column("t") >= 0) {
    // A t column that runs backwards, or stands still, gives no rate (it was 1000 Hz, silently).
    if (const Eigen::Index row = first_decreasing_time(master); row >= 0) {
      const int t = master.extra_column("t");
      throw InputError("'" + c.master + "': its t column decreases at sample " +
                       std::to_string(row + 1) + " (t = " + format_double(master.extra(row, t)) +
                       " s after " + format_double(master.extra(row - 1, t)) +
                       " s); give the samples in the order they were recorded, or the rate "
                       "with --rate");
    }
    const double rate = recording_rate(master);
    if (!(rate > 0.0) && master.extra.rows() >= 2) {
      throw InputError("'" + c.master + "': its t column gives no sample rate (" +
                       no_rate_reason(master) + "); give t in seconds, or the rate with --rate");
    }
    if (rate > 0.0) {
      if (!(rate >= QualityOptions::kMinSampleRate && rate <= QualityOptions::kMaxSampleRate)) {
        throw InputError("'" + c.master + "': its t column gives a sample rate of " +
                         format_g(rate) + " Hz, outside " +
                         format_g(QualityOptions::kMinSampleRate) + " to " +
                         format_g(QualityOptions::kMaxSampleRate) +
                         "; give t in seconds, or the rate with --rate");
      }
      options.quality.sample_rate = rate;
    }
  }
  const std::string master_name = "master demonstration '" + c.master + "'";
  PointSet slave;
  MapResult m;
  if (!c.slave_boundary.empty()) {
    const TriangleMesh object = read_mesh(c.slave_boundary);
    m = build_map(master.positions, object, options,
                  {master_name, "slave boundary '" + c.slave_boundary + "'"});
  } else {
    slave = read_point_file(c.slave);
    m = build_map(master.positions, slave.positions, options,
                  {master_name, "slave demonstration '" + c.slave + "'"});
  }
  write_map(map_path, m);
  if (exports) write_map_export(*exports, m, master, slave);
  tx.commit();
  if (folder) folder->keep();
  print_summary(c, m);
}

void add_map(CLI::App& app) {
  auto c = std::make_shared<MapCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "map",
      "the whole pipeline: two demonstrations -> filter -> boundaries -> landmark pairs -> "
      "mapping model -> check (refused where it folds) -> MAP.json (read by 'apply', with the "
      "slave boundary for 'apply --clamp')");
  cmd->add_option("--master", c->master,
                  std::string("master (patient) demonstration, ") + kPointFileHelp)
      ->required();
  CLI::Option* slave = cmd->add_option(
      "--slave", c->slave, std::string("slave (object) demonstration, ") + kPointFileHelp);
  CLI::Option* slave_boundary = cmd->add_option(
      "--slave-boundary", c->slave_boundary,
      "the slave workspace as a known closed mesh (an object's CAD model: .ply .off .obj .stl "
      ".gltf .glb) instead of --slave: a 45 s demonstration reaches only part of an object");
  slave->excludes(slave_boundary);
  slave_boundary->excludes(slave);
  CLI::Option_group* slave_group = cmd->add_option_group("slave");
  slave_group->add_options(slave, slave_boundary);
  slave_group->require_option(1);
  cmd->add_option("-o,--out", c->out, "mapping file to write (JSON)")
      ->required()
      ->each(output_extension("-o", ".json", "a JSON mapping file"));
  cmd->add_option(
         "--preset", c->preset,
         "recommended (the default, and the better choice: filter " +
             filter_spec(map_options(MapPreset::Recommended).filter) +
             ", convex boundaries, fibonacci landmarks N=100 from the deepest interior points, "
             "the fold-free radial model; docs/mapping.md, 'Mapping models', has the "
             "measurements) or paper (the paper's choices: filter downsample=" +
             std::to_string(kPaperDownsample) +
             " (eq. 8), slices, paper-rays d=10 from the vertex medians, the thin plate spline "
             "with the paper kernel, lambda 0; it folds, so add --allow-folds). Every other "
             "flag overrides the preset, wherever it stands on the command line")
      ->check(CLI::IsMember({"paper", "recommended"}));
  c->boundary_flag =
      cmd->add_option("--boundary", c->boundary,
                      "boundary method for both demonstrations: slices, convex, alpha-shape, "
                      "alpha-wrap (its default parameters, as 'workspan boundary')")
          ->check(CLI::IsMember({"slices", "convex", "alpha-shape", "alpha-wrap"}));
  c->landmarks_flag =
      cmd->add_option("--landmarks", c->landmarks,
                      "landmark method: paper-rays (d=10), fibonacci (N=100), angle-matched "
                      "(N=100 seeds)")
          ->check(CLI::IsMember({"paper-rays", "fibonacci", "angle-matched"}));
  c->kernel_flag = cmd->add_option("--kernel", c->kernel,
                                   "paper: U = r^2 ln r^2 (eq. 3); biharmonic: U = r (the 3D "
                                   "minimiser of eq. 1); wendland: compact support --support")
                       ->check(CLI::IsMember({"paper", "biharmonic", "wendland"}));
  c->lambda_flag =
      cmd->add_option("--lambda", c->lambda, "smoothing >= 0 (0 interpolates the landmarks)");
  c->support_flag = cmd->add_option("--support", c->support, "wendland support radius, metres");
  c->filter_flag = cmd->add_option(
      "--filter", c->filter,
      "filter steps for both demonstrations, ';'-separated, run in the order sor, ror, voxel, "
      "downsample: sor[=K,STD], ror[=RADIUS,MIN], voxel[=LEAF], downsample=M, or none "
      "(quote it: --filter 'ror;downsample=5000')");
  c->count_flag = cmd->add_option("--count", c->count,
                                  "landmark directions for fibonacci (seed directions for "
                                  "angle-matched; 5 to 20000); the presets use 100. A seed "
                                  "pairs only where both boundaries have a vertex within 15 "
                                  "degrees of it (on convex boundaries about 1 in 10), and each "
                                  "count seeds other directions, so a few seeds give few "
                                  "pairs, not always more for a larger count");
  c->model_flag =
      cmd->add_option("--model", c->model,
                      "mapping model: radial (fold-free star-shaped map about the ray origins; "
                      "the recommended preset's), flow (fold-free composition of small spline "
                      "steps, for boundaries that are not star-shaped), tps (the paper's "
                      "spline, which can fold)")
          ->check(CLI::IsMember({"tps", "radial", "flow"}));
  c->centre_flag =
      cmd->add_option("--centre", c->centre,
                      "origin of the landmark rays on both boundaries: deepest (the centre of the "
                      "largest inscribed ball; recommended), median (the paper's), centroid")
          ->check(CLI::IsMember({"median", "centroid", "deepest"}));
  c->master_sharpness_flag = cmd->add_option(
      "--master-sharpness", c->master_sharpness,
      "radial model: sharpness of the master hull's outward rounding, 1 to 1e4 (default 60); "
      "sharper sends the master boundary closer onto the slave boundary and is less smooth");
  c->slave_sharpness_flag = cmd->add_option(
      "--slave-sharpness", c->slave_sharpness,
      "radial model: sharpness of the slave hull's inward rounding, 1 to 1e4 (default 200)");
  c->rate_flag = cmd->add_option(
      "--rate", c->rate,
      "the master recording's sample rate, Hz, 0.01 to 1e6, for the smoothness per second "
      "and its goal (default: from its t column; without one, 1000)");
  c->smoothness_goal_flag = cmd->add_option(
      "--smoothness-goal", c->smoothness_goal,
      "radial model: soften both roundings (sharpness x 0.8, then x 0.65) while the Jacobian's "
      "p99.9 relative change along the master recording, per second, exceeds this (default 100: "
      "0.1 per sample at 1 kHz; 0 keeps the roundings; an explicit sharpness sets 0 unless this "
      "is given too)");
  c->margin_flag = cmd->add_option("--margin", c->margin,
                                   "radial model: the master boundary goes this fraction of the "
                                   "slave radius inside the slave boundary, 0 to 0.05 (0.003)");
  c->end_slope_flag = cmd->add_option(
      "--end-slope", c->end_slope,
      "radial model: dR/dr on the rounded master boundary over R / r there, 0.05 to 1 (default "
      "0.5); lower presses the samples near the master boundary onto the slave boundary, 1 "
      "stretches the normal as much as the tangents there (mapping files of version 3)");
  cmd->add_flag("--allow-folds", c->allow_folds,
                "write the mapping even where it folds (det dg/dx <= 0 on the master workspace); "
                "without it such a mapping is refused");
  cmd->add_option("--export", c->export_dir,
                  "also write the intermediate results into this folder (created if missing): "
                  "filtered samples (.csv), both boundaries (.ply), landmark pairs and rays (the "
                  "rays also as tubes, landmark_rays_tubes.ply, which every mesh viewer draws), "
                  "the master boundary mapped through g (.ply), report.json");
  cmd->callback([c] { run_map(*c); });
}

const CommandRegistration map_registration{430, &add_map};

}  // namespace
}  // namespace workspan::cli
