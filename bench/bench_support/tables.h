// SPDX-License-Identifier: GPL-3.0-or-later
// A benchmark's two tables, NAME.csv and NAME.md, written whole or not at all (as workspan's
// outputs are, common/output.h): `workspan bench` took a table cut short by a full disk or the
// file size limit for a finished run.
#pragma once

#include <filesystem>
#include <string>

namespace workspan::bench {

/// Write `csv` to DIR/NAME.csv and `md` to DIR/NAME.md: each to a hidden temporary beside it
/// (.NAME.partial-PID-0.EXT), checked when it is closed, and both renamed into place only when
/// both were written. Returns "" when they were, else what failed and why (the temporaries are
/// removed, and neither table is replaced).
std::string write_tables(const std::filesystem::path& dir, const std::string& name,
                         const std::string& csv, const std::string& md);

/// Removes a folder and what it holds when it goes out of scope: a benchmark's scratch folder,
/// also when a write into it failed (a full disk) or a command it ran did, and when SIGINT,
/// SIGTERM or SIGHUP ends the benchmark (bench_support/interrupt.h).
struct RemovedWhenDone {
  explicit RemovedWhenDone(std::filesystem::path folder);
  RemovedWhenDone(const RemovedWhenDone&) = delete;
  RemovedWhenDone& operator=(const RemovedWhenDone&) = delete;
  ~RemovedWhenDone();
  std::filesystem::path path;

 private:
  int slot_ = -1;
};

}  // namespace workspan::bench
