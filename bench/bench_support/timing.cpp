// SPDX-License-Identifier: GPL-3.0-or-later
#include "bench_support/timing.h"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <utility>

#include "common/quantile.h"

namespace workspan::bench {

double seconds_of(const std::function<void()>& f) {
  const auto t0 = Clock::now();
  f();
  return seconds_between(t0, Clock::now());
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double time_median(const std::function<void()>& f, int min_repeats, double budget,
                   int max_repeats) {
  std::vector<double> t;
  double total = 0.0;
  while (static_cast<int>(t.size()) < max_repeats &&
         (static_cast<int>(t.size()) < min_repeats || total < budget)) {
    t.push_back(seconds_of(f));
    total += t.back();
  }
  return median(std::move(t));
}

double percentile(std::vector<double>& v, double percent) {
  return quantile(v, percent / 100.0);
}

double clock_overhead(int samples) {
  std::vector<double> t(static_cast<std::size_t>(std::max(samples, 1)));
  for (double& v : t) {
    const auto t0 = Clock::now();
    const auto t1 = Clock::now();
    v = seconds_between(t0, t1);
  }
  return percentile(t, 50);
}

}  // namespace workspan::bench
