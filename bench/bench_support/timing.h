// SPDX-License-Identifier: GPL-3.0-or-later
// Timing for the benchmarks: wall seconds of one run, the median of repeated runs, and
// nearest-rank percentiles (common/quantile.h, the one the reports use).
#pragma once

#include <chrono>
#include <functional>
#include <vector>

namespace workspan::bench {

using Clock = std::chrono::steady_clock;

/// Wall seconds from `t0` to `t1`.
inline double seconds_between(Clock::time_point t0, Clock::time_point t1) {
  return std::chrono::duration<double>(t1 - t0).count();
}

/// Wall seconds of one run of `f`.
double seconds_of(const std::function<void()>& f);

/// The median of `v` (of an even count, the upper of the two middle values); NaN when empty.
double median(std::vector<double> v);

/// Median wall seconds of `f` over at least `min_repeats` runs and, beyond them, until about
/// `budget` seconds have passed, at most `max_repeats` runs. With budget 0 it runs `f`
/// exactly min(min_repeats, max_repeats) times.
double time_median(const std::function<void()>& f, int min_repeats, double budget = 0.0,
                   int max_repeats = 25);

/// The nearest-rank percentile (`percent` in [0, 100]) of `v`, which it reorders; NaN when
/// `v` is empty.
double percentile(std::vector<double>& v, double percent);

/// The median cost, seconds, of one Clock::now() pair (back-to-back calls, `samples` of them):
/// what every call timed on its own also pays.
double clock_overhead(int samples = 10000);

}  // namespace workspan::bench
