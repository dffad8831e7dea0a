// SPDX-License-Identifier: GPL-3.0-or-later
// How many threads the batch loops (common/parallel.h) and the dense factorisation (LAPACK
// through OpenBLAS, tps/fit.cpp) use: all hardware threads unless WORKSPAN_THREADS or
// set_thread_count says otherwise.
#pragma once

namespace workspan {

/// The most threads WORKSPAN_THREADS (and the command line's --threads) may ask for.
inline constexpr int kMaxThreads = 1024;

/// The thread count in force: set_thread_count's if one was set, else WORKSPAN_THREADS (an
/// integer in [1, kMaxThreads]) if set, else std::thread::hardware_concurrency() (at least 1).
/// Throws InputError naming the variable when WORKSPAN_THREADS is anything else.
int thread_count();

/// The threads given to OpenBLAS: thread_count(), at most the hardware's threads. OpenBLAS keeps
/// a work buffer of tens of megabytes per thread; more threads than the machine has gain it
/// nothing, and under a memory limit (ulimit -v) it waits without end for buffers it cannot
/// get (64 threads on a 2-thread machine hung `tps fit`).
int blas_thread_count();

/// Use `n` threads from now on (n >= 1); 0 returns to the default above.
void set_thread_count(int n);

}  // namespace workspan
