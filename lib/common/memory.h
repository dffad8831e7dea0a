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

}  // namespace workspan
