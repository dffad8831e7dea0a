// SPDX-License-Identifier: GPL-3.0-or-later
#include "preprocess/report.h"

#include <cstdio>

namespace workspan {

std::string FilterReport::summary() const {
  char percent[32];
  std::snprintf(percent, sizeof percent, "%.2f",
                input_count > 0
                    ? 100.0 * static_cast<double>(removed()) / static_cast<double>(input_count)
                    : 0.0);
  std::string s = step + " (" + parameters + "): removed " + std::to_string(removed()) + " of " +
                  std::to_string(input_count) + " points (" + percent + " %), kept " +
                  std::to_string(kept_count);
  if (!note.empty()) s += "; " + note;
  return s;
}

}  // namespace workspan
