// SPDX-License-Identifier: GPL-3.0-or-later
// The experiments that `workspan reproduce` runs: one per figure or table of the paper or of
// this project's comparisons. Each lives in experiments/<name>/ and registers itself with a
// static ExperimentRegistration; it writes its tables (experiments/table.h) and PLY meshes
// into the folder it is given (through OutputTransaction, so a failed run leaves nothing
// half-written). The target workspan_experiments is an object library: every object file,
// with its registration, is linked into the workspan executable.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace workspan::experiments {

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

}  // namespace workspan::experiments
