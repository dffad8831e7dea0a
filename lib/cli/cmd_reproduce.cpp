// SPDX-License-Identifier: GPL-3.0-or-later
// workspan reproduce: run every experiment (experiments/*) and write its tables and meshes.
#include <algorithm>
#include <chrono>
#include <iostream>

#include "cli/command.h"
#include "common/error.h"
#include "experiments/experiment.h"

namespace workspan::cli {

namespace {

using experiments::Experiment;

struct ReproduceOptions {
  std::string out = "results";
  std::vector<std::string> only;
  bool list = false;
};

void run_reproduce(const ReproduceOptions& o) {
  const std::vector<Experiment> all = experiments::registered_experiments();
  if (o.list) {
    for (const Experiment& e : all) std::cout << e.name << "\t" << e.description << "\n";
    return;
  }
  for (const std::string& name : o.only) {
    bool found = false;
    for (const Experiment& e : all) found = found || e.name == name;
    if (!found) {
      throw InputError("no experiment named '" + name +
                       "'; 'workspan reproduce --list' lists them");
    }
  }
  create_output_folder("--out", o.out);
  int ran = 0;
  for (const Experiment& e : all) {
    if (!o.only.empty() && std::find(o.only.begin(), o.only.end(), e.name) == o.only.end())
      continue;
    const auto start = std::chrono::steady_clock::now();
    const std::filesystem::path dir = std::filesystem::path(o.out) / e.name;
    create_output_folder("--out", dir);
    e.run(dir);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::cout << "reproduce: " << e.name << " -> " << dir.string() << " (" << seconds << " s)\n";
    ++ran;
  }
  std::cout << "reproduce: ran " << ran << " experiment" << (ran == 1 ? "" : "s") << " into "
            << o.out << "\n";
}

void add_reproduce(CLI::App& app) {
  auto opts = std::make_shared<ReproduceOptions>();
  CLI::App* cmd = app.add_subcommand(
      "reproduce", "run the experiments (one per figure or table) and write results/");
  CLI::Option* out = cmd->add_option("--out", opts->out, "output folder")->capture_default_str();
  CLI::Option* only = cmd->add_option("--only", opts->only, "run only these experiments");
  // --list runs nothing: an --out or --only beside it was ignored.
  cmd->add_flag("--list", opts->list, "list the experiments and stop")
      ->excludes(out)
      ->excludes(only);
  cmd->callback([opts] { run_reproduce(*opts); });
}

const CommandRegistration reproduce_registration{800, &add_reproduce};

}  // namespace
}  // namespace workspan::cli
