// SPDX-License-Identifier: GPL-3.0-or-later
// Splitting a batch of rows over the hardware threads (std::thread: the core stays Eigen-only).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <thread>
#include <vector>

#include "common/threads.h"

namespace workspan {

/// Call f(begin, end) on contiguous chunks of [0, rows) in parallel. `work` estimates the
/// whole batch's cost in elementary operations: below about 2e5 threads do not pay for their
/// start-up, and f runs once on this thread. At most
/// thread_count() threads (common/threads.h).
template <typename F>
void parallel_for_rows(Eigen::Index rows, double work, const F& f) {
  if (work < 2e5) {
    f(Eigen::Index{0}, rows);
    return;
  }
  unsigned threads = static_cast<unsigned>(thread_count());
  threads = static_cast<unsigned>(std::min<Eigen::Index>(threads, std::max<Eigen::Index>(rows, 1)));
  if (threads <= 1) {
    f(Eigen::Index{0}, rows);
    return;
  }
  std::vector<std::thread> pool;
  const Eigen::Index chunk = (rows + threads - 1) / threads;
  for (unsigned t = 0; t < threads; ++t) {
    const Eigen::Index begin = t * chunk, end = std::min(rows, begin + chunk);
    if (begin < end) pool.emplace_back([&f, begin, end] { f(begin, end); });
  }
  for (std::thread& th : pool) th.join();
}

}  // namespace workspan
