// SPDX-License-Identifier: GPL-3.0-or-later
// fig5_pipeline: the paper's Figure 5 as meshes, for its three scenarios (section IV) and both
// presets of `workspan map`: the raw demonstrations, the two boundaries, the normalised
// boundaries with the landmark lines (section III-B), the landmark pairs joining each master
// landmark to its slave partner, and g(master boundary); plus a table of the counts, volumes,
// pairs and the check numbers of MapReport.
//
// Demonstrations are simulated as in tab_map (demo/simulate.h, 45 s at 1 kHz; master seed 1,
// slave seed 2). The files of one preset are those of `workspan map --export`
// (write_map_export), plus the normalised meshes and the pair lines, which only the figure
// needs.
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/experiment.h"
#include "common/csv.h"
#include "common/error.h"
#include "common/output.h"
#include "demo/simulate.h"
#include "io/mesh_io.h"
#include "io/points.h"
#include "landmarks/landmarks.h"
#include "landmarks/normalisation.h"
#include "pipeline/export.h"
#include "pipeline/pipeline.h"

namespace workspan::experiments {
namespace {

namespace fs = std::filesystem;
using cli::fixed;
using cli::sci;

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

void run_fig5(const fs::path& out_dir) {
  // Every folder is made before any file is staged; ExportFolder removes the ones it made if
  // the run fails, after the transaction has removed its staged files (declared after them).
  std::vector<std::unique_ptr<ExportFolder>> folders;
  OutputTransaction tx;
  const auto csv_path = tx.stage(out_dir / "fig5.csv");
  const auto md_path = tx.stage(out_dir / "fig5.md");
  std::ostringstream csv, md;
  csv << "scenario,preset,master_samples,slave_samples,master_kept,slave_kept,"
         "master_boundary_vertices,slave_boundary_vertices,master_volume_m3,slave_volume_m3,"
         "mapped_volume_m3,pairs,max_residual_m,condition,bending_energy,boundary_inside,"
         "samples_inside,max_outside_m,folded\n";
  md << "Figure 5 of the paper as files: for each scenario the raw demonstrations, and for each "
        "preset of `workspan map` the two boundaries, the normalised boundaries with the "
        "landmark lines, the landmark pairs and g(master boundary) (folder per scenario and "
        "preset). Demonstrations simulated with `demo::simulate` (45 s at 1 kHz; master seed 1, "
        "slave seed 2). *samples*, *kept*: samples of each demonstration and those left by the "
        "preset's filter (master / slave); *vertices*: of each boundary; *volume*: of the master "
        "boundary, the slave boundary and g(master boundary), litres; *residual*: largest "
        "|g(r_i) - t_i| over the pairs; *inside*: fraction of the master boundary's vertices / of "
        "the kept master samples whose image lies inside the slave boundary; *outside*: the "
        "largest distance of a mapped master sample outside it; *folded*: fraction of the kept "
        "master samples where det(dg/dx) <= 0.\n\n"
     << "| scenario | preset | samples | kept | vertices | volume (l) | pairs | residual (m) | "
        "condition | bending energy | inside | outside (mm) | folded |\n"
     << "|---|---|---|---|---|---|---:|---:|---:|---:|---|---:|---:|\n";
  for (const Scenario& sc : scenarios()) {
    std::fprintf(stderr, "fig5_pipeline: %s\n", sc.label.c_str());
    const fs::path dir = out_dir / sc.folder;
    folders.push_back(std::make_unique<ExportFolder>(dir));
    const PointSet demo_m = demonstration(sc.master, 1);
    const PointSet demo_s = demonstration(sc.slave, 2);
    write_point_file(tx.stage(dir / "master_demonstration.ply"), demo_m);
    write_point_file(tx.stage(dir / "slave_demonstration.ply"), demo_s);
    for (MapPreset preset : {MapPreset::Paper, MapPreset::Recommended}) {
      const std::string name = preset_name(preset);
      const fs::path pdir = dir / name;
      folders.push_back(std::make_unique<ExportFolder>(pdir));
      const MapResult m = build_map(demo_m.positions, demo_s.positions, map_options(preset));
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
      write_ply_lines(tx.stage(pdir / "normalised_landmark_lines.ply"), V, E);
      pair_lines(m.landmarks, V, E);
      write_ply_lines(tx.stage(pdir / "landmark_pairs.ply"), V, E);

      const MapReport& r = m.report;
      const Eigen::Index vm = m.master_boundary.mesh.V.rows(), vs = m.slave_boundary.mesh.V.rows();
      csv << '"' << sc.label << "\"," << name << "," << r.master.samples << "," << r.slave.samples
          << "," << r.master.kept << "," << r.slave.kept << "," << vm << "," << vs << ","
          << format_double(r.master.measures.volume) << ","
          << format_double(r.slave.measures.volume) << "," << format_double(r.mapped_volume) << ","
          << r.pairs << "," << format_double(r.max_residual) << "," << format_double(r.condition)
          << "," << format_double(r.bending_energy) << "," << format_double(r.boundary_inside)
          << "," << format_double(r.samples_inside) << "," << format_double(r.max_outside) << ","
          << format_double(r.folded) << "\n";
      md << "| " << sc.label << " | " << name << " | " << r.master.samples << " / "
         << r.slave.samples << " | " << r.master.kept << " / " << r.slave.kept << " | " << vm
         << " / " << vs << " | " << fixed(1000 * r.master.measures.volume, 3) << " / "
         << fixed(1000 * r.slave.measures.volume, 3) << " / " << fixed(1000 * r.mapped_volume, 3)
         << " | " << r.pairs << " | " << sci(r.max_residual) << " | " << sci(r.condition) << " | "
         << sci(r.bending_energy) << " | " << fixed(100 * r.boundary_inside, 1) << " % / "
         << fixed(100 * r.samples_inside, 1) << " % | " << fixed(1000 * r.max_outside, 1) << " | "
         << fixed(100 * r.folded, 1) << " % |\n";
    }
  }
  md << "\nFiles per scenario folder: `master_demonstration.ply`, `slave_demonstration.ply` (the "
        "raw samples with their time t, Figure 5's first column); per preset folder the export "
        "of `workspan map --export` (`master_boundary.ply`, `slave_boundary.ply`: the second "
        "column; `landmarks.csv`, `landmark_rays.ply`, `mapped_master_boundary.ply`: g(master "
        "boundary), `master_samples.csv`, `slave_samples.csv`, `report.json`) and "
        "`normalised_master_boundary.ply`, `normalised_slave_boundary.ply`, "
        "`normalised_landmark_lines.ply` (each boundary divided by its extent and centred on its "
        "median, with a line from each ray origin to its landmarks: the third column), "
        "`landmark_pairs.ply` (a line from each master landmark to its slave partner: the last "
        "column).\n";
  write_text_file(csv_path, csv.str());
  write_text_file(md_path, md.str());
  tx.commit();
  for (auto& f : folders) f->keep();
}

const cli::ExperimentRegistration registration{
    {"fig5_pipeline",
     "Figure 5: demonstrations, boundaries, normalised boundaries and landmark lines, pairs "
     "and g(master boundary) per scenario and preset",
     &run_fig5}};

}  // namespace
}  // namespace workspan::experiments
