// SPDX-License-Identifier: GPL-3.0-or-later
// How long the machine itself takes the processor away from a real-time thread: a thread under
// SCHED_FIFO (where permitted) reads the clock in a tight loop, and every gap between two reads
// is time it did not run. On an idle core of a real-time kernel the gaps stay within
// microseconds; on a virtual machine the host deschedules the virtual CPU, and no program in
// the guest can meet a deadline through that. The replay benchmark runs it beside the replay,
// so that a deadline miss can be told from the loop's own work.
#pragma once

#include <string>

namespace workspan::bench {

struct Stalls {
  double seconds = 0.0;    ///< time spent reading the clock
  long long over = 0;      ///< gaps longer than the threshold
  double max_us = 0.0;     ///< the longest gap
  std::string scheduling;  ///< "SCHED_FIFO priority 80", or why not
};

/// Spins for `seconds` (in bursts of half a second, with a tenth of a second's sleep between
/// them, under the kernel's real-time throttling of 0.95 s a second) and counts the gaps
/// between consecutive clock reads longer than `threshold_us`.
Stalls probe_stalls(double seconds, double threshold_us);

}  // namespace workspan::bench
