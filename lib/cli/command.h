// SPDX-License-Identifier: GPL-3.0-or-later
// How a subcommand joins the `workspan` command line.
//
// Each lib/cli/cmd_*.cpp defines a function that adds its subcommand(s) to the app and
// registers it with a static CommandRegistration; main.cpp adds them in `order`. A command's
// callback does the work and reports bad input by throwing InputError or ComputeError
// (common/error.h); main turns those into exit 1 and CLI11's parse errors into exit 2.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace workspan::cli {

using CommandSetup = void (*)(CLI::App& app);

struct CommandRegistration {
  CommandRegistration(int order, CommandSetup setup);
};

/// The registered commands, sorted by order.
std::vector<CommandSetup> registered_commands();

/// A check for a number flag, for CLI::Option::each: the value must be a finite number in
/// (0, max] (or [0, max] with `zero_ok`), else InputError (exit 1) names the flag, the value
/// and the range. Catches inf, nan and an explicit 0 where 0 would silently mean "the
/// default". Text that is no number at all is left to CLI11 (a usage error, exit 2).
std::function<void(const std::string&)> finite_number(const std::string& flag, double max,
                                                      bool zero_ok = false);

/// Options shared by the commands' help texts.
inline constexpr const char* kPointFileHelp =
    "point file: .csv (x,y,z columns), .xyz, .ply or .pcd";

}  // namespace workspan::cli
