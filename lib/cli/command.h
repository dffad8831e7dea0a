// SPDX-License-Identifier: GPL-3.0-or-later
// How a subcommand joins the `workspan` command line.
//
// Each lib/cli/cmd_*.cpp defines a function that adds its subcommand(s) to the app and
// registers it with a static CommandRegistration; main.cpp adds them in `order`. A command's
// callback does the work and reports bad input by throwing InputError or ComputeError
// (common/error.h); main turns those into exit 1 and CLI11's parse errors into exit 2.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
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
/// (0, max] (or [0, max] with `zero_ok`), and no positive value below `min` (> 0: [min, max],
/// or 0 and [min, max] with `zero_ok`), else InputError (exit 1) names the flag, the value
/// and the range. Catches inf, nan, an explicit 0 where 0 would silently mean "the default",
/// and values so small they mean nothing (a rate of 1e-320 Hz). Text that is no number at all
/// is left to CLI11 (a usage error, exit 2).
std::function<void(const std::string&)> finite_number(const std::string& flag, double max,
                                                      bool zero_ok = false, double min = 0.0);

/// A check for an output flag, for CLI::Option::each: the file name must end in `extension`
/// (".ply", case-insensitive), the only format the command writes there, else InputError (exit 1)
/// names the flag, the file and the format (`boundary -o b.off` would be PLY text in a file that
/// every reader of .off refuses).
std::function<void(const std::string&)> output_extension(const std::string& flag,
                                                         const std::string& extension,
                                                         const std::string& format);

/// Refuse a flag that the command's choice does not use, rather than ignore it: when `option`
/// was given on the command line, InputError (exit 1) "FLAG is only used with USED (got
/// CHOSEN); leave it out" (`--axis is only used with --method slices (got --method convex)`).
void refuse_unused_flag(const CLI::Option* option, const std::string& flag, const std::string& used,
                        const std::string& chosen);

/// Refuse --binary (`binary` true) for an output `out` that is not a .ply file (any case): only
/// PLY has a binary form here, and `convert -o o.csv --binary` wrote text without a word.
void check_binary_output(bool binary, const std::string& out);

/// Create the output folder `dir` named by `flag` (and its parents), or throw InputError
/// naming the flag and the folder: an empty path, a path that is a file, or one that cannot
/// be created (instead of a raw filesystem exception).
void create_output_folder(const std::string& flag, const std::filesystem::path& dir);
/// The same checks without creating anything: for a command that has more to check before
/// it may leave a folder behind.
void check_output_folder(const std::string& flag, const std::filesystem::path& dir);

/// Options shared by the commands' help texts.
inline constexpr const char* kPointFileHelp =
    "point file: .csv (x,y,z columns), .xyz, .ply or .pcd";

}  // namespace workspan::cli
