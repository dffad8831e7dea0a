// SPDX-License-Identifier: GPL-3.0-or-later
// Splitting a batch of rows over the hardware threads (std::thread: the core stays Eigen-only).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

#include "common/threads.h"

namespace workspan {

/// Call f(begin, end) on contiguous chunks of [0, rows) in parallel, the first chunk on this
/// thread. `work` estimates the whole batch's cost in elementary operations: below about 2e5
/// threads do not pay for their start-up, and f runs once on this thread. At most
/// thread_count() threads (common/threads.h), this one among them.
/// Where the system refuses another thread (a process or memory limit), this thread runs the
/// chunks that have none, one after the other: the chunks, and so the results, stay the same.
/// An exception thrown by f in any chunk is rethrown here, once every thread has been joined
/// (the first one thrown; the other chunks still run to their end).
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
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto run = [&f, &error, &error_mutex](Eigen::Index begin, Eigen::Index end) {
    try {
      f(begin, end);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  };
  // Chunk 0 runs on this thread, each other chunk on a thread of its own.
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  const Eigen::Index chunk = (rows + threads - 1) / threads;
  unsigned started = 1;
  for (; started < threads; ++started) {
    const Eigen::Index begin = started * chunk, end = std::min(rows, begin + chunk);
    if (begin >= end) continue;
    try {
      pool.emplace_back(run, begin, end);
    } catch (const std::system_error&) {
      break;  // no thread for this chunk (the vector is unchanged): the rest run here
    }
  }
  run(Eigen::Index{0}, std::min(rows, chunk));
  for (unsigned t = started; t < threads; ++t) {
    const Eigen::Index begin = t * chunk, end = std::min(rows, begin + chunk);
    if (begin < end) run(begin, end);
  }
  for (std::thread& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace workspan
