// SPDX-License-Identifier: GPL-3.0-or-later
// The nearest-rank quantile of a sample, for the reports (pipeline/quality.h, workspan replay).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace workspan {

/// The nearest-rank p-quantile (p in [0, 1]) of v, which it reorders; NaN when v is empty.
inline double quantile(std::vector<double>& v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto n = static_cast<double>(v.size());
  const auto rank = static_cast<std::size_t>(std::clamp(std::ceil(p * n) - 1.0, 0.0, n - 1.0));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(rank), v.end());
  return v[rank];
}

}  // namespace workspan
