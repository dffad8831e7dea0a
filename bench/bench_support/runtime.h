// SPDX-License-Identifier: GPL-3.0-or-later
// The header lines of a benchmark that links workspan_core: the instruction set workspan's
// hot loops chose at run time (Highway's dynamic dispatch, tps/simd.cpp) and the LAPACK of the
// dense fit. Header-only, so that benchmarks that only run the command line link no library.
#pragma once

#include "bench_support/machine.h"
#include "tps/simd.h"
#include "tps/spline.h"

namespace workspan::bench {

/// The instruction set and LAPACK lines, in this order.
inline Header runtime_header() {
  return {
      {"workspan's instruction set (chosen at run time; WORKSPAN_SIMD forces a lower one)",
       simd::describe()},
      {"workspan's LAPACK", lapack_description()},
  };
}

}  // namespace workspan::bench
