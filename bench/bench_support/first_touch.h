// SPDX-License-Identifier: GPL-3.0-or-later
// How fast the machine hands a process fresh memory: the time to write one byte into every
// page of a new anonymous mapping, which the kernel zeroes (and a virtual machine's host may
// first have to back) on that first touch. A warm repeat inside one process does not pay it;
// a fresh process pays it for every buffer it fills, so the command line benchmark reports it
// beside the whole-process times.
#pragma once

#include <cstddef>

namespace workspan::bench {

struct FirstTouch {
  double small_pages_s = 0.0;  ///< median over the repeats, 4 KiB pages
  double huge_pages_s = 0.0;   ///< the same with MADV_HUGEPAGE advised before the first write
  bool huge_advised = false;   ///< whether madvise(MADV_HUGEPAGE) was accepted
};

/// Maps `bytes` of fresh anonymous memory `repeats` times for each kind of page, writes every
/// 4 KiB page once, unmaps it, and returns the median times.
FirstTouch probe_first_touch(std::size_t bytes, int repeats);

}  // namespace workspan::bench
