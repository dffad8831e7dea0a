// SPDX-License-Identifier: GPL-3.0-or-later
// workspan filter: clean a demonstration (outlier removal, down-sampling), carrying its columns.
//
// Steps run in a fixed order whatever the order of the flags: --sor, --ror (outliers are
// judged on the full-rate recording), --voxel (even in space), --downsample (eq. 8, last).
// A parameter that is not a number is a usage error (exit 2, from CLI11); a number out of
// range is bad input (exit 1) naming the flag.
#include <cmath>
#include <iostream>

#include "cli/command.h"
#include "common/csv.h"
#include "common/error.h"
#include "common/output.h"
#include "io/points.h"
#include "preprocess/pipeline.h"

namespace workspan::cli {
namespace {

struct FilterCommandOptions {
  std::string in;
  std::string out;
  std::vector<double> sor, ror, voxel;
  long long downsample = 0;
  std::string backend = "fast";
  bool binary = false;
  CLI::Option* sor_flag = nullptr;
  CLI::Option* ror_flag = nullptr;
  CLI::Option* voxel_flag = nullptr;
  CLI::Option* downsample_flag = nullptr;
};

int whole_number(const char* flag, const char* name, double v, double low, double high = 1e9) {
  if (v != std::floor(v) || v < low || v > high) {
    throw InputError(std::string(flag) + ": " + name + " = " + format_double(v) +
                     " must be a whole number from " + format_double(low) + " to " +
                     format_double(high));
  }
  return static_cast<int>(v);
}

/// The values given to a flag that takes 0..n values; CLI11 records a bare flag as one empty
/// value, which means "use the defaults" here.
std::vector<double> values_of(const CLI::Option* flag, const std::vector<double>& parsed) {
  const auto& raw = flag->results();
  if (raw.size() == 1 && raw[0].empty()) return {};
  return parsed;
}

FilterPipeline pipeline_from(const FilterCommandOptions& o) {
  const FilterBackend backend = o.backend == "pcl" ? FilterBackend::Pcl : FilterBackend::Fast;
  FilterPipeline p;
  const std::vector<double> sor = values_of(o.sor_flag, o.sor);
  const std::vector<double> ror = values_of(o.ror_flag, o.ror);
  const std::vector<double> voxel = values_of(o.voxel_flag, o.voxel);
  if (o.sor_flag->count() > 0) {
    StatisticalOptions s;
    s.backend = backend;
    if (sor.size() == 1) throw InputError("--sor takes K,STD (for example --sor 2,1) or nothing");
    if (sor.size() == 2) {
      s.k = whole_number("--sor", "K", sor[0], 1, kMaxFilterNeighbours);
      if (!std::isfinite(sor[1])) throw InputError("--sor: STD must be a finite number");
      s.std_ratio = sor[1];
    }
    p.statistical = s;
  }
  if (o.ror_flag->count() > 0) {
    RadiusOptions r;
    r.backend = backend;
    if (ror.size() == 1) {
      throw InputError("--ror takes RADIUS,MIN (for example --ror 0.0015,2) or nothing");
    }
    if (ror.size() == 2) {
      if (!(ror[0] > 0) || !std::isfinite(ror[0])) {
        throw InputError("--ror: RADIUS = " + format_double(ror[0]) +
                         " must be a distance > 0 in metres");
      }
      r.radius = ror[0];
      r.min_neighbours = whole_number("--ror", "MIN", ror[1], 1, kMaxFilterNeighbours);
    }
    p.radius = r;
  }
  if (o.voxel_flag->count() > 0) {
    VoxelOptions v;
    v.backend = backend;
    if (!voxel.empty()) {
      if (!(voxel[0] > 0) || !std::isfinite(voxel[0])) {
        throw InputError("--voxel: LEAF = " + format_double(voxel[0]) +
                         " must be a voxel edge > 0 in metres");
      }
      v.leaf = voxel[0];
    }
    p.voxel = v;
  }
  if (o.downsample_flag->count() > 0) {
    if (o.downsample < 1) {
      throw InputError("--downsample: M = " + std::to_string(o.downsample) +
                       " must be at least 1 sample");
    }
    p.downsample = static_cast<Eigen::Index>(o.downsample);
  }
  return p;
}

void run_filter(const FilterCommandOptions& o) {
  check_binary_output(o.binary, o.out);
  const FilterPipeline pipeline = pipeline_from(o);
  if (pipeline.empty()) {
    throw CLI::ValidationError("filter",
                               "no step given; add --sor, --ror, --voxel or --downsample M "
                               "(--sor, --ror and --voxel alone use their defaults)");
  }
  OutputTransaction tx;  // stage first: a bad output path fails before any work
  if (!is_point_file(o.out)) {
    throw InputError("cannot write '" + o.out +
                     "': unknown point file extension; use .csv, .xyz, .ply or .pcd");
  }
  const auto out = tx.stage(o.out);
  const PointSet points = read_point_file(o.in);
  // A step that cannot run on these samples (too few for K, ...) names the file they came from.
  const PipelineResult result = [&] {
    try {
      return run_filters(points.positions, pipeline);
    } catch (const InputError& e) {
      throw InputError("'" + o.in + "': " + e.raw());
    } catch (const ComputeError& e) {
      throw ComputeError("'" + o.in + "': " + e.raw());
    }
  }();
  for (const FilterReport& r : result.reports) std::cout << r.summary() << "\n";

  // With simulated data (a column `outlier`, 1 for an injected spike) say how well it did.
  const int label = points.extra_column("outlier");
  if (label >= 0) {
    std::vector<char> kept(static_cast<std::size_t>(points.positions.rows()), 0);
    for (const Eigen::Index k : result.kept) kept[static_cast<std::size_t>(k)] = 1;
    Eigen::Index outliers = 0, outliers_removed = 0, inliers = 0, inliers_kept = 0;
    for (Eigen::Index i = 0; i < points.positions.rows(); ++i) {
      const bool is_outlier = points.extra(i, label) != 0.0;
      const bool was_kept = kept[static_cast<std::size_t>(i)] != 0;
      outliers += is_outlier;
      outliers_removed += is_outlier && !was_kept;
      inliers += !is_outlier;
      inliers_kept += !is_outlier && was_kept;
    }
    std::cout << "labelled outliers removed: " << outliers_removed << " of " << outliers
              << "; inliers kept: " << inliers_kept << " of " << inliers << "\n";
  }
  if (result.kept.empty()) {
    throw InputError("the filter removed every one of the " +
                     std::to_string(points.positions.rows()) + " points of '" + o.in +
                     "'; nothing written (loosen the filter: a larger --ror RADIUS or --voxel "
                     "LEAF, a smaller --ror MIN)");
  }
  write_point_file(out, select_points(points, result.kept), {.binary_ply = o.binary});
  tx.commit();
  std::cout << "wrote " << result.kept.size() << " of " << points.positions.rows() << " points to "
            << o.out << "\n";
}

void add_filter(CLI::App& app) {
  auto opts = std::make_shared<FilterCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "filter",
      "remove outliers from a demonstration and down-sample it; steps run in the order "
      "--sor, --ror, --voxel, --downsample, and every column (t, outlier, ...) is kept for "
      "the rows that are kept");
  cmd->add_option("--in", opts->in, kPointFileHelp)->required();
  cmd->add_option("-o,--out", opts->out, "output point file (format from the extension)")
      ->required();
  opts->sor_flag =
      cmd->add_option("--sor", opts->sor,
                      "statistical outlier removal K,STD: remove points whose mean distance to "
                      "their K nearest neighbours (1 to 1000) exceeds the mean by STD standard "
                      "deviations (alone: 2,1)")
          ->delimiter(',')
          ->expected(0, 2);
  opts->ror_flag = cmd->add_option("--ror", opts->ror,
                                   "radius outlier removal RADIUS,MIN: remove points with fewer "
                                   "than MIN others (1 to 1000) within RADIUS metres (alone: "
                                   "0.0015,2)")
                       ->delimiter(',')
                       ->expected(0, 2);
  opts->voxel_flag = cmd->add_option("--voxel", opts->voxel,
                                     "keep one sample per voxel of edge LEAF metres, the one "
                                     "nearest the voxel centre (alone: 0.002)")
                         ->expected(0, 1);
  opts->downsample_flag = cmd->add_option(
      "--downsample", opts->downsample,
      "keep M samples evenly spaced in sample index (eq. 8), first and last included");
  cmd->add_option("--backend", opts->backend,
                  "fast (this project's threaded k-d tree and voxel hash, the default) or pcl "
                  "(PCL's filters, the reference)")
      ->check(CLI::IsMember({"fast", "pcl"}));
  cmd->add_flag("--binary", opts->binary, "write .ply as binary_little_endian (default ascii)");
  cmd->callback([opts] { run_filter(*opts); });
}

const CommandRegistration filter_registration{400, &add_filter};

}  // namespace
}  // namespace workspan::cli
