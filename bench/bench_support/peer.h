// SPDX-License-Identifier: GPL-3.0-or-later
// The peer runner: a peer process (/usr/bin/python3 with a script of bench/peers/, the
// workspan program, a benchmark's own child) started with posix_spawn from an argument
// vector (no shell, nothing to quote), its standard output read through a pipe, with a
// timeout, and one line saying what went wrong when it cannot start, fails or hangs.
#pragma once

#include <string>
#include <vector>

namespace workspan::bench {

/// Debian's Python, the one the Python peers run with.
inline constexpr const char* kPython = "/usr/bin/python3";

struct PeerOptions {
  /// Where the peer's standard error goes: this process's (Inherit), into the captured
  /// output as `2>&1` would (Merge), or /dev/null (Discard).
  enum class Stderr { Inherit, Merge, Discard };
  Stderr stderr_to = Stderr::Inherit;
  /// Standard output to /dev/null instead of the pipe: nothing is captured (a timed run).
  bool discard_stdout = false;
  /// Seconds the peer may take before it is killed (SIGKILL); 0: no limit.
  double timeout = 0.0;
};

struct PeerResult {
  std::string out;         ///< what the peer wrote to its standard output (and error if merged)
  int status = -1;         ///< exit status; 128 + N when killed by signal N; -1 if never started
  bool timed_out = false;  ///< killed at the timeout
  std::string error;       ///< empty when it ran and exited 0; else what went wrong, one line
  bool ok() const { return error.empty(); }
};

/// Runs argv[0] (a path, not looked up in PATH) with argv[1..] and waits for it.
PeerResult run_peer(const std::vector<std::string>& argv, const PeerOptions& options = {});

/// argv as one line for messages, each argument with a space or quote in single quotes.
std::string command_line(const std::vector<std::string>& argv);

/// Whether kPython can import `module` (its output discarded).
bool python_can_import(const std::string& module);

}  // namespace workspan::bench
