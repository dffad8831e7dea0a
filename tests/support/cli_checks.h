// SPDX-License-Identifier: GPL-3.0-or-later
// The command line's contract for a refused command (docs/command-line.md), as Catch checks.
#pragma once

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <string>

#include "support/support.h"

namespace workspan::test {

/// A path in single quotes, for a command line that run_workspan hands to the shell.
inline std::string quoted(const std::filesystem::path& p) {
  return "'" + p.string() + "'";
}

/// Exit `exit_code` (1: bad input, 2: bad usage) with one line on stderr, `workspan: error: ...`
/// or `workspan: usage: ...`, that holds `needle`, is no internal error and names no hidden
/// temporary file.
inline void check_one_line(const RunResult& r, int exit_code = 1, const std::string& needle = "") {
  using Catch::Matchers::Contains;
  using Catch::Matchers::StartsWith;
  CHECK(r.exit_code == exit_code);
  CHECK_THAT(r.err, StartsWith(exit_code == 2 ? "workspan: usage: " : "workspan: error: ") &&
                        Contains(needle));
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK_THAT(r.err, !Contains("internal error") && !Contains(".partial-"));
}

}  // namespace workspan::test
