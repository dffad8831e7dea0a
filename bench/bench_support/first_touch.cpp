// SPDX-License-Identifier: GPL-3.0-or-later
#include "bench_support/first_touch.h"

#include <sys/mman.h>

#include <algorithm>
#include <chrono>
#include <vector>

namespace workspan::bench {
namespace {

// Seconds to map, touch and unmap `bytes` (the touch alone is timed); a negative time when
// the mapping failed. `advised` reports whether the huge page advice was taken.
double touch_once(std::size_t bytes, bool huge, bool& advised) {
  void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) return -1.0;
#ifdef MADV_HUGEPAGE
  if (huge) advised = ::madvise(p, bytes, MADV_HUGEPAGE) == 0;
#else
  (void)huge;
#endif
  volatile char* c = static_cast<volatile char*>(p);
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < bytes; i += 4096) c[i] = 1;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ::munmap(p, bytes);
  return s;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return -1.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

FirstTouch probe_first_touch(std::size_t bytes, int repeats) {
  FirstTouch t;
  std::vector<double> small, huge;
  for (int r = 0; r < std::max(repeats, 1); ++r) {
    bool unused = false;
    small.push_back(touch_once(bytes, false, unused));
    huge.push_back(touch_once(bytes, true, t.huge_advised));
  }
  t.small_pages_s = median_of(small);
  t.huge_pages_s = median_of(huge);
  return t;
}

}  // namespace workspan::bench
