// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/threads.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "common/error.h"

namespace workspan {
namespace {

std::atomic<int> forced{0};

int from_environment() {
  const char* env = std::getenv("WORKSPAN_THREADS");
  if (!env || !*env) return 0;
  int n = 0;
  const char* end = env + std::strlen(env);
  const auto [p, ec] = std::from_chars(env, end, n);
  if (ec != std::errc() || p != end || n < 1) {
    throw InputError("WORKSPAN_THREADS=" + std::string(env) +
                     " is not a positive integer; unset it (all hardware threads) or set e.g. "
                     "WORKSPAN_THREADS=1");
  }
  if (n > kMaxThreads) {
    throw InputError("WORKSPAN_THREADS=" + std::string(env) + " is more than " +
                     std::to_string(kMaxThreads) +
                     " threads; unset it (all hardware threads) or set e.g. WORKSPAN_THREADS=2");
  }
  return n;
}

// The hardware's threads, asked once: glibc reads /sys/devices/system/cpu/online at each call,
// and every batch loop and dense fit asks.
int hardware_threads() {
  static const int n = int(std::max(1u, std::thread::hardware_concurrency()));
  return n;
}

}  // namespace

int thread_count() {
  if (const int n = forced.load(std::memory_order_relaxed); n > 0) return n;
  if (const int n = from_environment(); n > 0) return n;
  return hardware_threads();
}

int blas_thread_count() {
  return std::min(thread_count(), hardware_threads());
}

void set_thread_count(int n) {
  forced.store(std::max(n, 0), std::memory_order_relaxed);
}

}  // namespace workspan
