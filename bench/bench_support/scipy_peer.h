// SPDX-License-Identifier: GPL-3.0-or-later
// The scipy peer (bench/peers/scipy_rbf.py) as the benchmarks run it: its array files and one
// process that runs every task of a job (one import of scipy, before any of workspan's timing).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace workspan::bench {

/// P as raw little-endian float64, row-major, 3 columns: the peer's array files. Throws
/// std::runtime_error naming the file when it cannot be written.
void write_f64(const std::filesystem::path& path, const Eigen::MatrixX3d& P);

struct ScipyPeer {
  bool available = false;  ///< set by the caller (python_can_import("scipy")); run() clears it
  std::string note;        ///< why the peer's numbers are missing, when they are
  nlohmann::json info;     ///< the peer's report: versions, BLAS, "results"
  std::map<std::string, nlohmann::json> results;  ///< by task id
  std::vector<nlohmann::json> tasks;
  std::filesystem::path dir;  ///< where the job, its result and the tasks' files are

  /// Adds a task (kind fit, eval or latency; its files already written) and returns its id.
  std::string add(nlohmann::json task);
  /// Runs every task added, in one peer process (at most `timeout` seconds).
  void run(double timeout = 7200.0);
  std::optional<nlohmann::json> result(const std::string& id) const;
};

}  // namespace workspan::bench
