// SPDX-License-Identifier: GPL-3.0-or-later
// workspan_bench_filters [--quick] [--out DIR] [--no-peers]
//
// Times the statistical and radius outlier filters and voxel down-sampling on simulated
// demonstrations (container scenario, 1 % injected outliers) of 45,000 samples (45 s at
// 1 kHz) and 10^6 samples: this project's fast implementation (threaded k-d tree, voxel
// hash), PCL's filters (the reference), and Open3D's (bench/peers/open3d_filters.py through
// /usr/bin/python3) on the same cloud in the same run. Writes filters.csv and filters.md
// (its header: command, date, machine, load, compiler, build type) into DIR. --quick: one
// 5,000-sample cloud, one repeat.
// --defaults: instead, the sweep that chose the filters' defaults (filter_defaults.csv/.md).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_support/args.h"
#include "bench_support/interrupt.h"
#include "bench_support/machine.h"
#include "bench_support/peer.h"
#include "bench_support/report.h"
#include "bench_support/tables.h"
#include "bench_support/timing.h"
#include "common/output.h"
#include "demo/simulate.h"
#include "io/points.h"
#include "preprocess/pipeline.h"

namespace fs = std::filesystem;
using namespace workspan;

namespace {

using bench::fixed;

/// Median wall time of `repeat` runs of f, seconds; `kept` gets the last run's kept count.
template <typename F>
double timed(int repeat, F&& f, Eigen::Index& kept) {
  return bench::time_median([&] { kept = f().report.kept_count; }, repeat);
}

struct Row {
  std::string cloud;
  Eigen::Index samples = 0;
  std::string filter, parameters;
  double fast = NAN, pcl = NAN, open3d = NAN;
  Eigen::Index kept_fast = 0, kept_pcl = 0, kept_open3d = -1;
  std::string note;
};

/// --defaults: how the filters' defaults were chosen. Every scenario of `workspan simulate`
/// (45 s at 1 kHz, 1 % injected outliers, seeds 1 and 2); for each parameter pair the worst
/// case over the demonstrations of outliers removed and inliers kept.
int sweep_defaults(const fs::path& out_dir, bool quick) {
  std::vector<std::pair<std::string, std::uint64_t>> demos;
  for (const char* scenario : {"container", "mug", "pot", "wrist", "shoulder", "hypertonic"})
    for (std::uint64_t seed : {1, 2}) demos.emplace_back(scenario, seed);
  if (quick) demos.resize(2);
  struct Candidate {
    std::string filter, parameters;
    std::function<FilterResult(const Eigen::MatrixX3d&)> run;
    double worst_removed = 1.0, worst_kept = 1.0, worst_clean_removed = 0.0;
  };
  std::vector<Candidate> candidates;
  for (int k : {1, 2, 3, 5, 10, 20, 50})
    for (double std_ratio : {0.5, 1.0, 1.5, 2.0, 3.0})
      candidates.push_back(
          {"statistical", "k=" + std::to_string(k) + " std_ratio=" + fixed(std_ratio, 1),
           [=](const Eigen::MatrixX3d& P) {
             return statistical_outlier_removal(P, {.k = k, .std_ratio = std_ratio});
           }});
  for (double radius : {0.001, 0.0015, 0.002, 0.005, 0.01})
    for (int min : {1, 2, 3, 5, 10})
      candidates.push_back({"radius", "radius=" + fixed(radius, 4) + " min=" + std::to_string(min),
                            [=](const Eigen::MatrixX3d& P) {
                              return radius_outlier_removal(
                                  P, {.radius = radius, .min_neighbours = min});
                            }});
  for (const auto& [scenario, seed] : demos) {
    demo::SimulationOptions so;
    so.scenario = scenario;
    so.seed = seed;
    so.duration = quick ? 5.0 : 45.0;
    so.outliers = 0.01;
    const demo::Demonstration d = demo::simulate(so);
    std::cerr << scenario << " seed " << seed << ": " << d.positions.rows() << " samples\n";
    so.outliers = 0.0;  // the same demonstration without spikes
    const demo::Demonstration clean = demo::simulate(so);
    for (Candidate& c : candidates) {
      const auto [removed, kept] = score_outliers(c.run(d.positions), d.outlier);
      c.worst_removed = std::min(c.worst_removed, removed);
      c.worst_kept = std::min(c.worst_kept, kept);
      const auto [unused, clean_kept] = score_outliers(c.run(clean.positions), clean.outlier);
      (void)unused;
      c.worst_clean_removed = std::max(c.worst_clean_removed, 1.0 - clean_kept);
    }
  }
  OutputTransaction tx;
  const fs::path csv_path = tx.stage(out_dir / "filter_defaults.csv");
  const fs::path md_path = tx.stage(out_dir / "filter_defaults.md");
  std::ostringstream csv, md;  // written below, each write checked
  csv << "filter,parameters,worst_outliers_removed,worst_inliers_kept,meets_issue_5,"
         "worst_removed_without_outliers\n";
  md << "# Filter defaults: outliers removed and inliers kept, worst case\n\n"
     << "Demonstrations: `workspan simulate --scenario S --seed N --outliers 0.01` for S in ";
  for (std::size_t i = 0; i < demos.size(); i += 2) md << (i ? ", " : "") << demos[i].first;
  md << " and N in 1, 2 (" << (quick ? "5" : "45") << " s at 1 kHz). Issue 5 asks for >= 95 % of "
     << "outliers removed and >= 98 % of inliers kept. Last column: the worst share a filter "
     << "removes from the same demonstrations simulated without outliers.\n\n"
     << "| filter | parameters | outliers removed (worst) | inliers kept (worst) | meets | "
        "removed without outliers (worst) |\n"
     << "|---|---|---|---|---|---|\n";
  for (const Candidate& c : candidates) {
    const bool meets = c.worst_removed >= 0.95 && c.worst_kept >= 0.98;
    csv << c.filter << "," << c.parameters << "," << fixed(c.worst_removed, 4) << ","
        << fixed(c.worst_kept, 4) << "," << (meets ? "yes" : "no") << ","
        << fixed(c.worst_clean_removed, 4) << "\n";
    md << "| " << c.filter << " | " << c.parameters << " | " << fixed(100 * c.worst_removed, 2)
       << " % | " << fixed(100 * c.worst_kept, 2) << " % | " << (meets ? "yes" : "no") << " | "
       << fixed(100 * c.worst_clean_removed, 2) << " % |\n";
  }
  write_text_file(csv_path, csv.str());
  write_text_file(md_path, md.str());
  tx.commit();
  std::cout << "wrote " << (out_dir / "filter_defaults.md").string() << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false, peers = true, defaults = false;
  fs::path out_dir = "results/bench";
  if (!bench::Args("workspan_bench_filters")
           .flag("--quick", quick)
           .option("--out", "DIR", out_dir)
           .flag("--no-peers", [&] { peers = false; })
           .flag("--defaults", defaults)
           .parse(argc, argv))
    return 2;
  try {
    workspan::bench::make_out_folder(out_dir);  // removed again when a signal stops the run
    if (defaults) return sweep_defaults(out_dir, quick);
    const std::string load_before = bench::load_average();
    const std::string peer_script =
        std::string(WORKSPAN_SOURCE_DIR) + "/bench/peers/open3d_filters.py";
    const bool have_peer = peers && fs::exists(bench::kPython) && fs::exists(peer_script);
    const fs::path scratch =
        fs::temp_directory_path() / ("workspan-bench-filters-" + std::to_string(::getpid()));
    fs::create_directories(scratch);
    const workspan::bench::RemovedWhenDone scratch_removed{scratch};  // also when a write fails

    const StatisticalOptions sor;  // the defaults: what a user gets
    const RadiusOptions ror;
    const VoxelOptions voxel;
    struct Cloud {
      std::string name;
      double duration;
      int repeat;
    };
    std::vector<Cloud> clouds = {{"container 45 s", 45.0, 3}, {"container 1000 s", 1000.0, 1}};
    if (quick) clouds = {{"container 5 s", 5.0, 1}};

    std::vector<Row> rows;
    for (const Cloud& c : clouds) {
      demo::SimulationOptions so;
      so.scenario = "container";
      so.seed = 1;
      so.duration = c.duration;
      so.outliers = 0.01;
      std::cerr << "simulating " << c.name << "...\n";
      const demo::Demonstration d = demo::simulate(so);
      const Eigen::MatrixX3d& P = d.positions;
      std::cerr << c.name << ": " << P.rows() << " samples\n";

      const auto row = [&](const std::string& filter, const std::string& parameters) {
        Row out;
        out.cloud = c.name;
        out.samples = P.rows();
        out.filter = filter;
        out.parameters = parameters;
        return out;
      };
      // The defaults, and the comparison point (k = 20, std_ratio = 2).
      const std::vector<StatisticalOptions> sors = {sor, {.k = 20, .std_ratio = 2.0}};
      std::vector<Row> block;
      for (const StatisticalOptions& so_ : sors) {
        Row s = row("statistical",
                    "k=" + std::to_string(so_.k) + " std_ratio=" + fixed(so_.std_ratio, 1));
        StatisticalOptions pcl_options = so_;
        pcl_options.backend = FilterBackend::Pcl;
        s.fast = timed(
            c.repeat, [&] { return statistical_outlier_removal(P, so_); }, s.kept_fast);
        std::cerr << "  PCL statistical k=" << so_.k << "...\n";
        s.pcl = timed(
            c.repeat, [&] { return statistical_outlier_removal(P, pcl_options); }, s.kept_pcl);
        block.push_back(s);
      }
      Row r = row("radius",
                  "radius=" + fixed(ror.radius, 4) + " min=" + std::to_string(ror.min_neighbours));
      Row v = row("voxel", "leaf=" + fixed(voxel.leaf, 4));
      r.fast = timed(
          c.repeat, [&] { return radius_outlier_removal(P, ror); }, r.kept_fast);
      v.fast = timed(
          c.repeat, [&] { return voxel_downsample(P, voxel); }, v.kept_fast);
      RadiusOptions ror_pcl = ror;
      ror_pcl.backend = FilterBackend::Pcl;
      VoxelOptions voxel_pcl = voxel;
      voxel_pcl.backend = FilterBackend::Pcl;
      std::cerr << "  PCL radius, voxel...\n";
      r.pcl = timed(
          c.repeat, [&] { return radius_outlier_removal(P, ror_pcl); }, r.kept_pcl);
      v.pcl = timed(
          c.repeat, [&] { return voxel_downsample(P, voxel_pcl); }, v.kept_pcl);

      if (have_peer) {
        std::cerr << "  Open3D...\n";
        const fs::path xyz = scratch / "cloud.xyz";
        PointSet ps;
        ps.positions = P;
        write_point_file(xyz, ps);
        std::vector<std::string> command = {bench::kPython, peer_script, "--in", xyz.string()};
        for (const StatisticalOptions& so_ : sors)
          command.insert(command.end(),
                         {"--sor", std::to_string(so_.k) + "," + fixed(so_.std_ratio, 6)});
        command.insert(command.end(), {"--ror-radius", fixed(ror.radius, 9), "--ror-min",
                                       std::to_string(ror.min_neighbours), "--voxel",
                                       fixed(voxel.leaf, 9), "--repeat", std::to_string(c.repeat)});
        bench::PeerOptions po;
        po.stderr_to = bench::PeerOptions::Stderr::Merge;
        po.timeout = 1800.0;
        const bench::PeerResult peer = bench::run_peer(command, po);
        // What the note quotes: the peer's own words, or the runner's when it said nothing.
        const std::string text = peer.out.empty() ? peer.error : peer.out;
        if (!peer.ok()) std::cerr << "  Open3D peer: " << peer.error << "\n";
        try {
          if (!peer.ok()) throw std::runtime_error(peer.error);
          const auto j = nlohmann::json::parse(text.substr(text.find('{')));
          for (std::size_t q = 0; q < block.size(); ++q) {
            block[q].open3d = j["statistical"][q]["seconds"];
            block[q].kept_open3d = j["statistical"][q]["kept"];
          }
          r.open3d = j["radius"]["seconds"];
          r.kept_open3d = j["radius"]["kept"];
          v.open3d = j["voxel"]["seconds"];
          v.kept_open3d = j["voxel"]["kept"];
        } catch (const std::exception& e) {
          for (Row& b : block) b.note = "peer failed: " + text.substr(0, 200);
          r.note = v.note = "peer failed: " + text.substr(0, 200);
        }
      }
      block.push_back(r);
      block.push_back(v);
      rows.insert(rows.end(), block.begin(), block.end());
    }
    fs::remove_all(scratch);

    OutputTransaction tx;
    const fs::path csv_path = tx.stage(out_dir / "filters.csv");
    const fs::path md_path = tx.stage(out_dir / "filters.md");
    std::ostringstream csv, md;  // written below, each write checked
    csv << "cloud,samples,filter,parameters,workspan_s,pcl_s,open3d_s,open3d_over_workspan,"
           "pcl_over_workspan,kept_workspan,kept_pcl,kept_open3d,target,note\n";
    md << "# Filters: workspan (fast) beside PCL and Open3D\n\n";
    bench::write_header(
        md,
        bench::run_header(bench::command_line("workspan_bench_filters", argc, argv), load_before));
    md << "\nClouds: `workspan simulate --scenario container --seed 1 "
       << "--outliers 0.01` at 1 kHz; median of the repeats; times in seconds; each filter run "
       << "alone on the whole cloud with workspan's defaults"
       << (have_peer ? "" : " (Open3D not available in this run)") << ". Target: workspan no "
       << "slower than Open3D (issue 5).\n\n"
       << "| cloud | samples | filter | parameters | workspan s | PCL s | Open3D s | Open3D / "
          "workspan | PCL / workspan | kept (workspan, PCL, Open3D) | target |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const Row& row : rows) {
      const double ratio = row.open3d / row.fast;
      const std::string target =
          std::isnan(row.open3d) ? "no peer" : (row.fast <= row.open3d ? "met" : "missed");
      csv << row.cloud << "," << row.samples << "," << row.filter << "," << row.parameters << ","
          << fixed(row.fast, 4) << "," << fixed(row.pcl, 4) << "," << fixed(row.open3d, 4) << ","
          << fixed(ratio, 2) << "," << fixed(row.pcl / row.fast, 2) << "," << row.kept_fast << ","
          << row.kept_pcl << "," << row.kept_open3d << "," << target << ",\"" << row.note << "\"\n";
      md << "| " << row.cloud << " | " << row.samples << " | " << row.filter << " | "
         << row.parameters << " | " << fixed(row.fast, 3) << " | " << fixed(row.pcl, 3) << " | "
         << fixed(row.open3d, 3) << " | " << fixed(ratio, 2) << " | "
         << fixed(row.pcl / row.fast, 2) << " | " << row.kept_fast << ", " << row.kept_pcl << ", "
         << (row.kept_open3d >= 0 ? std::to_string(row.kept_open3d) : "-") << " | " << target
         << " |\n";
    }
    md << "\nVoxel: Open3D keeps one centroid per voxel, workspan and PCL (UniformSampling) the "
          "sample nearest each voxel centre, so the kept counts agree but the points differ.\n";
    write_text_file(csv_path, csv.str());
    write_text_file(md_path, md.str());
    tx.commit();
    std::cout << "wrote " << (out_dir / "filters.csv").string() << " and "
              << (out_dir / "filters.md").string() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "workspan_bench_filters: " << e.what() << "\n";
    return 1;
  }
}
