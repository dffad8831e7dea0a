// SPDX-License-Identifier: GPL-3.0-or-later
#include "bench_support/machine.h"

#include <sys/utsname.h>

#include <cstdlib>
#include <ctime>
#include <fstream>
#include <thread>

#include "common/format.h"

namespace workspan::bench {

std::string cpu_model() {
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(colon + 2);
    }
  }
  return "unknown CPU";
}

unsigned hardware_threads() {
  return std::thread::hardware_concurrency();
}

std::string kernel() {
  utsname u{};
  uname(&u);
  return std::string(u.sysname) + " " + u.release;
}

std::string machine() {
  return cpu_model() + ", " + std::to_string(hardware_threads()) + " hardware threads, " + kernel();
}

std::string load_average() {
  double l[3] = {0, 0, 0};
  if (getloadavg(l, 3) != 3) return "unknown";
  return format_fixed(l[0], 2) + " " + format_fixed(l[1], 2) + " " + format_fixed(l[2], 2);
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return buf;
}

std::string compiler() {
  return WORKSPAN_COMPILER;
}

std::string build_type() {
  return WORKSPAN_BUILD_TYPE;
}

std::string command_line(const std::string& program, int argc, const char* const* argv) {
  std::string line = program;
  for (int i = 1; i < argc; ++i) line += std::string(" ") + argv[i];
  return line;
}

void write_header(std::ostream& out, const Header& header) {
  for (const auto& [key, value] : header) out << "- " << key << ": " << value << "\n";
}

Header run_header(const std::string& command, const std::string& load_before) {
  return {{"command", command},
          {"date", utc_now()},
          {"machine", machine()},
          {"load average (1, 5, 15 min) at start", load_before + "; at end " + load_average()},
          {"compiler", compiler()},
          {"build type", build_type()}};
}

}  // namespace workspan::bench
