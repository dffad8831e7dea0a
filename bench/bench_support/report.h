// SPDX-License-Identifier: GPL-3.0-or-later
// What every benchmark's table header and cells need: the machine it ran on, fixed-point
// cells, and the output of a peer's command (bench/peers/*.py).
#pragma once

#include <sys/utsname.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include "common/format.h"

namespace workspan::bench {

/// `v` with `digits` decimals, or "-" for NaN (a row a peer did not run).
inline std::string fixed(double v, int digits) {
  return std::isnan(v) ? "-" : format_fixed(v, digits);
}

/// "CPU model, N hardware threads, kernel" for the table header.
inline std::string machine() {
  std::string cpu = "unknown CPU";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);) {
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  utsname u{};
  uname(&u);
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " hardware threads, " +
         u.sysname + " " + u.release;
}

/// Standard output of a shell command (empty when it cannot start).
inline std::string run_command(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) out += buf;
  pclose(pipe);
  return out;
}

}  // namespace workspan::bench
