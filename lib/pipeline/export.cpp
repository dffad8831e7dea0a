// SPDX-License-Identifier: GPL-3.0-or-later
#include "pipeline/export.h"

#include <fstream>
#include <system_error>

#include "common/csv.h"
#include "common/error.h"
#include "io/mesh_io.h"

namespace workspan {

namespace fs = std::filesystem;

ExportFolder::ExportFolder(const fs::path& dir) : dir_(dir) {
  if (dir.empty()) throw InputError("empty export folder; name the folder to write into");
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) {
      throw InputError("export folder '" + dir.string() +
                       "' is a file; name a folder (it is created when missing)");
    }
    return;
  }
  // Each level made is noted, so that a signal removes it too when empty (common/output.h).
  if (const std::string why = create_folders(dir, created_); !why.empty()) {
    remove_created();
    throw InputError("cannot create export folder " + why);
  }
}

ExportFolder::~ExportFolder() {
  if (!keep_) remove_created();
}

void ExportFolder::remove_created() {
  for (auto it = created_.rbegin(); it != created_.rend(); ++it) {
    std::error_code ignored;
    if (fs::is_empty(*it, ignored)) fs::remove(*it, ignored);
  }
  created_.clear();
}

MapExportPaths stage_map_export(OutputTransaction& tx, const fs::path& dir) {
  MapExportPaths p;
  p.master_samples = tx.stage(dir / "master_samples.csv");
  p.slave_samples = tx.stage(dir / "slave_samples.csv");
  p.master_boundary = tx.stage(dir / "master_boundary.ply");
  p.slave_boundary = tx.stage(dir / "slave_boundary.ply");
  p.landmarks = tx.stage(dir / "landmarks.csv");
  p.rays = tx.stage(dir / "landmark_rays.ply");
  p.rays_tubes = tx.stage(tubes_path(dir / "landmark_rays.ply"));
  p.mapped_master_boundary = tx.stage(dir / "mapped_master_boundary.ply");
  p.report = tx.stage(dir / "report.json");
  return p;
}

void write_map_export(const MapExportPaths& paths, const MapResult& m,
                      const PointSet& master_points, const PointSet& slave_points) {
  write_point_file(paths.master_samples, select_points(master_points, m.master_kept));
  if (m.report.slave_boundary_given) {
    // No slave demonstration: the header alone (docs/mapping.md), which write_point_file
    // refuses (an empty point file is an error everywhere else).
    write_csv_points(paths.slave_samples, Eigen::MatrixX3d(0, 3));
  } else {
    write_point_file(paths.slave_samples, select_points(slave_points, m.slave_kept));
  }
  write_mesh_ply(paths.master_boundary, m.master_boundary.mesh);
  write_mesh_ply(paths.slave_boundary, m.slave_boundary.mesh);
  Eigen::MatrixXd table(m.landmarks.master.rows(), 6);
  table << m.landmarks.master, m.landmarks.slave;
  write_csv(paths.landmarks, {"mx", "my", "mz", "sx", "sy", "sz"}, table);
  Eigen::MatrixX3d V;
  Eigen::MatrixX2i E;
  landmark_ray_lines(m.landmarks, V, E);
  write_line_set(paths.rays, paths.rays_tubes, V, E);
  write_mesh_ply(paths.mapped_master_boundary, m.mapped_master_boundary);
  std::ofstream report(paths.report, std::ios::binary);
  report << map_report_json(m);
  report.flush();
  if (!report) throw InputError("cannot write the report '" + paths.report.string() + "'");
}

}  // namespace workspan
