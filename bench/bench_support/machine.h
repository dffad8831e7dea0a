// SPDX-License-Identifier: GPL-3.0-or-later
// What every benchmark's table header says about the run: the machine (CPU model, hardware
// threads, kernel), its load, the date, the compiler and build type. The instruction set and
// LAPACK that workspan chose at run time are in runtime.h (they need workspan_core).
#pragma once

#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace workspan::bench {

/// The CPU's "model name" from /proc/cpuinfo, or "unknown CPU".
std::string cpu_model();

/// std::thread::hardware_concurrency().
unsigned hardware_threads();

/// The kernel, "Linux 6.1.0-13-amd64" (uname's system name and release).
std::string kernel();

/// "CPU model, N hardware threads, kernel".
std::string machine();

/// The 1, 5 and 15 minute load averages, "0.52 0.61 0.70", or "unknown".
std::string load_average();

/// The current time, "2026-12-15 16:20 UTC".
std::string utc_now();

/// The compiler and build type of the benchmarks ("GNU 12.2.0", "Release").
std::string compiler();
std::string build_type();

/// The run's command, "PROGRAM ARG ...": `program`, then argv[1..] as given, one space apart.
std::string command_line(const std::string& program, int argc, const char* const* argv);

/// A header of "- key: value" lines, the first lines of every benchmark's Markdown table
/// (spline.md, replay.md, cli.md, boundary.md, filters.md).
using Header = std::vector<std::pair<std::string, std::string>>;
void write_header(std::ostream& out, const Header& header);

/// The lines a benchmark's header starts with: command, date, machine, the load average when
/// the run started (`load_before`, from load_average()) and now, compiler, build type.
Header run_header(const std::string& command, const std::string& load_before);

}  // namespace workspan::bench
