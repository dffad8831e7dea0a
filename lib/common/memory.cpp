// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/memory.h"

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace workspan {

void advise_huge_pages(void* data, std::size_t bytes) {
#ifdef MADV_HUGEPAGE
  constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1),
                       last = (begin + bytes) & ~(kHuge - 1);
  if (last > first) (void)::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

void use_huge_page_heap(std::size_t reserve) {
#if defined(__GLIBC__) && defined(M_MMAP_THRESHOLD) && defined(M_TRIM_THRESHOLD) && \
    defined(M_TOP_PAD)
  // Blocks up to glibc's largest mmap threshold (32 MiB on 64-bit) from the heap; the heap
  // never trimmed; and the next growth of the heap large enough for the whole run.
  if (mallopt(M_MMAP_THRESHOLD, 32 << 20) != 1) return;
  (void)mallopt(M_TRIM_THRESHOLD, 1 << 30);
  (void)mallopt(M_TOP_PAD, static_cast<int>(reserve));
  // One block larger than the heap's free top makes malloc grow the heap by it plus the pad:
  // that growth, [before, after), is advised before anything touches it.
  void* const before = ::sbrk(0);
  // (volatile: a compiler may drop a malloc whose block is only freed.)
  void* volatile block = std::malloc(std::size_t(1) << 20);
  void* const after = ::sbrk(0);
  std::free(block);  // stays in the heap (not trimmed)
  const auto from = reinterpret_cast<std::uintptr_t>(before),
             to = reinterpret_cast<std::uintptr_t>(after);
  if (before != reinterpret_cast<void*>(-1) && to > from)
    advise_huge_pages(before, std::size_t(to - from));
#else
  (void)reserve;
#endif
}

}  // namespace workspan
