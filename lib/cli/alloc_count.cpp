// SPDX-License-Identifier: GPL-3.0-or-later
// Counting heap allocations (cli/alloc_count.h). The workspan executable is linked with --wrap
// for the C allocation functions (lib/CMakeLists.txt), so every malloc from the project's own
// code (Eigen's included) comes through the wrappers here; operator new is replaced to allocate
// through malloc, so C++ allocations are counted too. Alone in its file, so that no caller of
// new is compiled beside the replacement delete.
#include "cli/alloc_count.h"

#include <atomic>
#include <cstdlib>
#include <new>

// The workspan executable is linked with --wrap for the C allocation functions (lib/
// CMakeLists.txt), so every malloc from the project's own code (Eigen's included) comes through
// here; operator new is replaced to allocate through malloc, so C++ allocations are counted too.
namespace {
std::atomic<bool> counting{false};
std::atomic<long long> allocations{0};
inline void count() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

namespace workspan::cli {
void start_counting_allocations() {
  allocations.store(0);
  counting.store(true);
}
long long stop_counting_allocations() {
  counting.store(false);
  return allocations.load();
}
}  // namespace workspan::cli

extern "C" {
void* __real_malloc(std::size_t n);
void* __real_calloc(std::size_t n, std::size_t size);
void* __real_realloc(void* p, std::size_t n);
int __real_posix_memalign(void** p, std::size_t alignment, std::size_t n);
void* __real_aligned_alloc(std::size_t alignment, std::size_t n);

void* __wrap_malloc(std::size_t n) {
  count();
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t n, std::size_t size) {
  count();
  return __real_calloc(n, size);
}
void* __wrap_realloc(void* p, std::size_t n) {
  count();
  return __real_realloc(p, n);
}
int __wrap_posix_memalign(void** p, std::size_t alignment, std::size_t n) {
  count();
  return __real_posix_memalign(p, alignment, n);
}
void* __wrap_aligned_alloc(std::size_t alignment, std::size_t n) {
  count();
  return __real_aligned_alloc(alignment, n);
}
}

void* operator new(std::size_t n) {
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// The nothrow forms too: the library's defaults would free through a different path than
// these, and sanitizer runtimes (which replace malloc) abort on the mismatch.
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return std::malloc(n ? n : 1);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
