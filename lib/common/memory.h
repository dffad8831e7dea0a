// SPDX-License-Identifier: GPL-3.0-or-later
// Large fresh allocations: the kernel matrix of a dense fit is tens of megabytes, written once
// from end to end, and on a virtual machine most of its cost can be the page faults of its
// first touch (one per 4 KiB page).
#pragma once

#include <cstddef>

namespace workspan {

/// Ask the kernel to back the whole 2 MiB pages inside [data, data + bytes) with transparent
/// huge pages (madvise MADV_HUGEPAGE; Linux's default policy "madvise" applies them only where
/// asked), one fault per 2 MiB instead of 512. Call it before the memory is first written. A
/// hint only: where the kernel has no huge pages, or on another system, nothing changes.
void advise_huge_pages(void* data, std::size_t bytes);

/// For a short-lived process that allocates and frees many arrays of a few megabytes (the
/// command line's `map`: 45,000-sample matrices, meshes of 70,000 faces and their queries):
/// serve them from one heap backed by transparent huge pages, and keep what is freed for the
/// next. glibc gives every block above 128 KiB its own fresh mapping and returns it on free,
/// so each such array faulted in its pages anew, one fault per 4 KiB (about 15,000 faults,
/// a tenth of `workspan map`). Raises malloc's mmap and trim thresholds, grows the heap by
/// `reserve` bytes once and advises huge pages over that growth (advise_huge_pages). Call it
/// once, early, from the main thread. A hint only, as advise_huge_pages: on another C library
/// or system nothing changes.
void use_huge_page_heap(std::size_t reserve = std::size_t(256) << 20);

}  // namespace workspan
