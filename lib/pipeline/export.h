// SPDX-License-Identifier: GPL-3.0-or-later
// The intermediate results of build_map as files in one folder (`workspan map --export DIR`),
// for viewing and for feeding single stages again:
//
//   master_samples.csv, slave_samples.csv    the filtered demonstrations (their columns kept)
//   master_boundary.ply, slave_boundary.ply  the boundaries (closed, outward, exact doubles)
//   landmarks.csv                            the pairs, mx,my,mz,sx,sy,sz
//   landmark_rays.ply                        the rays as a PLY line set (landmark_ray_lines)
//   mapped_master_boundary.ply               g applied to the master boundary: it should
//                                            cover the slave boundary
//   report.json                              map_report_json
//
// All-or-nothing like every output: the files are staged in an OutputTransaction before any
// work and appear when it commits; a folder that ExportFolder created is removed again when
// the command fails.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "common/output.h"
#include "io/points.h"
#include "pipeline/pipeline.h"

namespace workspan {

/// Creates a missing export folder (and its missing parents), and removes what it created,
/// deepest first and only while empty, unless keep() was called: a failed command leaves no
/// folder behind either. Declare it before the OutputTransaction whose files go inside, so
/// that the transaction removes its staged files first.
class ExportFolder {
 public:
  /// Throws InputError when `dir` exists and is not a folder, or cannot be created.
  explicit ExportFolder(const std::filesystem::path& dir);
  ExportFolder(const ExportFolder&) = delete;
  ExportFolder& operator=(const ExportFolder&) = delete;
  ~ExportFolder();

  const std::filesystem::path& path() const { return dir_; }
  void keep() { keep_ = true; }

 private:
  void remove_created();

  std::filesystem::path dir_;
  std::vector<std::filesystem::path> created_;  // outermost first
  bool keep_ = false;
};

/// The staged (temporary) paths of the export files.
struct MapExportPaths {
  std::filesystem::path master_samples, slave_samples;
  std::filesystem::path master_boundary, slave_boundary;
  std::filesystem::path landmarks, rays, rays_tubes, mapped_master_boundary, report;
};

/// Stage every export file of `dir` (which must exist) in `tx`.
MapExportPaths stage_map_export(OutputTransaction& tx, const std::filesystem::path& dir);

/// Write the export files to their staged paths. The filtered samples are written from
/// `master_points` and `slave_points` (the inputs build_map was given, with their extra
/// columns, such as t) at the rows the filter kept.
void write_map_export(const MapExportPaths& paths, const MapResult& result,
                      const PointSet& master_points, const PointSet& slave_points);

}  // namespace workspan
