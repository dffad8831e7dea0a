// SPDX-License-Identifier: GPL-3.0-or-later
// Table cells of the benchmarks' reports.
#pragma once

#include <cmath>
#include <string>

#include "common/format.h"

namespace workspan::bench {

/// `v` with `digits` decimals, or "-" for NaN (a row a peer did not run).
inline std::string fixed(double v, int digits) {
  return std::isnan(v) ? "-" : format_fixed(v, digits);
}

}  // namespace workspan::bench
