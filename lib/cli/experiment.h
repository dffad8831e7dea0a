// SPDX-License-Identifier: GPL-3.0-or-later
// The experiments that `workspan reproduce` runs: one per figure or table of the paper or of
// this project's comparisons. Each lives in experiments/<name>/ and registers itself with a
// static ExperimentRegistration; it writes its CSV/Markdown tables and PLY meshes into the
// folder it is given (through OutputTransaction, so a failed run leaves nothing half-written).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace workspan::cli {

struct Experiment {
  std::string name;         ///< folder name under experiments/ and under the output folder
  std::string description;  ///< one line for `workspan reproduce --list`
  void (*run)(const std::filesystem::path& out_dir);
};

struct ExperimentRegistration {
  explicit ExperimentRegistration(Experiment e);
};

/// The registered experiments, sorted by name.
std::vector<Experiment> registered_experiments();

/// Table cells: `v` with `digits` decimals ("%.*f"), or in scientific notation ("%.*e").
std::string fixed(double v, int digits);
std::string sci(double v, int digits = 2);

}  // namespace workspan::cli
