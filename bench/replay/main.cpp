// SPDX-License-Identifier: GPL-3.0-or-later
// workspan_bench_replay: the real-time replay of issue 14. Simulates the wrist -> pot scenario
// (master seed 1, slave seed 2, 45 s at 1 kHz), maps it with the recommended preset, and runs
// `workspan replay MAP --in MASTER --seconds S --clamp` (default 600 s; --quick 2 s), each a
// whole process of the workspan beside this program. Parses the replay's report and writes
// replay.csv and replay.md: per-tick compute and wake-up percentiles, deadline misses and heap
// allocations in the loop, against the row's targets.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "bench_support/args.h"
#include "bench_support/machine.h"
#include "bench_support/peer.h"
#include "bench_support/report.h"

namespace {

namespace fs = std::filesystem;
using workspan::format_g;

// Runs the workspan beside this program with `args` (at most `timeout` seconds); its standard
// output and error, or exits.
std::string run_workspan(const std::vector<std::string>& args, double timeout = 600.0) {
  std::vector<std::string> argv = {WORKSPAN_EXECUTABLE};
  argv.insert(argv.end(), args.begin(), args.end());
  workspan::bench::PeerOptions o;
  o.stderr_to = workspan::bench::PeerOptions::Stderr::Merge;
  o.timeout = timeout;
  const workspan::bench::PeerResult r = workspan::bench::run_peer(argv, o);
  if (!r.ok()) {
    std::cerr << "workspan_bench_replay: " << r.error << "\n" << r.out;
    std::exit(1);
  }
  return r.out;
}

// The line of `text` that starts (after blanks) with `prefix`, or "".
std::string line_of(const std::string& text, const std::string& prefix) {
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = text.find('\n', at);
    std::string line = text.substr(at, end == std::string::npos ? std::string::npos : end - at);
    const std::size_t first = line.find_first_not_of(' ');
    if (first != std::string::npos && line.compare(first, prefix.size(), prefix) == 0) return line;
    if (end == std::string::npos) break;
    at = end + 1;
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  fs::path out = "results/bench";
  double seconds = 600.0;
  if (!workspan::bench::Args("workspan_bench_replay")
           .flag("--quick", [&] { seconds = 2.0; })
           .option("--seconds", "S", [&](const std::string& v) { seconds = std::atof(v.c_str()); })
           .option("--out", "DIR", out)
           .parse(argc, argv))
    return 2;
  if (!(seconds > 0.0 && seconds <= 1e5)) {
    std::cerr << "workspan_bench_replay: --seconds must lie in (0, 1e5]\n";
    return 1;
  }
  fs::create_directories(out);
  char scratch_template[] = "/tmp/workspan_bench_replay.XXXXXX";
  const char* scratch = mkdtemp(scratch_template);
  if (scratch == nullptr) {
    std::cerr << "workspan_bench_replay: cannot make a scratch folder in /tmp\n";
    return 1;
  }
  const fs::path dir = scratch;
  const std::string master = (dir / "wrist.csv").string(), slave = (dir / "pot.csv").string(),
                    map = (dir / "map.json").string();
  run_workspan({"simulate", "--scenario", "wrist", "--seed", "1", "-o", master});
  run_workspan({"simulate", "--scenario", "pot", "--seed", "2", "-o", slave});
  run_workspan({"map", "--master", master, "--slave", slave, "-o", map});
  const std::string load_before = workspan::bench::load_average();
  const std::string seconds_text = format_g(seconds, 6);
  const std::string report = run_workspan(
      {"replay", map, "--in", master, "--seconds", seconds_text, "--clamp"}, 2 * seconds + 600.0);
  const std::string load_after = workspan::bench::load_average();
  fs::remove_all(dir);

  double c50 = 0, c99 = 0, c999 = 0, cmax = 0, l50 = 0, l99 = 0, l999 = 0, lmax = 0;
  unsigned long long misses = 0;
  long long allocations = 0;
  const std::string compute = line_of(report, "compute per tick:");
  const std::string late = line_of(report, "wake-up lateness:");
  const std::string counts = line_of(report, "deadline misses");
  if (std::sscanf(compute.c_str(),
                  " compute per tick: p50 %lf us, p99 %lf us, p99.9 %lf us, max %lf", &c50, &c99,
                  &c999, &cmax) != 4 ||
      std::sscanf(late.c_str(), " wake-up lateness: p50 %lf us, p99 %lf us, p99.9 %lf us, max %lf",
                  &l50, &l99, &l999, &lmax) != 4 ||
      std::sscanf(counts.c_str(),
                  " deadline misses (set point after the next tick): %llu; heap allocations in "
                  "the loop: %lld",
                  &misses, &allocations) != 2) {
    std::cerr << "workspan_bench_replay: cannot read the replay's report:\n" << report;
    return 1;
  }
  const std::string first = report.substr(0, report.find('\n'));
  const std::string scheduling = first.substr(first.rfind("; ") + 2);

  struct Row {
    std::string measure, unit, value, target;
    bool judged, met;
  };
  using workspan::bench::fixed;
  const std::vector<Row> rows = {
      {"compute p50", "us", fixed(c50, 3), "", false, false},
      {"compute p99", "us", fixed(c99, 3), "", false, false},
      {"compute p99.9", "us", fixed(c999, 3), "< 20", true, c999 < 20.0},
      {"compute max", "us", fixed(cmax, 3), "", false, false},
      {"wake-up lateness p50", "us", fixed(l50, 1), "", false, false},
      {"wake-up lateness p99", "us", fixed(l99, 1), "", false, false},
      {"wake-up lateness p99.9", "us", fixed(l999, 1), "", false, false},
      {"wake-up lateness max", "us", fixed(lmax, 1), "", false, false},
      {"deadline misses", "ticks", std::to_string(misses), "0", true, misses == 0},
      {"heap allocations in the loop", "calls", std::to_string(allocations), "0", true,
       allocations == 0},
  };
  std::ofstream csv(fs::path(out) / "replay.csv");
  csv << "measure,unit,value,target,met\n";
  for (const Row& r : rows)
    csv << r.measure << "," << r.unit << "," << r.value << "," << r.target << ","
        << (r.judged ? (r.met ? "yes" : "no") : "") << "\n";
  std::ofstream md(fs::path(out) / "replay.md");
  md << "# Real-time replay\n\n"
     << "`workspan "
     << "replay MAP --in wrist.csv --seconds " << seconds_text
     << " --clamp`: the 1 kHz loop of examples/control_loop.cpp (g, dg/dx and the clamp onto the "
        "slave boundary each tick) over the wrist recording (simulate seed 1, 45 s at 1 kHz, "
        "back and forth), mapped onto the pot (seed 2) with the recommended preset. A deadline "
        "miss is a set point that came after the next tick was due.\n\n";
  workspan::bench::write_header(
      md, {{"command", std::string("workspan_bench_replay") + (seconds == 2.0 ? " --quick" : "")},
           {"date", workspan::bench::utc_now()},
           {"machine", workspan::bench::machine()},
           {"load average (1, 5, 15 min) before the replay", load_before + "; after " + load_after},
           {"compiler", workspan::bench::compiler()},
           {"build type", workspan::bench::build_type()},
           {"scheduling", scheduling}});
  md << "\n| measure | unit | value | target | met |\n|---|---|--:|---|---|\n";
  for (const Row& r : rows)
    md << "| " << r.measure << " | " << r.unit << " | " << r.value << " | " << r.target << " | "
       << (r.judged ? (r.met ? "yes" : "missed") : "") << " |\n";
  std::cout << "workspan_bench_replay: " << seconds_text << " s of replay; compute p99.9 "
            << fixed(c999, 3) << " us, " << misses << " deadline misses, " << allocations
            << " allocations -> " << (fs::path(out) / "replay.md").string() << "\n";
  return 0;
}
