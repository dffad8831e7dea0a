// SPDX-License-Identifier: GPL-3.0-or-later
#include "bench_support/stalls.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

namespace workspan::bench {

Stalls probe_stalls(double seconds, double threshold_us) {
  using Clock = std::chrono::steady_clock;
  Stalls s;
  std::thread probe([&] {
    sched_param param{};
    param.sched_priority = 80;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    s.scheduling = rc == 0
                       ? "SCHED_FIFO priority 80"
                       : std::string("normal scheduling (SCHED_FIFO: ") + std::strerror(rc) + ")";
    const auto threshold = std::chrono::duration<double, std::micro>(threshold_us);
    const auto burst = std::chrono::milliseconds(500);
    Clock::duration longest{}, spun{};
    const auto total = std::chrono::duration<double>(seconds);
    while (spun < total) {
      const Clock::time_point start = Clock::now();
      Clock::time_point last = start;
      while (last - start < burst && spun + (last - start) < total) {
        const Clock::time_point now = Clock::now();
        const Clock::duration gap = now - last;
        if (gap > threshold) ++s.over;
        longest = std::max(longest, gap);
        last = now;
      }
      spun += last - start;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    s.seconds = std::chrono::duration<double>(spun).count();
    s.max_us = std::chrono::duration<double, std::micro>(longest).count();
  });
  probe.join();
  return s;
}

}  // namespace workspan::bench
