// SPDX-License-Identifier: GPL-3.0-or-later
// What every preprocessing step returns: the rows it kept and a report of what it removed.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace workspan {

/// What one step did, for the console and for tables.
struct FilterReport {
  std::string step;              ///< "statistical", "radius", "voxel" or "downsample"
  std::string parameters;        ///< the parameters used, e.g. "k=20 std_ratio=2"
  Eigen::Index input_count = 0;  ///< points the step was given
  Eigen::Index kept_count = 0;   ///< points it kept
  std::string note;              ///< anything the user should know (chunking, backend)

  Eigen::Index removed() const { return input_count - kept_count; }
  /// One line: "statistical (k=20 std_ratio=2): removed 450 of 45000 points (1.00 %)".
  std::string summary() const;
};

/// The result of a step: the kept rows, ascending (so time order is preserved), and a report.
struct FilterResult {
  std::vector<Eigen::Index> kept;  ///< indices into the rows of the step's input, ascending
  FilterReport report;
};

/// Which implementation computes a filter. Fast is this project's k-d tree / hash grid code
/// (threaded); Pcl is PCL's own filter, kept as the reference the fast one is checked against.
enum class FilterBackend { Fast, Pcl };

}  // namespace workspan
