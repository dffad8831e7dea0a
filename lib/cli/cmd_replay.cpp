// SPDX-License-Identifier: GPL-3.0-or-later
// workspan replay: the teleoperation loop of examples/control_loop.cpp, run in real time over a
// recorded master trajectory. Each tick evaluates g and dg/dx at the next recorded sample (and
// clamps the set point onto the slave boundary with --clamp), then sleeps until the next tick
// (with --spin, sleeps through the first part of the wait and reads the clock through the rest).
// It reports the per-tick compute time, how late the ticks woke, the deadline misses and the
// heap allocations made inside the loop, under SCHED_FIFO with locked memory where permitted.
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cli/alloc_count.h"
#include "cli/command.h"
#include "cli/slave_clamp.h"
#include "common/error.h"
#include "common/format.h"
#include "common/quantile.h"
#include "io/points.h"
#include "mapping/clamp.h"
#include "mapping/mapping_file.h"

namespace workspan::cli {
namespace {

struct ReplayOptions {
  std::string mapping;
  std::string in;
  double rate = 1000.0;
  double seconds = 0.0;  // 0: the recording once
  double spin = 0.0;     // the fraction of each period spent spinning before the tick
  bool clamp = false;
  std::string boundary;
};

using Clock = std::chrono::steady_clock;

/// SCHED_FIFO and locked memory where the process may have them; what it got, in words.
std::string make_real_time() {
  std::string got;
  // What is mapped now: the loop allocates nothing, and locking future pages too could make a
  // later allocation fail under a small RLIMIT_MEMLOCK.
  if (mlockall(MCL_CURRENT) == 0) {
    got = "memory locked";
  } else {
    got = std::string("memory not locked (") + std::strerror(errno) + ")";
  }
  sched_param param{};
  param.sched_priority = 80;
  if (sched_setscheduler(0, SCHED_FIFO, &param) == 0) {
    got += ", SCHED_FIFO priority 80";
  } else {
    got += std::string(", normal scheduling (SCHED_FIFO: ") + std::strerror(errno) +
           "; run with CAP_SYS_NICE or as root for real-time priority)";
  }
  return got;
}

double percentile(std::vector<double> v, double p) {  // a copy: quantile reorders it
  return quantile(v, p);
}

void run_replay(const ReplayOptions& o) {
  const MappingFile file = read_mapping_file(o.mapping);
  const Mapping& g = file.mapping;
  const SlaveClamp slave = slave_clamp(o.clamp, o.boundary, file, o.mapping);
  const std::optional<BoundaryClamp>& clamp = slave.clamp;
  const Eigen::MatrixX3d X = read_points(o.in);
  if (X.rows() < 2) {
    throw InputError("'" + o.in + "' holds " + std::to_string(X.rows()) +
                     " samples; a recording to replay needs at least 2");
  }
  if (!X.allFinite()) {
    throw InputError("'" + o.in + "' holds a sample that is not finite; filter it out first");
  }
  // Ticks: the recording once at the rate, or `seconds` of it, going back and forth.
  const double count_d = o.seconds > 0.0 ? std::ceil(o.seconds * o.rate) : double(X.rows());
  if (o.seconds > 0.0 && o.seconds * o.rate < 1.0) {
    throw InputError("--seconds " + format_g(o.seconds) + " is shorter than one tick at " +
                     format_g(o.rate, 6) + " Hz (" + format_g(1.0 / o.rate) +
                     " s); replay for at least that long, or leave --seconds out for the "
                     "recording once");
  }
  if (!(count_d <= 1e8)) {
    throw InputError("--seconds " + std::to_string(o.seconds) + " at " + std::to_string(o.rate) +
                     " Hz is more than 1e8 ticks; replay for less");
  }
  const auto ticks = std::size_t(count_d);
  const auto row_of = [&](std::size_t k) {
    const std::size_t n = std::size_t(X.rows()), period = 2 * (n - 1);
    const std::size_t m = k % period;
    return Eigen::Index(m < n ? m : period - m);
  };

  std::vector<double> compute_us(ticks), late_us(ticks);  // allocated and touched before
  const std::string rt = make_real_time();
  // A miss whose tick woke only after its set point was due (late by more than a period) is
  // the scheduler's, or the host's on a virtual machine: no computation could have saved it.
  std::size_t misses = 0, woke_too_late = 0;
  const auto period = std::chrono::nanoseconds(std::llround(1e9 / o.rate));
  // A sleeping thread's processor may go idle; a virtual CPU that goes idle is handed back to
  // the host, which can take milliseconds to run it again. Spinning through the end of the wait
  // keeps it busy (measured: bench/README.md, "Real-time replay").
  const auto spin = std::chrono::nanoseconds(std::llround(o.spin * 1e9 / o.rate));
  // A set point or Jacobian that is not finite would be sent to the robot: counted here, an
  // error after the loop (as `apply` refuses the same input).
  std::size_t nonfinite = 0;
  Eigen::Index first_nonfinite = 0;
  Eigen::Vector3d y, sink = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J;
  for (int w = 0; w < 100; ++w) g.evaluate(X.row(row_of(std::size_t(w))).transpose(), y, J);

  start_counting_allocations();
  const Clock::time_point start = Clock::now() + period;
  for (std::size_t k = 0; k < ticks; ++k) {
    const Clock::time_point due = start + k * period;
    std::this_thread::sleep_until(due - spin);
    Clock::time_point woke = Clock::now();
    while (woke < due) woke = Clock::now();
    const Eigen::Vector3d x = X.row(row_of(k)).transpose();
    g.evaluate(x, y, J);
    if (clamp) y = clamp->clamp(y);
    const Clock::time_point done = Clock::now();
    if (!(y.allFinite() && J.allFinite()) && nonfinite++ == 0) first_nonfinite = row_of(k);
    sink += y + J.col(0);
    compute_us[k] = std::chrono::duration<double, std::micro>(done - woke).count();
    late_us[k] = std::chrono::duration<double, std::micro>(woke - due).count();
    if (done > due + period) {  // the set point came after the next tick was due
      ++misses;
      if (woke > due + period) ++woke_too_late;
    }
  }
  const long long allocated = stop_counting_allocations();
  volatile double keep = sink.sum();
  (void)keep;
  if (nonfinite > 0) {
    throw ComputeError("the mapping '" + o.mapping + "' gives a set point or Jacobian that is " +
                       "not finite at sample " + std::to_string(first_nonfinite + 1) + " of '" +
                       o.in + "' (" + std::to_string(nonfinite) + " of " + std::to_string(ticks) +
                       " ticks); check the points and the mapping file");
  }

  const std::string waiting = o.spin > 0.0 ? ", spinning through the last " +
                                                 format_g(100.0 * o.spin, 3) + " % of each period"
                                           : "";
  std::printf("replay: %zu ticks at %g Hz (%.1f s) of '%s' through '%s'%s%s; %s\n", ticks, o.rate,
              double(ticks) / o.rate, o.in.c_str(), o.mapping.c_str(), clamp ? ", clamped" : "",
              waiting.c_str(), rt.c_str());
  std::printf("  compute per tick: p50 %.3f us, p99 %.3f us, p99.9 %.3f us, max %.3f us\n",
              percentile(compute_us, 0.5), percentile(compute_us, 0.99),
              percentile(compute_us, 0.999),
              *std::max_element(compute_us.begin(), compute_us.end()));
  std::printf("  wake-up lateness: p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us\n",
              percentile(late_us, 0.5), percentile(late_us, 0.99), percentile(late_us, 0.999),
              *std::max_element(late_us.begin(), late_us.end()));
  std::printf(
      "  deadline misses (set point after the next tick): %zu (%zu woke only after the next "
      "tick was due); heap allocations in the loop: %lld\n",
      misses, woke_too_late, allocated);
}

void add_replay(CLI::App& app) {
  auto opts = std::make_shared<ReplayOptions>();
  CLI::App* cmd = app.add_subcommand(
      "replay",
      "run the real-time loop over a recording: g and dg/dx each tick, latency and misses");
  cmd->add_option("mapping", opts->mapping, "mapping file (JSON) from 'tps fit' or 'map'")
      ->required();
  cmd->add_option("--in", opts->in,
                  std::string("the master recording, rows in time order, ") + kPointFileHelp)
      ->required();
  cmd->add_option("--rate", opts->rate, "ticks per second, 1 to 100000 (default 1000)")
      ->each(finite_number("--rate", 1e5, false, 1.0));
  cmd->add_option("--seconds", opts->seconds,
                  "replay this long, back and forth along the recording (default: once through)")
      ->each(finite_number("--seconds", 1e5));
  cmd->add_option("--spin", opts->spin,
                  "wait through the last FRACTION of each period by reading the clock instead of "
                  "sleeping, 0 to 0.9 (default 0): the processor never goes idle between ticks, "
                  "so a virtual machine's host cannot park it, at the cost of keeping it busy")
      ->each(finite_number("--spin", 0.9, true));
  cmd->add_flag("--clamp", opts->clamp,
                "also clamp each set point onto the slave boundary (the one the mapping file "
                "carries, or --boundary)");
  cmd->add_option("--boundary", opts->boundary, "slave boundary mesh for --clamp");
  cmd->callback([opts] { run_replay(*opts); });
}

const CommandRegistration replay_registration{320, &add_replay};

}  // namespace
}  // namespace workspan::cli
