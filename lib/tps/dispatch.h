// SPDX-License-Identifier: GPL-3.0-or-later
// Run-time dispatch among the instruction sets that Highway's foreach_target compiled, without
// Highway's shared library (internal: for tps/simd.cpp and mapping/hull_simd.cpp, after
// hwy/highway.h). libhwy.so 1.0.3, Debian 12's, runs a static initialiser that measures the
// timer's resolution (nanobenchmark's, google/highway#2440, fixed upstream in 2025): linking it
// added about 4 ms to every start of the program (bench/README.md). Highway's headers do all the
// vector work; what the library did at run time (which targets the CPU has, which one is
// chosen) is tps/simd.cpp's, with the same targets and the same CPU features per target.
#pragma once

namespace workspan::simd {

/// Entries of a dispatch table, best first: avx3, avx2, sse4, ssse3, the portable baseline.
inline constexpr int kDispatchTargets = 5;

/// The entry every dispatch uses now: the best target the CPU has and the build compiled, or
/// the one select_target chose (tps/simd.h). Made on the first call; then one relaxed atomic
/// load.
int dispatch_index();

}  // namespace workspan::simd

/// A dispatch table of FUNC's compiled targets (nullptr where one was not compiled; the
/// dispatch never picks those).
#define WORKSPAN_EXPORT(FUNC)                                                  \
  static decltype(HWY_CHOOSE_FALLBACK(FUNC))                                   \
      const FUNC##_dispatch_table[::workspan::simd::kDispatchTargets] = {      \
          HWY_CHOOSE_AVX3(FUNC), HWY_CHOOSE_AVX2(FUNC), HWY_CHOOSE_SSE4(FUNC), \
          HWY_CHOOSE_SSSE3(FUNC), HWY_CHOOSE_FALLBACK(FUNC)}

/// FUNC of the chosen target, to call.
#define WORKSPAN_DISPATCH(FUNC) (*FUNC##_dispatch_table[::workspan::simd::dispatch_index()])
