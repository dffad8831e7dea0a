// SPDX-License-Identifier: GPL-3.0-or-later
#include "preprocess/temporal.h"

#include <cmath>

#include "common/error.h"

namespace workspan {

FilterResult temporal_downsample(Eigen::Index n, Eigen::Index m) {
  if (m < 1) {
    throw InputError("temporal down-sampling to m = " + std::to_string(m) +
                     " samples; m must be at least 1");
  }
  FilterResult r;
  r.report.step = "downsample";
  r.report.parameters = "m=" + std::to_string(m);
  r.report.input_count = n;
  if (m >= n) {
    r.kept.resize(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) r.kept[static_cast<std::size_t>(i)] = i;
  } else if (m == 1) {
    r.kept = {0};
  } else {
    // (n-1)/(m-1) > 1 here, so rounding gives strictly increasing, distinct indices.
    r.kept.resize(static_cast<std::size_t>(m));
    const double step = static_cast<double>(n - 1) / static_cast<double>(m - 1);
    for (Eigen::Index j = 0; j < m; ++j) {
      r.kept[static_cast<std::size_t>(j)] =
          static_cast<Eigen::Index>(std::llround(static_cast<double>(j) * step));
    }
  }
  r.report.kept_count = static_cast<Eigen::Index>(r.kept.size());
  return r;
}

}  // namespace workspan
