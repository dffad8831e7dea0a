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

/// How well a filter did on a demonstration whose outliers are labelled (workspan simulate
/// --outliers writes the labels).
struct OutlierScore {
  double removed = 1.0;  ///< fraction of the labelled outliers removed (1 when there are none)
  double kept = 1.0;     ///< fraction of the other samples kept (1 when there are none)
};

/// Score `result` (run on all rows of the demonstration) against `outlier`, one label a row.
OutlierScore score_outliers(const FilterResult& result, const std::vector<bool>& outlier);

/// Which implementation computes a filter. Fast is this project's k-d tree / hash grid code
/// (threaded); Pcl is PCL's own filter, kept as the reference the fast one is checked against.
enum class FilterBackend { Fast, Pcl };

}  // namespace workspan
