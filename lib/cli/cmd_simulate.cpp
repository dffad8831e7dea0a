// SPDX-License-Identifier: GPL-3.0-or-later
// workspan simulate: a simulated demonstration (demo/simulate.h) and its ground truth.
#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdlib>
#include <iostream>

#include "cli/command.h"
#include "common/csv.h"
#include "common/error.h"
#include "common/format.h"
#include "common/output.h"
#include "demo/arm.h"
#include "demo/simulate.h"
#include "io/mesh_io.h"
#include "mesh/exact/measures.h"

namespace workspan::cli {
namespace {

struct SimulateCliOptions {
  demo::SimulationOptions sim;
  std::string out;
  std::string truth;
  std::string region;
  double tremor_mm = 0.1;
  double resolution_mm = 0.03;
};

/// An arm's truth is an alpha wrap of sampled postures (demo/truth.cpp): refuse it when it does
/// not hold the arm's own demonstration, rather than write a truth that is wrong. It holds all
/// of it for wrist, shoulder and hypertonic; the healthy arm reaches far beyond the device, whose
/// box its postures are clipped to, and the wrap of those clipped postures holds about half
/// (a known limitation: the truth would need the wrap of the unclipped reach cut by the box).
void require_truth_holds(const TriangleMesh& truth, const demo::Demonstration& d,
                         const std::string& scenario) {
  const auto arms = demo::arm_preset_names();
  if (std::find(arms.begin(), arms.end(), scenario) == arms.end()) return;
  Eigen::MatrixX3d inliers(d.positions.rows(), 3);
  Eigen::Index n = 0;
  for (Eigen::Index i = 0; i < d.positions.rows(); ++i)
    if (!d.outlier[std::size_t(i)]) inliers.row(n++) = d.positions.row(i);
  if (n == 0) return;
  const double inside = fraction_inside(truth, inliers.topRows(n));
  if (inside < 0.99) {
    throw ComputeError("the truth of --scenario " + scenario +
                       " (an alpha wrap of the arm's reach, clipped to the device) holds only " +
                       format_percent(inside) +
                       " of the arm's own demonstration, so it is not a trustworthy truth; "
                       "simulate without --truth (this arm reaches beyond the device)");
  }
}

void run_simulate(SimulateCliOptions o) {
  OutputTransaction tx;  // stage first: a bad output path fails before any work
  const auto out = tx.stage(o.out);
  const auto truth = o.truth.empty() ? std::filesystem::path() : tx.stage(o.truth);
  o.sim.tremor = o.tremor_mm * 1e-3;
  o.sim.resolution = o.resolution_mm * 1e-3;
  if (!o.region.empty()) {
    if (o.sim.scenario != "mesh") {
      throw InputError("--region is for --scenario mesh (got --scenario " + o.sim.scenario + ")");
    }
    o.sim.region = read_mesh(o.region);
    o.sim.region_name = "region mesh '" + o.region + "'";
  }
  const demo::Demonstration d = demo::simulate(o.sim);
  const bool with_outliers = o.sim.outliers > 0.0;
  Eigen::MatrixXd table(d.t.size(), with_outliers ? 5 : 4);
  table.col(0) = d.t;
  table.middleCols(1, 3) = d.positions;
  if (with_outliers) {
    for (Eigen::Index i = 0; i < d.t.size(); ++i) {
      table(i, 4) = d.outlier[static_cast<std::size_t>(i)] ? 1.0 : 0.0;
    }
  }
  std::vector<std::string> columns = {"t", "x", "y", "z"};
  if (with_outliers) columns.emplace_back("outlier");
  write_csv(out, columns, table);
  demo::TruthReport report;
  if (!o.truth.empty()) {
    const TriangleMesh mesh = demo::scenario_truth(o.sim.scenario, o.sim, &report);
    require_truth_holds(mesh, d, o.sim.scenario);
    write_mesh_ply(truth, mesh);
  }
  tx.commit();
  std::size_t spikes = 0;
  for (const bool b : d.outlier) spikes += b;
  std::cout << "simulate: " << d.t.size() << " samples (" << spikes << " outliers) -> " << o.out
            << "\n";
  if (!o.truth.empty()) {
    // The truth's parameters, so that a shipped truth says how it was made.
    std::cout << "simulate: truth " << report.method << ", volume " << report.volume << " m^3";
    if (report.alpha > 0.0) {
      std::cout << ", " << report.joint_samples << " postures, alpha " << report.alpha
                << " m, offset " << report.offset << " m";
    }
    std::cout << " -> " << o.truth << "\n";
  }
}

void add_simulate(CLI::App& app) {
  auto opts = std::make_shared<SimulateCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate", "simulate a demonstration of an object or arm workspace, and its ground truth");
  std::string names;
  for (const auto& n : demo::scenario_names()) names += (names.empty() ? "" : ", ") + n;
  cmd->add_option("--scenario", opts->sim.scenario, "one of " + names + ", mesh (with --region)")
      ->required();
  cmd->add_option("--seed", opts->sim.seed,
                  "random seed, 0 to 18446744073709551615: the same seed gives the same file")
      ->required()
      ->each([](const std::string& text) {
        // CLI11 reads "-1" as the largest seed; say so instead. Text that is no whole number
        // (spaces, 0x10, 1.5) or one past 64 bits is a usage error, as for every number flag
        // (main.cpp: decimal_numbers_only, which runs after this check).
        long long seed = 0;
        const char* end = text.data() + text.size();
        const auto [p, ec] = std::from_chars(text.data(), end, seed);
        if (ec == std::errc() && p == end && seed < 0)
          throw InputError("--seed " + text +
                           " is not a whole number from 0 to 18446744073709551615");
      });
  cmd->add_option("--duration", opts->sim.duration,
                  "seconds (default 45; duration x rate at most 4e6 samples)");
  cmd->add_option("--rate", opts->sim.rate, "samples per second (default 1000)");
  cmd->add_option("--outliers", opts->sim.outliers,
                  "fraction of samples replaced by labelled spikes, 0..0.5 (adds column outlier)");
  cmd->add_option(
         "--dimensions", opts->sim.dimensions,
         "object size in metres: container W,D,H; mug/pot DIAMETER,H; sphere R (at most 1e6 m "
         "across, as a boundary)")
      ->delimiter(',');
  cmd->add_option("--region", opts->region, "closed mesh file: the region of --scenario mesh");
  cmd->add_option("--body-height", opts->sim.body_height, "arm scenarios: height in metres (1.75)");
  cmd->add_option("--tremor", opts->tremor_mm, "tremor amplitude per axis, mm, 0 to 10 (0.1)")
      ->each(finite_number("--tremor", 10.0, true));
  cmd->add_option("--resolution", opts->resolution_mm,
                  "device position resolution, mm: 0 (none) or 1e-6 to 10 (0.03)")
      ->each(finite_number("--resolution", 10.0, true, 1e-6));
  cmd->add_option("-o,--out", opts->out, "demonstration CSV: t,x,y,z[,outlier]")
      ->required()
      ->each(output_extension("-o", ".csv", "CSV"));
  cmd->add_option("--truth", opts->truth, "ground-truth region mesh (.ply)")
      ->each(output_extension("--truth", ".ply", "a PLY mesh"));
  cmd->callback([opts] { run_simulate(*opts); });
}

const CommandRegistration simulate_registration{300, &add_simulate};

}  // namespace
}  // namespace workspan::cli
