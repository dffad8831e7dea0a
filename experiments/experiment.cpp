// SPDX-License-Identifier: GPL-3.0-or-later
#include "experiments/experiment.h"

#include <algorithm>

namespace workspan::experiments {

namespace {
std::vector<Experiment>& experiment_registry() {
  static std::vector<Experiment> experiments;
  return experiments;
}
}  // namespace

ExperimentRegistration::ExperimentRegistration(Experiment e) {
  experiment_registry().push_back(std::move(e));
}

std::vector<Experiment> registered_experiments() {
  auto sorted = experiment_registry();
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  return sorted;
}

}  // namespace workspan::experiments
