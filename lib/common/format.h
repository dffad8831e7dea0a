// SPDX-License-Identifier: GPL-3.0-or-later
// A number in a message or a report, as printf's %g with `digits` significant digits: the one
// formatting of doubles in errors and summaries across the stages.
#pragma once

#include <cstdio>
#include <string>

namespace workspan {

/// `v` as "%.*g" with `digits` significant digits (1 to 17): 0.00123, 1.5e+06, inf, nan.
inline std::string format_g(double v, int digits = 3) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace workspan
