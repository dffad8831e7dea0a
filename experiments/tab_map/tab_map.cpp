// SPDX-License-Identifier: GPL-3.0-or-later
// tab_map: the whole pipeline (`workspan map`, pipeline/pipeline.h) with its two presets, and
// single changes to the recommended one, on the paper's three scenarios (section IV).
//
// Demonstrations are simulated (demo/simulate.h, 45 s at 1 kHz; master seed 1, slave seed 2,
// as tab_landmarks) and each scenario has a ground truth (demo::scenario_truth), so a row can
// be scored where the paper could only plot: how well each boundary follows its workspace
// (volume IoU with the truth), and where the mapped master samples land (inside the slave's
// TRUE workspace, the object, is what the robot needs).
#include <chrono>
#include <cstdio>
#include <sstream>

#include "boundary/measures.h"
#include "cli/experiment.h"
#include "common/csv.h"
#include "common/output.h"
#include "demo/simulate.h"
#include "pipeline/pipeline.h"

namespace workspan::cli {
namespace {

struct Scenario {
  std::string label;
  std::string master;
  std::string slave;
  double outliers = 0.0;  ///< fraction of spikes in both demonstrations
};

struct Variant {
  std::string label;
  MapOptions options;
};

Eigen::MatrixX3d demonstration(const std::string& scenario, std::uint64_t seed, double outliers) {
  demo::SimulationOptions o;
  o.scenario = scenario;
  o.seed = seed;
  o.outliers = outliers;
  return demo::simulate(o).positions;
}

/// Fraction of the cells of a grid over `truth` (cell edge: its bounding-box diagonal / 25)
/// whose centre lies inside `truth` and that hold at least one of the points P: how much of
/// the object the mapped master samples reach.
double coverage(const TriangleMesh& truth, const Eigen::MatrixX3d& P) {
  const Eigen::RowVector3d lo = truth.V.colwise().minCoeff(), hi = truth.V.colwise().maxCoeff();
  const double cell = (hi - lo).norm() / 25.0;
  const Eigen::Array3i n = ((hi - lo) / cell).array().ceil().cast<int>().max(1);
  const auto index = [&](int i, int j, int k) { return (std::size_t(k) * n(1) + j) * n(0) + i; };
  Eigen::MatrixX3d centres(n.prod(), 3);
  for (int k = 0; k < n(2); ++k)
    for (int j = 0; j < n(1); ++j)
      for (int i = 0; i < n(0); ++i)
        centres.row(Eigen::Index(index(i, j, k))) =
            lo + cell * Eigen::RowVector3d(i + 0.5, j + 0.5, k + 0.5);
  const std::vector<bool> in = inside(truth, centres);
  std::vector<char> hit(in.size(), 0);
  for (Eigen::Index r = 0; r < P.rows(); ++r) {
    const Eigen::Array3d c = (P.row(r) - lo).array() / cell;
    if ((c < 0).any() || (c >= n.cast<double>()).any()) continue;
    hit[index(int(c(0)), int(c(1)), int(c(2)))] = 1;
  }
  std::size_t total = 0, reached = 0;
  for (std::size_t c = 0; c < in.size(); ++c) {
    total += in[c];
    reached += in[c] && hit[c];
  }
  return total ? double(reached) / double(total) : 0.0;
}

std::vector<Variant> variants() {
  std::vector<Variant> v;
  const auto with = [](MapPreset p, const std::string& label, auto&& set) {
    MapOverrides o;
    set(o);
    return Variant{label, map_options(p, o)};
  };
  v.push_back({"paper", map_options(MapPreset::Paper)});
  v.push_back(with(MapPreset::Paper, "paper, downsample=10000",
                   [](MapOverrides& o) { o.filter = "downsample=10000"; }));
  v.push_back({"recommended", map_options(MapPreset::Recommended)});
  v.push_back(with(MapPreset::Recommended, "recommended, --filter none",
                   [](MapOverrides& o) { o.filter = "none"; }));
  v.push_back(with(MapPreset::Recommended, "recommended, --filter ror (r = 1.5 mm)",
                   [](MapOverrides& o) { o.filter = "ror"; }));
  v.push_back(with(MapPreset::Recommended, "recommended, --boundary alpha-wrap",
                   [](MapOverrides& o) { o.boundary = BoundaryMethod::AlphaWrap; }));
  {
    Variant w = with(MapPreset::Recommended, "recommended, alpha-wrap alpha = diag/5",
                     [](MapOverrides& o) { o.boundary = BoundaryMethod::AlphaWrap; });
    w.options.boundary.wrap_alpha_fraction = 0.2;
    v.push_back(w);
  }
  v.push_back(with(MapPreset::Recommended, "recommended, --boundary slices",
                   [](MapOverrides& o) { o.boundary = BoundaryMethod::Slices; }));
  v.push_back(with(MapPreset::Recommended, "recommended, --landmarks paper-rays",
                   [](MapOverrides& o) { o.landmarks = LandmarkMethod::PaperRays; }));
  v.push_back(with(MapPreset::Recommended, "recommended, --kernel paper",
                   [](MapOverrides& o) { o.kernel = Kernel::Paper; }));
  return v;
}

void run_tab_map(const std::filesystem::path& out_dir) {
  const std::vector<Scenario> scenarios = {{"1: container -> mug", "container", "mug"},
                                           {"2: wrist -> pot", "wrist", "pot"},
                                           {"3: shoulder -> pot", "shoulder", "pot"},
                                           {"C: hypertonic -> pot", "hypertonic", "pot"},
                                           {"1 + 1 % spikes", "container", "mug", 0.01}};
  OutputTransaction tx;
  const auto csv_path = tx.stage(out_dir / "tab_map.csv");
  const auto md_path = tx.stage(out_dir / "tab_map.md");
  std::ostringstream csv, md;
  csv << "scenario,variant,master_kept,slave_kept,master_iou,slave_iou,pairs,condition,"
         "bending_energy,boundary_inside,samples_inside,max_outside_m,folded,samples_inside_truth,"
         "mapped_volume_ratio,seconds\n";
  md << "`workspan map` (pipeline/pipeline.h) on the paper's three scenarios, the C-shaped "
        "workspace of Figure 1 (hypertonic arm) and scenario 1 with 1 % spikes of 1-5 cm in both "
        "demonstrations. Demonstrations simulated with `demo::simulate` (45 s at 1 kHz; master "
        "seed 1, slave seed 2); truths from `demo::scenario_truth`. Each row is a preset or the "
        "recommended preset with one change. *kept*: samples left by the filter (master / "
        "slave); *IoU*: volume IoU of each boundary with its truth (master / slave); *inside*: "
        "fraction of the master boundary's vertices / of the master samples whose image lies "
        "inside the computed slave boundary; *outside*: the largest distance of a mapped master "
        "sample outside that boundary (what `apply --clamp` moves it by); *folded*: fraction of "
        "the master samples where det(dg/dx) <= 0 (g not locally invertible); *in object*: "
        "fraction of the master samples whose "
        "image lies inside the slave TRUTH (the object); *volume*: volume of g(master boundary) "
        "over the slave truth's; *reach*: fraction of the cells (edge: the truth's bounding-box "
        "diagonal / 25) inside the slave truth that a mapped master sample lands in, and in "
        "brackets the same for the slave demonstration itself; time: the whole build_map, wall "
        "clock on the 2-core build machine.\n\n"
     << "| scenario | variant | kept | IoU | pairs | condition | bending energy | inside | outside "
        "(mm) | folded | in object | volume | reach | time (s) |\n"
     << "|---|---|---|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|\n";
  const std::vector<Variant> rows = variants();
  for (const Scenario& sc : scenarios) {
    std::fprintf(stderr, "tab_map: %s\n", sc.label.c_str());
    const Eigen::MatrixX3d demo_m = demonstration(sc.master, 1, sc.outliers);
    const Eigen::MatrixX3d demo_s = demonstration(sc.slave, 2, sc.outliers);
    const TriangleMesh truth_m = demo::scenario_truth(sc.master);
    const TriangleMesh truth_s = demo::scenario_truth(sc.slave);
    const double truth_s_volume = volume(truth_s);
    for (const Variant& v : rows) {
      const MapResult m = build_map(demo_m, demo_s, v.options);
      const MapReport& r = m.report;
      const double iou_m = volume_iou(m.master_boundary.mesh, truth_m);
      const double iou_s = volume_iou(m.slave_boundary.mesh, truth_s);
      const double in_truth = fraction_inside(truth_s, m.spline.evaluate(m.master_samples));
      const double vol_ratio = r.mapped_volume / truth_s_volume;
      const double reach = coverage(truth_s, m.spline.evaluate(m.master_samples));
      const double reach_demo = coverage(truth_s, demo_s);
      csv << '"' << sc.label << "\",\"" << v.label << "\"," << r.master.kept << "," << r.slave.kept
          << "," << format_double(iou_m) << "," << format_double(iou_s) << "," << r.pairs << ","
          << format_double(r.condition) << "," << format_double(r.bending_energy) << ","
          << format_double(r.boundary_inside) << "," << format_double(r.samples_inside) << ","
          << format_double(r.max_outside) << "," << format_double(r.folded) << ","
          << format_double(in_truth) << "," << format_double(vol_ratio) << ","
          << format_double(r.total_seconds) << "\n";
      md << "| " << sc.label << " | " << v.label << " | " << r.master.kept << " / " << r.slave.kept
         << " | " << fixed(iou_m, 3) << " / " << fixed(iou_s, 3) << " | " << r.pairs << " | "
         << sci(r.condition) << " | " << sci(r.bending_energy) << " | "
         << fixed(100 * r.boundary_inside, 1) << " % / " << fixed(100 * r.samples_inside, 1)
         << " % | " << fixed(1000 * r.max_outside, 1) << " | " << fixed(100 * r.folded, 1)
         << " % | " << fixed(100 * in_truth, 1) << " % | " << fixed(vol_ratio, 3) << " | "
         << fixed(100 * reach, 1) << " % (" << fixed(100 * reach_demo, 1) << " %) | "
         << fixed(r.total_seconds, 2) << " |\n";
    }
  }
  write_text_file(csv_path, csv.str());
  write_text_file(md_path, md.str());
  tx.commit();
}

const ExperimentRegistration registration{
    {"tab_map", "the whole pipeline (workspan map): presets and single changes, scored on truths",
     &run_tab_map}};

}  // namespace
}  // namespace workspan::cli
