// SPDX-License-Identifier: GPL-3.0-or-later
// workspan_bench_replay: the real-time replay of issue 14. Simulates the wrist -> pot scenario
// (master seed 1, slave seed 2, 45 s at 1 kHz), maps it with the recommended preset, and runs
// `workspan replay MAP --in MASTER --seconds S --clamp` (default 600 s; --quick 2 s) twice, a
// whole process of the workspan beside this program each: sleeping until every tick, then
// spinning through the last 90 % of each period (--spin 0.9). Parses the replays' reports and
// writes replay.csv and replay.md: per-tick compute and wake-up percentiles, deadline misses and
// heap allocations in the loop of both, against the row's targets. Then it measures the machine
// itself (bench_support/stalls.h: a SCHED_FIFO thread reading the clock, for as long as the replay
// or at most 120 s), so that the misses of a loop that woke too late can be weighed against how
// often the machine takes the processor away for longer than a tick.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_support/args.h"
#include "bench_support/interrupt.h"
#include "bench_support/machine.h"
#include "bench_support/peer.h"
#include "bench_support/report.h"
#include "bench_support/stalls.h"
#include "bench_support/tables.h"

namespace {

namespace fs = std::filesystem;
using workspan::format_g;

// Runs the workspan beside this program with `args` (at most `timeout` seconds); its standard
// output and error, or throws std::runtime_error with them.
std::string run_workspan(const std::vector<std::string>& args, double timeout = 600.0) {
  std::vector<std::string> argv = {WORKSPAN_EXECUTABLE};
  argv.insert(argv.end(), args.begin(), args.end());
  workspan::bench::PeerOptions o;
  o.stderr_to = workspan::bench::PeerOptions::Stderr::Merge;
  o.timeout = timeout;
  const workspan::bench::PeerResult r = workspan::bench::run_peer(argv, o);
  if (!r.ok()) throw std::runtime_error(r.error + "\n" + r.out);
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

// What one replay reported.
struct Replay {
  double c50 = 0, c99 = 0, c999 = 0, cmax = 0, l50 = 0, l99 = 0, l999 = 0, lmax = 0;
  unsigned long long misses = 0, woke_late = 0;
  long long allocations = 0;
  std::string scheduling;
};

Replay parse_replay(const std::string& report) {
  Replay r;
  const std::string compute = line_of(report, "compute per tick:");
  const std::string late = line_of(report, "wake-up lateness:");
  const std::string counts = line_of(report, "deadline misses");
  if (std::sscanf(compute.c_str(),
                  " compute per tick: p50 %lf us, p99 %lf us, p99.9 %lf us, max %lf", &r.c50,
                  &r.c99, &r.c999, &r.cmax) != 4 ||
      std::sscanf(late.c_str(), " wake-up lateness: p50 %lf us, p99 %lf us, p99.9 %lf us, max %lf",
                  &r.l50, &r.l99, &r.l999, &r.lmax) != 4 ||
      std::sscanf(counts.c_str(),
                  " deadline misses (set point after the next tick): %llu (%llu woke only after "
                  "the next tick was due); heap allocations in the loop: %lld",
                  &r.misses, &r.woke_late, &r.allocations) != 3) {
    throw std::runtime_error("cannot read the replay's report:\n" + report);
  }
  const std::string first = report.substr(0, report.find('\n'));
  r.scheduling = first.substr(first.rfind("; ") + 2);
  return r;
}

int run(int argc, char** argv) {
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
  workspan::bench::make_out_folder(out);  // removed again when a signal stops the run
  // In the temporary folder ($TMPDIR, else /tmp), as the other benchmarks' scratch folders.
  std::string scratch_template =
      (fs::temp_directory_path() / "workspan_bench_replay.XXXXXX").string();
  if (mkdtemp(scratch_template.data()) == nullptr) {
    std::cerr << "workspan_bench_replay: cannot make a scratch folder in "
              << fs::temp_directory_path().string() << "\n";
    return 1;
  }
  const fs::path dir = scratch_template;
  const workspan::bench::RemovedWhenDone scratch_removed{dir};  // also when a write fails
  const std::string master = (dir / "wrist.csv").string(), slave = (dir / "pot.csv").string(),
                    map = (dir / "map.json").string();
  run_workspan({"simulate", "--scenario", "wrist", "--seed", "1", "-o", master});
  run_workspan({"simulate", "--scenario", "pot", "--seed", "2", "-o", slave});
  run_workspan({"map", "--master", master, "--slave", slave, "-o", map});
  const std::string load_before = workspan::bench::load_average();
  const std::string seconds_text = format_g(seconds, 6);
  const std::vector<std::string> replay = {"replay",    map,          "--in",   master,
                                           "--seconds", seconds_text, "--clamp"};
  std::vector<std::string> spinning = replay;
  spinning.insert(spinning.end(), {"--spin", "0.9"});
  const Replay sleep = parse_replay(run_workspan(replay, 2 * seconds + 600.0));
  const Replay spin = parse_replay(run_workspan(spinning, 2 * seconds + 600.0));
  const std::string load_after = workspan::bench::load_average();
  fs::remove_all(dir);
  const double tick_us = 1000.0;  // the replay's period at 1 kHz
  const workspan::bench::Stalls stalls =
      workspan::bench::probe_stalls(std::min(seconds, 120.0), tick_us);

  // One row: the measure for both replays (or the probe's, in the first column only).
  struct Row {
    std::string measure, unit, sleeping, spinning, target;
    bool judged, met_sleeping, met_spinning;
  };
  using workspan::bench::fixed;
  const auto count = [](unsigned long long v) { return std::to_string(v); };
  const std::vector<Row> rows = {
      {"compute p50", "us", fixed(sleep.c50, 3), fixed(spin.c50, 3), "", false, false, false},
      {"compute p99", "us", fixed(sleep.c99, 3), fixed(spin.c99, 3), "", false, false, false},
      {"compute p99.9", "us", fixed(sleep.c999, 3), fixed(spin.c999, 3), "< 20", true,
       sleep.c999 < 20.0, spin.c999 < 20.0},
      {"compute max", "us", fixed(sleep.cmax, 3), fixed(spin.cmax, 3), "", false, false, false},
      {"wake-up lateness p50", "us", fixed(sleep.l50, 1), fixed(spin.l50, 1), "", false, false,
       false},
      {"wake-up lateness p99", "us", fixed(sleep.l99, 1), fixed(spin.l99, 1), "", false, false,
       false},
      {"wake-up lateness p99.9", "us", fixed(sleep.l999, 1), fixed(spin.l999, 1), "", false, false,
       false},
      {"wake-up lateness max", "us", fixed(sleep.lmax, 1), fixed(spin.lmax, 1), "", false, false,
       false},
      {"deadline misses", "ticks", count(sleep.misses), count(spin.misses), "0", true,
       sleep.misses == 0, spin.misses == 0},
      {"deadline misses of ticks that woke after the next was due", "ticks", count(sleep.woke_late),
       count(spin.woke_late), "", false, false, false},
      {"heap allocations in the loop", "calls", std::to_string(sleep.allocations),
       std::to_string(spin.allocations), "0", true, sleep.allocations == 0, spin.allocations == 0},
      {"machine stalls longer than a tick (clock probe)", "per minute",
       fixed(stalls.seconds > 0.0 ? 60.0 * double(stalls.over) / stalls.seconds : 0.0, 1), "", "",
       false, false, false},
      {"machine stall max (clock probe)", "us", fixed(stalls.max_us, 1), "", "", false, false,
       false},
  };
  const auto met = [](const Row& r, bool m) { return r.judged ? (m ? "yes" : "no") : ""; };
  std::ostringstream csv;
  csv << "measure,unit,sleeping,spinning,target,met_sleeping,met_spinning\n";
  for (const Row& r : rows)
    csv << r.measure << "," << r.unit << "," << r.sleeping << "," << r.spinning << "," << r.target
        << "," << met(r, r.met_sleeping) << "," << met(r, r.met_spinning) << "\n";
  std::ostringstream md;
  md << "# Real-time replay\n\n"
     << "`workspan replay MAP --in wrist.csv --seconds " << seconds_text
     << " --clamp`: the 1 kHz loop of examples/control_loop.cpp (g, dg/dx and the clamp onto the "
        "slave boundary each tick) over the wrist recording (simulate seed 1, 45 s at 1 kHz, "
        "back and forth), mapped onto the pot (seed 2) with the recommended preset, once "
        "sleeping until each tick (*sleeping*) and once with `--spin 0.9` (*spinning*: it "
        "sleeps through the first tenth of each period and reads the clock through the rest). "
        "A deadline miss is a set point that came after the next tick was due. After the "
        "replays a thread under the same scheduling reads the clock in a tight loop for "
     << format_g(stalls.seconds, 3)
     << " s (bench_support/stalls.h); each gap between two reads longer than a tick is a "
        "machine stall, time the machine took the processor away, which no loop can make up "
        "for.\n\n";
  workspan::bench::write_header(
      md,
      {{"command", std::string("workspan_bench_replay") + (seconds == 2.0 ? " --quick" : "")},
       {"date", workspan::bench::utc_now()},
       {"machine", workspan::bench::machine()},
       {"load average (1, 5, 15 min) before the replays", load_before + "; after " + load_after},
       {"compiler", workspan::bench::compiler()},
       {"build type", workspan::bench::build_type()},
       {"scheduling", sleep.scheduling},
       {"clock probe's scheduling", stalls.scheduling}});
  md << "\n| measure | unit | sleeping | spinning | target | met (sleeping / spinning) |\n"
        "|---|---|--:|--:|---|---|\n";
  for (const Row& r : rows) {
    md << "| " << r.measure << " | " << r.unit << " | " << r.sleeping << " | " << r.spinning
       << " | " << r.target << " | ";
    if (r.judged)
      md << (r.met_sleeping ? "yes" : "missed") << " / " << (r.met_spinning ? "yes" : "missed");
    md << " |\n";
  }
  if (const std::string failed = workspan::bench::write_tables(out, "replay", csv.str(), md.str());
      !failed.empty())
    throw std::runtime_error(failed);
  std::cout << "workspan_bench_replay: " << seconds_text << " s of replay each; deadline misses "
            << sleep.misses << " sleeping, " << spin.misses << " spinning; compute p99.9 "
            << fixed(sleep.c999, 3) << " / " << fixed(spin.c999, 3) << " us; allocations "
            << sleep.allocations << " / " << spin.allocations
            << "; machine stalls longer than a tick: " << stalls.over << " in "
            << format_g(stalls.seconds, 3) << " s -> " << (fs::path(out) / "replay.md").string()
            << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "workspan_bench_replay: " << e.what() << "\n";
    return 1;
  }
}
