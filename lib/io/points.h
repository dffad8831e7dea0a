// SPDX-License-Identifier: GPL-3.0-or-later
// Point files: the demonstrations and clouds every stage reads (docs/file-formats.md, "Point
// files").
//
// The format follows the extension (case-insensitive):
//   .csv  header naming the columns, x,y,z required in any order, '#' comment lines
//         (common/csv.h); every other column is carried as an extra column.
//   .xyz  three numbers a line (x y z), separated by blanks; '#' comment lines.
//   .ply  the vertex element's x,y,z (any scalar type, usually float or double), in ascii,
//         binary_little_endian or binary_big_endian, version 1.0; other scalar vertex
//         properties are carried as extra columns, other elements (faces, edges) are read and
//         checked but not kept. An ascii value must be one its property's type holds (an
//         integer type a whole number in range, in digits; float finite within a float's
//         range; double finite) and is kept as written; nothing but blanks may follow the last
//         element (ascii), no byte (binary). The same parser reads PLY meshes (read_ply_soup,
//         io/mesh_check.h).
//   .pcd  PCL's format (ascii, binary or binary_compressed, its LZF decoded here), read by
//         workspan's own parser to the values PCL's reader read (no PCL); the fields x,y,z are
//         required, every value of the other fields is carried as an extra column (name_0,
//         name_1, ... for a field of COUNT > 1; padding "_" dropped).
// Every value must be finite (NaN or Inf is an error naming the point). Parse errors name the
// file and the line and column (text formats) or the byte offset and vertex (binary ones).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace workspan {

/// A point cloud with optional per-point columns (such as `t` or `outlier`).
struct PointSet {
  Eigen::MatrixX3d positions;            ///< #P by 3 positions (metres)
  std::vector<std::string> extra_names;  ///< names of the extra columns, in file order
  Eigen::MatrixXd extra;                 ///< #P by extra_names.size() values of the extra columns

  /// Index of the extra column `name`, or -1 when there is none.
  int extra_column(const std::string& name) const;
};

/// How write_point_file writes formats that have a choice.
struct PointWriteOptions {
  bool binary_ply = false;  ///< .ply: binary_little_endian instead of ascii (both doubles)
};

/// Read a point file; the format follows the extension (see above). Throws InputError naming
/// the file (and line and column, or byte offset) and the fix.
PointSet read_point_file(const std::filesystem::path& path);

/// The rate of a recording from its `t` column (seconds): 1 / the median of the steps of t
/// between consecutive rows (robust to a dropped sample or a pause), or 0 when there is no t
/// column, fewer than 2 rows, or that median is not a finite step > 0 (t not increasing).
double recording_rate(const PointSet& points);

/// The first row (from 0) whose t is smaller than the row before's, or -1 when t never
/// decreases or there is no t column: a recording whose t runs backwards anywhere is not in
/// the order it was recorded, and its rate is no rate of it.
Eigen::Index first_decreasing_time(const PointSet& points);

/// Only the positions of a point file.
/// @return #P by 3 positions (metres)
Eigen::MatrixX3d read_points(const std::filesystem::path& path);

/// Write `points` in the format of the extension. Doubles are written exactly (shortest
/// round-trip text in .csv, .xyz and ascii .ply; float64 in binary .ply and .pcd).
/// .csv writes the column `t` first when there is one (a recording's time leads, as in the
/// t,x,y,z files of a haptic device and of `workspan simulate`), then x,y,z, then the other
/// extra columns; .ply and .pcd write x,y,z then the extra columns; .xyz writes positions
/// only. Writes `path` directly: wrap in an OutputTransaction for all-or-nothing output.
void write_point_file(const std::filesystem::path& path, const PointSet& points,
                      const PointWriteOptions& options = {});

/// The rows `kept` of `points` (positions and extra columns), in the order given.
/// @param[in] kept  indices into the rows of points.positions
PointSet select_points(const PointSet& points, const std::vector<Eigen::Index>& kept);

/// Check the header of a .ply file (points or mesh) as read_point_file does: known types,
/// integer list counts, no element or property declared twice. Throws InputError naming the
/// line.
void check_ply_header(const std::filesystem::path& path);

/// True when the extension names a point format read_point_file knows.
bool is_point_file(const std::filesystem::path& path);

}  // namespace workspan
