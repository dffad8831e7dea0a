// SPDX-License-Identifier: GPL-3.0-or-later
// fig5_pipeline: the paper's Figure 5 as meshes, for its three scenarios (section IV) and every
// mapping model of `workspan map` side by side: the paper preset (its thin plate spline) and the
// recommended preset with each model (radial, its default; flow; tps). Per scenario the raw
// demonstrations; per variant the two boundaries, the normalised boundaries with the landmark
// lines (section III-B), the landmark pairs joining each master landmark to its slave partner,
// and g(master boundary), the image of the master workspace under that model; plus a table of
// the counts, volumes, pairs and the check numbers of MapReport.
//
// Demonstrations are simulated as in tab_map (demo/simulate.h; master seed 1, slave seed 2).
// The files of one variant are those of `workspan map --export` (write_map_export), plus the
// normalised meshes and the pair lines, which only the figure needs. Every variant keeps its
// map when it folds (allow_folds): the paper's spline folds, and the table measures it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/format.h"
#include "common/output.h"
#include "demo/simulate.h"
#include "experiments/experiment.h"
#include "experiments/figure_variants.h"
#include "experiments/table.h"
#include "io/mesh_io.h"
#include "io/points.h"
#include "landmarks/landmarks.h"
#include "landmarks/normalisation.h"
#include "pipeline/export.h"
#include "pipeline/pipeline.h"

namespace workspan::experiments {
namespace {

namespace fs = std::filesystem;
struct Scenario {
  std::string label;   ///< for the table
  std::string folder;  ///< under the output folder
  std::string master;  ///< demo scenario of the patient (master) side
  std::string slave;   ///< demo scenario of the object (slave) side
};

const std::vector<Scenario>& scenarios() {
  static const std::vector<Scenario> s = {
      {"1: container -> mug", "1_container_to_mug", "container", "mug"},
      {"2: wrist -> pot", "2_wrist_to_pot", "wrist", "pot"},
      {"3: shoulder -> pot", "3_shoulder_to_pot", "shoulder", "pot"}};
  return s;
}

/// "-" for a value a model does not have (a condition number without a linear system).
std::string sci_or_dash(double v) {
  return std::isfinite(v) ? format_sci(v) : "–";
}

constexpr std::uint64_t kMasterSeed = 1;
constexpr std::uint64_t kSlaveSeed = 2;

/// A simulated demonstration with its time column, as a recording would be.
PointSet demonstration(const std::string& scenario, std::uint64_t seed) {
  demo::SimulationOptions o;
  o.scenario = scenario;
  o.seed = seed;
  const demo::Demonstration d = demo::simulate(o);
  PointSet p;
  p.positions = d.positions;
  p.extra_names = {"t"};
  p.extra = d.t;
  return p;
}

/// The pairs in the normalised frames of their boundaries (section III-B): what the rays were
/// cast in, so landmark_ray_lines draws the lines of Figure 5's third column.
LandmarkPairs normalised_pairs(const LandmarkPairs& pairs) {
  const Normalisation& nm = pairs.report.master.normalisation;
  const Normalisation& ns = pairs.report.slave.normalisation;
  LandmarkPairs n = pairs;
  n.master = to_normalised(nm, pairs.master);
  n.slave = to_normalised(ns, pairs.slave);
  n.report.master.origin = to_normalised(nm, pairs.report.master.origin.transpose()).row(0);
  n.report.slave.origin = to_normalised(ns, pairs.report.slave.origin.transpose()).row(0);
  return n;
}

/// One segment from each master landmark to its slave partner (Figure 5's last column).
/// @param[out] V  2 #pairs by 3: the master landmarks, then the slave landmarks
/// @param[out] E  #pairs by 2: row i joins V row i and V row #pairs + i
void pair_lines(const LandmarkPairs& pairs, Eigen::MatrixX3d& V, Eigen::MatrixX2i& E) {
  const Eigen::Index n = pairs.master.rows();
  V.resize(2 * n, 3);
  V << pairs.master, pairs.slave;
  E.resize(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) E.row(i) << int(i), int(n + i);
}

/// One sentence per variant, from the table's own rows: on how many scenarios it folds, and on
/// how much of the samples and of the grid.
std::string fold_summary(
    const std::vector<std::pair<std::string, std::vector<MapQuality>>>& by_variant) {
  std::string s = "Folds, from the rows below:";
  for (std::size_t v = 0; v < by_variant.size(); ++v) {
    const auto& [name, qs] = by_variant[v];
    int folding = 0;
    double most_samples = 0.0, most_grid = 0.0;
    for (const MapQuality& q : qs) {
      folding += folds(q);
      most_samples = std::max(most_samples, q.samples.fraction);
      most_grid = std::max(most_grid, q.grid.fraction);
    }
    s += std::string(v ? ";" : "") + " `" + name + "` folds on " + std::to_string(folding) +
         " of the " + std::to_string(qs.size()) + " scenarios";
    if (folding > 0) {
      s += " (on up to " + percent(most_samples) + " of the samples and " + percent(most_grid) +
           " of the grid)";
    }
  }
  return s +
         ". The radial model cannot fold by construction and the flow checks every step "
         "for it; a spline fitted through the pairs is not constrained.";
}

void run_fig5(const fs::path& out_dir) {
  // Every folder is made before any file is staged; ExportFolder removes the ones it made if
  // the run fails, after the transaction has removed its staged files (declared after them).
  std::vector<std::unique_ptr<ExportFolder>> folders;
  OutputTransaction tx;
  const auto csv_path = tx.stage(out_dir / "fig5.csv");
  const auto md_path = tx.stage(out_dir / "fig5.md");
  Table table{{{"scenario", "scenario", false, true},
               {"variant", ""},
               {"preset", "preset"},
               {"model", "model"},
               {"master_samples", ""},
               {"slave_samples", ""},
               {"master_kept", ""},
               {"slave_kept", ""},
               {"", "kept"},
               {"master_boundary_vertices", ""},
               {"slave_boundary_vertices", ""},
               {"", "vertices"},
               {"master_volume_m3", ""},
               {"slave_volume_m3", ""},
               {"mapped_volume_m3", ""},
               {"", "volume (l)"},
               {"pairs", "pairs", true},
               {"flow_steps", ""},
               {"max_residual_m", "residual (m)", true},
               {"condition", "condition", true},
               {"bending_energy", "bending energy", true},
               {"boundary_inside", ""},
               {"samples_inside", ""},
               {"", "inside"},
               {"max_outside_m", "outside (mm)", true},
               {"folded", ""},
               {"folded_grid", ""},
               {"volume_ratio", "volume ratio", true},
               {"hausdorff_m", "Hausdorff (mm)", true},
               {"fit_seconds", ""},
               {"", "folds samples / grid"}}};
  Eigen::Index samples_m = 0, samples_s = 0;
  std::vector<std::pair<std::string, std::vector<MapQuality>>> folds_by_variant;
  for (const Variant& v : figure_variants()) folds_by_variant.push_back({v.name(), {}});
  for (const Scenario& sc : scenarios()) {
    std::fprintf(stderr, "fig5_pipeline: %s\n", sc.label.c_str());
    const fs::path dir = out_dir / sc.folder;
    folders.push_back(std::make_unique<ExportFolder>(dir));
    const PointSet demo_m = demonstration(sc.master, kMasterSeed);
    const PointSet demo_s = demonstration(sc.slave, kSlaveSeed);
    samples_m = demo_m.positions.rows();
    samples_s = demo_s.positions.rows();
    write_point_file(tx.stage(dir / "master_demonstration.ply"), demo_m);
    write_point_file(tx.stage(dir / "slave_demonstration.ply"), demo_s);
    for (const Variant& variant : figure_variants()) {
      const std::string name = variant.name();
      const fs::path pdir = dir / name;
      folders.push_back(std::make_unique<ExportFolder>(pdir));
      const MapResult m = build_map(demo_m.positions, demo_s.positions, variant.options());
      write_map_export(stage_map_export(tx, pdir), m, demo_m, demo_s);

      const LandmarkReport& lr = m.landmarks.report;
      write_mesh_ply(tx.stage(pdir / "normalised_master_boundary.ply"),
                     {to_normalised(lr.master.normalisation, m.master_boundary.mesh.V),
                      m.master_boundary.mesh.F});
      write_mesh_ply(tx.stage(pdir / "normalised_slave_boundary.ply"),
                     {to_normalised(lr.slave.normalisation, m.slave_boundary.mesh.V),
                      m.slave_boundary.mesh.F});
      Eigen::MatrixX3d V;
      Eigen::MatrixX2i E;
      landmark_ray_lines(normalised_pairs(m.landmarks), V, E);
      stage_line_set(tx, pdir / "normalised_landmark_lines.ply", V, E);
      pair_lines(m.landmarks, V, E);
      stage_line_set(tx, pdir / "landmark_pairs.ply", V, E);

      const MapReport& r = m.report;
      const MapQuality& q = r.quality;
      for (auto& [n, qs] : folds_by_variant)
        if (n == name) qs.push_back(q);
      const std::string preset = preset_name(variant.preset);
      const std::string model = map_model_name(variant.model);
      const Eigen::Index vm = m.master_boundary.mesh.V.rows(), vs = m.slave_boundary.mesh.V.rows();
      const std::string litres = format_fixed(1000 * r.master.measures.volume, 3) + " / " +
                                 format_fixed(1000 * r.slave.measures.volume, 3) + " / " +
                                 format_fixed(1000 * r.mapped_volume, 3);
      add_row(table, {sc.label,
                      name,
                      preset,
                      model,
                      r.master.samples,
                      r.slave.samples,
                      r.master.kept,
                      r.slave.kept,
                      std::to_string(r.master.kept) + " / " + std::to_string(r.slave.kept),
                      vm,
                      vs,
                      std::to_string(vm) + " / " + std::to_string(vs),
                      r.master.measures.volume,
                      r.slave.measures.volume,
                      r.mapped_volume,
                      litres,
                      r.pairs,
                      r.flow_steps,
                      Cell(r.max_residual, format_sci(r.max_residual)),
                      Cell(r.condition, sci_or_dash(r.condition)),
                      Cell(r.bending_energy, sci_or_dash(r.bending_energy)),
                      r.boundary_inside,
                      r.samples_inside,
                      format_fixed(100 * r.boundary_inside, 1) + " % / " +
                          format_fixed(100 * r.samples_inside, 1) + " %",
                      Cell(r.max_outside, format_fixed(1000 * r.max_outside, 1)),
                      r.folded,
                      q.grid.fraction,
                      Cell(q.volume_ratio, format_fixed(q.volume_ratio, 3)),
                      Cell(q.hausdorff, format_fixed(1000 * q.hausdorff, 1)),
                      r.fit_seconds,
                      percent(r.folded) + " / " + percent(q.grid.fraction)});
    }
  }
  std::ostringstream md;
  md << "Figure 5 of the paper as files: for each scenario the raw demonstrations, and for the "
        "paper preset of `workspan map` (its thin plate spline) and the recommended preset with "
        "each mapping model (`radial`, its default; `flow`; `tps`) the two boundaries, the "
        "normalised boundaries with the landmark lines, the landmark pairs and g(master "
        "boundary), the image of the master workspace under that model (one folder per scenario "
        "and variant, named `<preset>_<model>`). Demonstrations simulated with `demo::simulate` "
        "("
     << samples_m << " master and " << samples_s << " slave samples; master seed " << kMasterSeed
     << ", slave seed " << kSlaveSeed
     << "). Every map is kept even where it folds (`allow_folds`; `workspan map` refuses a "
        "folding map without `--allow-folds`). *kept*: samples left by the preset's filter "
        "(master / slave); *vertices*: of each boundary; *volume*: of the master boundary, the "
        "slave boundary and g(master boundary), litres; *residual*: largest |g(r_i) - t_i| over "
        "the pairs; *condition*, *bending energy*: of the spline's linear system and of the "
        "spline (only the tps model solves one); *inside*: fraction of the master boundary's "
        "vertices / of the kept master samples whose image lies inside the slave boundary; "
        "*outside*: the largest distance of a mapped master sample outside it; *volume ratio*: "
        "vol(g(master boundary)) / vol(slave boundary); *Hausdorff*: symmetric distance between "
        "the surfaces g(master boundary) and slave boundary; *folds*: fraction of the kept "
        "master samples / of the points of a grid inside the master boundary where "
        "det(dg/dx) <= 0 (g is not locally invertible there). "
     << fold_summary(folds_by_variant) << "\n\n"
     << markdown_text(table);
  md << "\nFiles per scenario folder: `master_demonstration.ply`, `slave_demonstration.ply` (the "
        "raw samples with their time t, Figure 5's first column); per variant folder "
        "(`paper_tps`, `recommended_radial`, `recommended_flow`, `recommended_tps`) the export "
        "of `workspan map --export` (`master_boundary.ply`, `slave_boundary.ply`: the second "
        "column; `landmarks.csv`, `landmark_rays.ply`, `mapped_master_boundary.ply`: g(master "
        "boundary) under that variant's model, `master_samples.csv`, `slave_samples.csv`, "
        "`report.json`) and `normalised_master_boundary.ply`, `normalised_slave_boundary.ply`, "
        "`normalised_landmark_lines.ply` (each boundary divided by its extent and centred on the "
        "preset's ray origin, "
     << centre_method_name(map_options(MapPreset::Paper).landmarks.centre) << " for the paper and "
     << centre_method_name(map_options(MapPreset::Recommended).landmarks.centre)
     << " for the recommended preset (`--centre`), with a line from the origin to each landmark: "
        "the third column), "
        "`landmark_pairs.ply` (a line from each master landmark to its slave partner: the last "
        "column).\n";
  write_text_file(csv_path, csv_text(table));
  write_text_file(md_path, md.str());
  tx.commit();
  for (auto& f : folders) f->keep();
}

const ExperimentRegistration registration{
    {"fig5_pipeline",
     "Figure 5: demonstrations, boundaries, normalised boundaries and landmark lines, pairs "
     "and g(master boundary) per scenario, preset and mapping model",
     &run_fig5}};

}  // namespace
}  // namespace workspan::experiments
